"""Stipple texture and blue-noise points: contract, spacing, spectrum, density, detail, tiling."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.spatial import cKDTree
from tonekit.generators import generate, get
from tonekit.generators._bluenoise import relax_sites
from tonekit.generators._strokes import discs_log_transmission
from tonekit.generators._validate import ParameterError
from tonekit.generators.color import luminance
from tonekit.generators.stipple import (
    DETAIL_MODES,
    blue_noise_points,
    centroidal_energy,
    lloyd_relax,
    normalized_min_distance,
    radial_power_spectrum,
    stipple,
    stipple_points,
    stipple_tam,
)

SHAPE = (64, 256)


def low_frequency_power(points, size, n):
    """Mean periodogram below half the blue-noise peak frequency (~1/spacing)."""
    r, p = radial_power_spectrum(points, size)
    spacing = np.sqrt(size[0] * size[1] / n)
    peak = size[1] / spacing  # cycles per domain width
    return p[(r >= 1) & (r < 0.5 * peak)].mean()


def mean_nn(points, size):
    d, _ = cKDTree(points, boxsize=size).query(points, k=2)
    return d[:, 1].mean()


@pytest.mark.parametrize("mode", DETAIL_MODES)
def test_contract_shape_dtype_range(mode):
    tex = stipple((32, 128), detail_mode=mode, rng=0)
    assert tex.shape == (32, 128, 4)
    assert tex.dtype == np.float32
    assert np.isfinite(tex).all()
    assert tex.min() >= 0.0 and tex.max() <= 1.0


def test_deterministic_and_seed_dependent():
    a = stipple(SHAPE, rng=11)
    assert a.tobytes() == stipple(SHAPE, rng=11).tobytes()
    assert not np.array_equal(a, stipple(SHAPE, rng=12))
    p = blue_noise_points((32, 32), n=50, rng=np.random.default_rng(3))
    assert_array_equal(p, blue_noise_points((32, 32), n=50, rng=3))


def test_registry_matches_direct_call():
    g = get("stipple")
    assert g.category == "stipple" and g.figure == "16"
    assert_array_equal(
        generate("stipple", (32, 128), rng=2, dot_radius=1.5),
        stipple((32, 128), dot_radius=1.5, rng=2),
    )


def test_blue_noise_min_distance_beats_white_noise():
    size, n = (128, 128), 1000
    pts = blue_noise_points(size, n=n, rng=0)
    assert pts.shape == (n, 2)
    assert (pts >= 0).all() and (pts < 128).all()
    white = np.random.default_rng(0).random((n, 2)) * 128
    blue_d = normalized_min_distance(pts, size)
    white_d = normalized_min_distance(white, size)
    assert blue_d > 0.6
    assert white_d < 0.1
    # Progressive: a prefix is itself well spaced (measured at its own count).
    assert normalized_min_distance(pts[: n // 4], size) > 0.5


def test_blue_noise_spectrum_has_little_low_frequency_energy():
    size, n = (128, 128), 1000
    pts = blue_noise_points(size, n=n, rng=1)
    white = np.random.default_rng(1).random((n, 2)) * 128
    blue_lf = low_frequency_power(pts, size, n)
    white_lf = low_frequency_power(white, size, n)
    assert 0.5 < white_lf < 1.5  # flat periodogram ~1 for white noise
    assert blue_lf < 0.3 * white_lf


def test_weights_set_the_density():
    h, w = 64, 128
    wts = np.ones((h, w))
    wts[:, w // 2 :] = 0.25
    pts = blue_noise_points((h, w), n=800, rng=4, weights=wts)
    assert len(pts) == 800
    left = (pts[:, 0] < w // 2).sum()
    ratio = left / (len(pts) - left)
    assert 3.0 < ratio < 5.3
    with pytest.raises(ParameterError, match="weights"):
        blue_noise_points((h, w), n=10, weights=np.zeros((h, w)))
    with pytest.raises(ParameterError, match="weights"):
        blue_noise_points((h, w), n=10, weights=np.ones((3, 3)))


def test_relaxation_evens_the_spacing():
    size = (96, 96)
    rough = blue_noise_points(size, n=400, rng=5)
    relaxed = blue_noise_points(size, n=400, rng=5, relax_iterations=8)
    assert not np.array_equal(rough, relaxed)
    assert mean_nn(relaxed, size) > mean_nn(rough, size)


def test_dot_density_rises_with_darkness():
    pts = stipple_points(SHAPE, rng=6)
    counts = np.histogram(pts[:, 0], bins=4, range=(0, SHAPE[1]))[0]
    assert (np.diff(counts) < 0).all()
    # Density falls linearly to zero at x = 1: quarter means 7/8, 5/8, 3/8, 1/8.
    assert_allclose(counts / counts.sum(), [7 / 16, 5 / 16, 3 / 16, 1 / 16], atol=0.03)
    assert (pts[:, 0] > SHAPE[1] - 2).sum() == 0


def test_stipple_dots_are_blue_noise_at_their_local_density():
    # The darkest quarter (density ~ 7/8) keeps a real minimum spacing.
    pts = stipple_points((128, 256), rng=7)
    dark = pts[pts[:, 0] < 64]
    d, _ = cKDTree(dark).query(dark, k=2)
    white = np.random.default_rng(7).random((len(dark), 2)) * [64, 128]
    dw, _ = cKDTree(white).query(white, k=2)
    assert d[:, 1].min() > 5 * dw[:, 1].min()
    assert d[:, 1].min() > 0.5 * np.sqrt(64 * 128 / len(dark))


@pytest.mark.parametrize("mode", DETAIL_MODES)
@pytest.mark.parametrize("seed", [0, 1])
def test_banded_mean_luminance_is_monotonic(mode, seed):
    # Dots are discrete, so single columns can be empty; the tone a viewer
    # sees is the mean over a few dot spacings. Bands of 32 columns rise.
    tex = stipple(SHAPE, detail_mode=mode, rng=seed)
    m = luminance(tex).mean(axis=0).reshape(8, -1).mean(axis=1)
    assert (np.diff(m) > 0).all()


def test_detail_transparent_alpha_goes_to_zero():
    tex = stipple(SHAPE, detail_mode="transparent", rng=0)
    assert_allclose(tex[0, :, 3], 1.0)
    assert_allclose(tex[-1, :, 3], 0.0, atol=1e-7)
    assert (np.diff(tex[..., 3].mean(axis=1)) <= 1e-7).all()


def ink(tex):
    return 1.0 - luminance(tex)


def test_detail_thin_shrinks_dots_and_fade_dims_them():
    thin = ink(stipple(SHAPE, detail_mode="thin", rng=0))
    none = ink(stipple(SHAPE, detail_mode="none", rng=0))
    h = SHAPE[0]
    assert thin[: h // 8].mean() > 2 * thin[h // 2 : 5 * h // 8].mean()
    assert thin[-2:].max() < 0.05
    # Thin dots stay where they were: ink only where the full dots have ink.
    assert (thin[none < 1e-6] < 1e-6).all()
    faded = ink(stipple(SHAPE, detail_mode="fade", rng=0))
    assert faded[-1].max() < 1e-5
    assert faded[: h // 8].max() > 0.5


def test_detail_flatten_ends_in_flat_tone():
    tex = ink(stipple(SHAPE, detail_mode="flatten", rng=0))
    last = tex[-1]
    assert np.abs(np.diff(last)).max() < 0.02  # smooth, no dots
    assert last[:32].mean() > last[-32:].mean() + 0.1  # still darker toward x = 0


def test_wrap_tiles_along_y():
    def seam(tex):
        a = ink(tex)
        return np.abs(a[0] - a[-1]).mean() / np.abs(np.diff(a, axis=0)).mean()

    wrapped = [seam(stipple(SHAPE, detail_mode="none", wrap=True, rng=s)) for s in range(3)]
    clipped = [seam(stipple(SHAPE, detail_mode="none", wrap=False, rng=s)) for s in range(3)]
    assert 0.8 < np.mean(wrapped) < 1.25
    assert np.mean(clipped) > np.mean(wrapped) + 0.3


def test_disc_rasteriser_wraps_and_conserves_ink():
    one = discs_log_transmission((16, 16), np.array([0.5]), np.array([8.5]), 2.0)
    moved = discs_log_transmission((16, 16), np.array([8.5]), np.array([8.5]), 2.0)
    assert_allclose(np.roll(one, 8, axis=1), moved, atol=1e-12)
    area = (1 - np.exp(moved)).sum()
    assert_allclose(area, np.pi * 4.0, rtol=0.05)
    tiny = discs_log_transmission((8, 8), np.array([4.5]), np.array([4.5]), 0.3)
    assert_allclose((1 - np.exp(tiny)).sum(), np.pi * 0.09, rtol=0.1)


def test_parameter_errors_name_the_parameter():
    with pytest.raises(ParameterError, match="dot_radius"):
        stipple((16, 64), dot_radius=0.0)
    with pytest.raises(ParameterError, match="detail_mode"):
        stipple((16, 64), detail_mode="soft")
    with pytest.raises(ParameterError, match="n"):
        blue_noise_points((16, 16), n=0)
    with pytest.raises(ParameterError, match="shape"):
        stipple((16,))
    with pytest.raises(ParameterError, match="wrap"):
        blue_noise_points((16, 16), n=4, wrap="yes")


def test_blue_noise_points_per_axis_wrap():
    pts = blue_noise_points((32, 64), n=100, rng=0, wrap=(False, True))
    assert pts.shape == (100, 2)
    assert normalized_min_distance(pts, (32, 64), wrap=(False, True)) > 0.5


# --- Lloyd relaxation (distance transform with labels) and the stipple TAM ---------------


def exact_lloyd(points, shape, weights=None, iterations=1, wrap=(True, True)):
    """Reference weighted Lloyd: exact nearest site of every pixel centre (k-d tree)."""
    h, w = shape
    size = np.array([w, h], dtype=float)
    box = np.where(wrap, size, 3 * size)
    yy, xx = np.mgrid[0:h, 0:w]
    pix = np.column_stack([xx.ravel() + 0.5, yy.ravel() + 0.5])
    wts = np.ones(h * w) if weights is None else np.asarray(weights, float).ravel()
    pts = np.array(points, dtype=float)
    for _ in range(iterations):
        pts = np.where(wrap, np.mod(pts, size), np.clip(pts, 0, size - 1e-9))
        _, owner = cKDTree(pts, boxsize=box).query(pix)
        off = pix - pts[owner]
        off -= np.where(wrap, size * np.round(off / size), 0.0)
        mass = np.bincount(owner, wts, minlength=len(pts))
        ok = mass > 0
        for a in range(2):
            s = np.bincount(owner, wts * off[:, a], minlength=len(pts))
            pts[ok, a] += s[ok] / mass[ok]
    return pts


@pytest.mark.parametrize(
    ("shape", "n", "wrap", "weighted"),
    [
        ((96, 96), 300, (True, True), False),
        ((64, 160), 250, (False, True), True),
        ((80, 80), 60, (False, False), True),
    ],
)
def test_lloyd_relax_matches_exact_lloyd_energy(shape, n, wrap, weighted):
    h, w = shape
    pts = np.random.default_rng(n).random((n, 2)) * [w, h]
    wts = np.linspace(0.1, 1.0, w)[None, :] * np.ones((h, 1)) if weighted else None
    fast = lloyd_relax(pts, shape, weights=wts, iterations=15, wrap=wrap)
    ref = exact_lloyd(pts, shape, weights=wts, iterations=15, wrap=wrap)
    e0 = centroidal_energy(pts, shape, weights=wts, wrap=wrap)
    e_fast = centroidal_energy(fast, shape, weights=wts, wrap=wrap)
    e_ref = centroidal_energy(ref, shape, weights=wts, wrap=wrap)
    assert e_fast < 0.7 * e0
    # Pixel labels are as good as exact ones (Lloyd may also settle lower).
    assert 0.97 * e_ref < e_fast < 1.005 * e_ref
    again = lloyd_relax(pts, shape, weights=wts, iterations=15, wrap=wrap)
    assert fast.tobytes() == again.tobytes()


def test_lloyd_relax_is_toroidal():
    # On a torus, shifting every site by whole pixels shifts the result: cells
    # across the edges are whole (the labelling pads with periodic copies).
    shape, n = (64, 96), 120
    pts = np.random.default_rng(3).random((n, 2)) * [96, 64]
    a = lloyd_relax(pts, shape, iterations=6, wrap=True)
    b = lloyd_relax(pts + [41.0, 23.0], shape, iterations=6, wrap=True)
    d = np.mod(b - a - [41.0, 23.0] + [48.0, 32.0], [96.0, 64.0]) - [48.0, 32.0]
    assert np.abs(d).max() < 1e-6
    assert (a >= 0).all() and (a[:, 0] < 96).all() and (a[:, 1] < 64).all()


def test_lloyd_relax_few_sites_and_bad_weights():
    one = lloyd_relax(np.array([[3.0, 5.0]]), (32, 32), iterations=2, wrap=True)
    assert one.shape == (1, 2)
    four = lloyd_relax(np.array([[1.0, 1.0], [2, 1], [1, 2], [2, 2]]), (32, 32), iterations=40)
    d = cKDTree(four, boxsize=32).query(four, k=2)[0][:, 1]
    assert d.min() > 15.0  # spread over the torus: a 16-texel square lattice
    assert lloyd_relax(np.zeros((0, 2)), (8, 8)).shape == (0, 2)
    with pytest.raises(ParameterError, match="weights"):
        lloyd_relax(np.ones((3, 2)), (8, 8), weights=np.ones((4, 4)))


def test_relax_sites_keeps_fixed_sites():
    pts = np.random.default_rng(0).random((80, 2)) * 64
    movable = np.arange(80) >= 50
    out = relax_sites(pts, (64, 64), iterations=5, movable=movable)
    assert_array_equal(out[:50], pts[:50])
    assert not np.allclose(out[50:], pts[50:])


def tam_dots(relax_iterations, seed):
    tam = get("stipple").tam
    params = {**tam.defaults(), "relax_iterations": relax_iterations}
    return tam.build((128, 128), levels=5, rng=np.random.default_rng(seed), **params)


def test_relaxed_stipple_tam_is_blue_noise():
    size = (128, 128)
    for seed in (0, 1):
        relaxed, rough = tam_dots(8, seed), tam_dots(0, seed)
        for k in range(1, 5):
            dots = relaxed.points[: relaxed.counts[0, k]]
            white = np.random.default_rng(seed).random((len(dots), 2)) * 128
            nn = cKDTree(dots, boxsize=128).query(dots, k=2)[0][:, 1]
            nn_white = cKDTree(white, boxsize=128).query(white, k=2)[0][:, 1]
            # Nearest-neighbour distances: a real minimum spacing (white noise
            # has none) and a narrow spread around their mean.
            assert normalized_min_distance(dots, size) > 0.35
            assert normalized_min_distance(white, size) < 0.1
            assert nn.std() / nn.mean() < 0.2 < 0.4 < nn_white.std() / nn_white.mean()
            # Periodogram: far less low-frequency energy than white noise.
            lf = low_frequency_power(dots, size, len(dots))
            assert lf < 0.25 * low_frequency_power(white, size, len(dots))
        # Relaxing evens the lightest level well beyond the progressive ranking.
        light, raw = relaxed.points[: relaxed.counts[0, 1]], rough.points[: rough.counts[0, 1]]
        nn = cKDTree(light, boxsize=128).query(light, k=2)[0][:, 1]
        nn_raw = cKDTree(raw, boxsize=128).query(raw, k=2)[0][:, 1]
        assert nn.std() / nn.mean() < 0.7 * nn_raw.std() / nn_raw.mean()
        assert low_frequency_power(light, size, len(light)) < 0.5 * low_frequency_power(
            raw, size, len(raw)
        )
    # ...and the relaxed TAM keeps its tone and its nesting.
    tam = stipple_tam(size, levels=5, relax_iterations=8, rng=0)
    np.testing.assert_allclose(
        1 - luminance(tam).mean(axis=(1, 2)), 0.7 * np.arange(5) / 4, atol=0.02
    )
    assert (tam[1:, ..., :3] <= tam[:-1, ..., :3]).all()


@pytest.mark.parametrize("block", [1, 5, 300, 1 << 20])
def test_dart_blocks_do_not_change_a_point(monkeypatch, block):
    """The darts' neighbour test runs in blocks of darts (for the CPU cache); each dart's
    verdict is its own, so every block size gives the same points."""
    from tonekit.generators import _bluenoise

    def make():
        return (
            _bluenoise.progressive_points(
                (96, 64), 700, np.random.default_rng(1), wrap=(False, True)
            ),
            _bluenoise.progressive_points(
                (50, 70), 300, np.random.default_rng(2), wrap=(True, True)
            ),
        )

    monkeypatch.setattr(_bluenoise, "_DART_BLOCK", 1 << 20)
    whole = make()
    monkeypatch.setattr(_bluenoise, "_DART_BLOCK", block)
    for a, b in zip(whole, make(), strict=True):
        assert a.tobytes() == b.tobytes()
