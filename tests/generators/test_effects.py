"""Tests for generators.effects: the X^2-Toon effect textures (Figs. 12-15, 19, 20)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import ndimage
from tonekit.generators import ParameterError, generate, get
from tonekit.generators.color import luminance

SHAPE = (32, 64)
STATIC = ["hologram", "self_shadow", "inverse_lighting", "dissolve", "metallic_sheen"]
ANIMATED = ["hologram", "dissolve", "metallic_sheen"]
RANDOM = ["hologram", "dissolve"]


@pytest.mark.parametrize("name", STATIC)
def test_contract(name):
    tex = generate(name, SHAPE, rng=0)
    assert tex.shape == (*SHAPE, 4)
    assert tex.dtype == np.float32
    assert tex.min() >= 0.0 and tex.max() <= 1.0
    assert get(name).category == "effect" and get(name).figure


@pytest.mark.parametrize("name", ANIMATED)
def test_animated_contract(name):
    assert get(name).animated
    seq = generate(name, SHAPE, rng=0, frames=4)
    assert seq.shape == (4, *SHAPE, 4) and seq.dtype == np.float32
    assert seq.min() >= 0.0 and seq.max() <= 1.0
    assert not np.array_equal(seq[0], seq[1])


@pytest.mark.parametrize("name", RANDOM)
def test_deterministic(name):
    a = generate(name, SHAPE, rng=3)
    b = generate(name, SHAPE, rng=3)
    c = generate(name, SHAPE, rng=4)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, c)
    fa = generate(name, SHAPE, rng=3, frames=3)
    assert fa.tobytes() == generate(name, SHAPE, rng=3, frames=3).tobytes()


def _laplacian_energy(img, bands):
    lap = ndimage.laplace(img.astype(np.float64), mode="wrap")
    return [float(b.var()) for b in np.array_split(lap, bands, axis=0)]


@pytest.mark.parametrize("scanlines", [0, 16])
def test_hologram_noise_rises_as_detail_falls(scanlines):
    tex = generate("hologram", (64, 64), rng=1, scanlines=scanlines)
    visible = luminance(tex) * tex[..., 3]  # what shows over black
    energy = _laplacian_energy(visible, 4)  # band 0 = full detail
    assert all(a < b for a, b in zip(energy, energy[1:], strict=False)), energy
    assert energy[-1] > (10 if scanlines == 0 else 5) * energy[0]


def test_hologram_clean_at_full_detail_and_semi_transparent():
    tex = generate("hologram", SHAPE, rng=1, scanlines=0, opacity=0.8)
    other = generate("hologram", SHAPE, rng=2, scanlines=0, opacity=0.8)
    assert_allclose(tex[0], other[0])  # row 0 (D = 1) carries no noise at all
    assert not np.allclose(tex[-1], other[-1])
    assert np.all(np.diff(luminance(tex[0])) >= 0)
    assert tex[..., 3].max() <= 0.8 + 1e-6 and tex[..., 3].min() < 0.5
    tint = np.array(get("hologram").defaults()["tint"])
    mean_rgb = tex[..., :3].reshape(-1, 3).mean(0)
    assert np.argmax(mean_rgb) == np.argmax(tint)  # tinted


def test_self_shadow_sharp_terminator():
    w = 101
    tex = generate("self_shadow", (16, w), threshold=0.4)
    lum = luminance(tex[0])
    jumps = np.abs(np.diff(lum))
    at = int(np.argmax(jumps))
    assert jumps[at] > 0.5  # one-column edge at full detail
    assert abs(at - 0.4 * (w - 1)) <= 1
    assert lum[:at].max() < lum[at + 1 :].min()  # dark side is the low-x side
    assert_allclose(tex[0, -1, :3], 1.0)  # lit side white: a blended texture is kept
    # coarser rows soften the edge
    assert np.abs(np.diff(luminance(tex[-1]))).max() < jumps[at]


def test_inverse_lighting_is_reversed():
    for levels in (0, 3):
        tex = generate("inverse_lighting", SHAPE, levels=levels)
        lum = luminance(tex).mean(axis=0)
        assert np.all(np.diff(lum) <= 1e-7) and lum[0] > lum[-1] + 0.5
    # Mirror image of the cel ramp (a width whose columns miss the band edges,
    # where x >= edge and 1 - x >= edge differ by rounding).
    cel = generate("cel", (4, 50), levels=3)
    inv = generate("inverse_lighting", (4, 50), levels=3)
    assert_allclose(inv, cel[:, ::-1])


def test_dissolve_static_coverage_is_exact():
    for amount in (0.0, 0.3, 1.0):
        tex = generate("dissolve", SHAPE, amount=amount, rng=2)
        assert set(np.unique(tex[..., 3])) <= {0.0, 1.0}
        assert_allclose(tex[..., 3].mean(), amount, atol=1 / tex[..., 3].size)


def _mean_hole_size(alpha):
    labels, n = ndimage.label(alpha == 0)
    return (alpha == 0).sum() / max(n, 1)


def test_dissolve_holes_are_blobs():
    tex = generate("dissolve", (64, 64), amount=0.5, rng=5)
    blobs = _mean_hole_size(tex[..., 3])
    white = (np.random.default_rng(0).random((64, 64)) >= 0.5).astype(np.float32)
    assert blobs > 20 * _mean_hole_size(white)


def test_dissolve_animated_sweeps_and_loops():
    seq = generate("dissolve", (48, 48), rng=6, frames=24)
    covered = seq[..., 3].mean(axis=(1, 2))
    assert covered.min() < 0.2 and covered.max() > 0.8
    steps = np.abs(np.diff(seq[..., 3], axis=0)).mean(axis=(1, 2))
    wrap = np.abs(seq[0, ..., 3] - seq[-1, ..., 3]).mean()
    assert wrap <= 1.5 * np.median(steps) and wrap > 0
    assert all(_mean_hole_size(f[..., 3]) > 10 for f in seq if 0.2 < f[..., 3].mean() < 0.8)


def test_metallic_sheen_bands():
    w = 200
    tex = generate("metallic_sheen", (8, w), bands=3, position=0.85, spacing=0.25, decay=0.8)
    lum = luminance(tex[0])
    assert abs(int(np.argmax(lum)) - 0.85 * (w - 1)) <= 0.04 * w + 1
    body = luminance(generate("metallic_sheen", (8, w), bands=1, decay=0.0, position=0.0)[0])
    lifted = (lum - body) > 0.1
    assert np.count_nonzero(np.diff(lifted.astype(int)) == 1) == 3
    assert np.abs(np.diff(lum)).max() > 0.2  # sharp metallic edges


def test_metallic_sheen_animated_band_moves_and_loops():
    seq = generate("metallic_sheen", (4, 128), frames=8, sweep=0.1, bands=1)
    peaks = [int(np.argmax(luminance(f[0]))) for f in seq]
    assert max(peaks) - min(peaks) > 0.15 * 128
    assert_allclose(seq[0], generate("metallic_sheen", (4, 128), bands=1))


@pytest.mark.parametrize(
    ("name", "param", "value"),
    [
        ("hologram", "noise", 2.0),
        ("hologram", "scanlines", -1),
        ("self_shadow", "threshold", 1.5),
        ("inverse_lighting", "levels", -2),
        ("dissolve", "amount", -0.5),
        ("dissolve", "edge_color", "#12"),
        ("metallic_sheen", "bands", 0),
    ],
)
def test_bad_params_name_the_parameter(name, param, value):
    with pytest.raises(ParameterError, match=f"^{param}"):
        generate(name, SHAPE, **{param: value})


def test_non_animated_rejects_frames():
    with pytest.raises(ParameterError, match="^frames"):
        generate("self_shadow", SHAPE, frames=3)
