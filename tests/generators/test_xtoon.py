"""Tests for generators.xtoon: the classic X-Toon textures (Barla et al. 2006)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from tonekit.generators import ParameterError, generate, get
from tonekit.generators._ramp import saturation
from tonekit.generators.color import linear_to_srgb, luminance, srgb_to_linear
from tonekit.generators.xtoon import lod_from_ramp

SHAPE = (33, 64)
NAMES = ["xtoon_lod", "xtoon_aerial", "xtoon_backlight", "xtoon_highlight", "xtoon_ghost"]


@pytest.mark.parametrize("name", NAMES)
def test_contract(name):
    tex = generate(name, SHAPE, rng=0)
    assert tex.shape == (*SHAPE, 4)
    assert tex.dtype == np.float32
    assert tex.min() >= 0.0 and tex.max() <= 1.0
    assert get(name).category == "xtoon"


def _distinct(row):
    return len(np.unique(np.round(row, 6), axis=0))


def test_lod_bands_lose_tones_toward_coarse():
    tex = generate("xtoon_lod", SHAPE, levels=6)
    counts = [_distinct(row[:, :3]) for row in tex]
    assert counts[0] == 6  # full cel ramp at D = 1
    assert counts[-1] == 1  # flat mean tone at D = 0
    assert all(a >= b for a, b in zip(counts, counts[1:], strict=False))
    assert len(set(counts)) == 6  # passes through every band count
    full = generate("cel", SHAPE, levels=6)
    assert_allclose(tex[0], full[0], atol=1e-6)


def test_lod_last_row_is_linear_mean_of_ramp():
    tex = generate("xtoon_lod", SHAPE, levels=4)
    mean = linear_to_srgb(srgb_to_linear(tex[0, :, :3]).mean(axis=0))
    assert_allclose(tex[-1, :, :3], np.broadcast_to(mean, (SHAPE[1], 3)), atol=1e-5)


@pytest.mark.parametrize("mode", ["blur", "flatten"])
def test_lod_other_modes_reduce_contrast(mode):
    tex = generate("xtoon_lod", SHAPE, mode=mode)
    lum = luminance(tex)
    spread = lum.max(axis=1) - lum.min(axis=1)
    assert spread[0] > 0.5
    assert np.all(np.diff(spread) <= 1e-5)
    assert spread[-1] < 1e-5


def test_lod_from_custom_ramp():
    ramp = np.stack([np.linspace(0, 1, 40)] * 3, axis=1).astype(np.float32)
    tex = lod_from_ramp(ramp, 9, levels=5)
    assert tex.shape == (9, 40, 4)
    assert_allclose(tex[0, :, :3], ramp, atol=1e-6)  # row 0 is the given ramp unchanged
    counts = [_distinct(row) for row in tex[1:]]
    assert counts[0] == 5 and counts[-1] == 1
    assert all(a >= b for a, b in zip(counts, counts[1:], strict=False))
    with pytest.raises(ParameterError, match="^ramp"):
        lod_from_ramp(np.zeros((4, 2)), 4)
    with pytest.raises(ParameterError, match="^mode"):
        lod_from_ramp(ramp, 4, mode="nope")


def _sat_and_dist(tex, bg):
    rgb = tex[..., :3]
    sat = saturation(rgb).mean(axis=1)
    dist = np.linalg.norm(rgb - np.asarray(bg), axis=-1).mean(axis=1)
    return sat, dist


def test_aerial_grey_haze_saturation_and_distance_fall_steadily():
    bg = (0.85, 0.85, 0.85)
    tex = generate("xtoon_aerial", SHAPE, background=bg)
    sat, dist = _sat_and_dist(tex, bg)
    assert np.all(np.diff(sat) < 1e-6) and sat[0] > 0.5 and sat[-1] < 1e-6
    assert np.all(np.diff(dist) < 1e-6) and dist[0] > 0.3
    assert_allclose(tex[-1, :, :3], np.broadcast_to(bg, (SHAPE[1], 3)), atol=1e-5)


def test_aerial_default_tinted_haze():
    bg = get("xtoon_aerial").defaults()["background"]
    tex = generate("xtoon_aerial", SHAPE)
    sat, dist = _sat_and_dist(tex, bg)
    assert np.all(np.diff(dist) < 1e-6) and dist[0] > 0.3
    assert_allclose(tex[-1, :, :3], np.broadcast_to(bg, (SHAPE[1], 3)), atol=1e-5)
    # Saturation falls steadily until the haze's own (low) tint takes over in
    # the coarsest rows; it never climbs above the background's saturation.
    sat_bg = float(saturation(np.asarray(bg, np.float32)))
    low = int(np.argmin(sat))
    assert np.all(np.diff(sat[: low + 1]) < 1e-6)
    assert low > SHAPE[0] // 2
    assert np.all(sat[low:] <= sat_bg + 1e-5)
    assert_allclose(sat[-1], sat_bg, atol=1e-4)
    assert sat[0] > sat_bg + 0.3


def test_backlight_rim_at_low_detail():
    rim = (1.0, 0.95, 0.75)
    tex = generate("xtoon_backlight", SHAPE, rim=rim, width=0.3, softness=0.0)
    d = np.linspace(1, 0, SHAPE[0])
    in_rim = d < 0.3
    assert_allclose(tex[in_rim, :, :3], np.broadcast_to(rim, (in_rim.sum(), SHAPE[1], 3)))
    assert not np.any(np.all(np.isclose(tex[~in_rim, :, :3], rim), axis=-1))
    side = generate("xtoon_backlight", SHAPE, rim=rim, width=0.3, softness=0.0, side="shadow")
    assert_allclose(side[-1, 0, :3], rim)  # unlit end of a silhouette row: rim
    assert not np.allclose(side[-1, -1, :3], rim)  # lit end: no rim


def test_highlight_plastic_sharp_white_top():
    tex = generate("xtoon_highlight", SHAPE, threshold=0.8, softness=0.0)
    d = np.linspace(1, 0, SHAPE[0])
    assert_allclose(tex[d > 0.8, :, :3], 1.0)
    assert np.all(tex[d < 0.8, :, 1] < 0.5)  # red plastic below the highlight
    lum = luminance(tex[:, -1])
    assert np.max(np.abs(np.diff(lum))) > 0.5  # a hard edge, in one row step


def test_highlight_metal_has_bands_and_contrast():
    tex = generate("xtoon_highlight", SHAPE, material="metal", bands=3)
    d = np.linspace(1, 0, SHAPE[0])
    col = luminance(tex[d < 0.78, -1])
    bright = col > col.min() + 0.02
    runs = np.count_nonzero(np.diff(bright.astype(int)) != 0)
    assert runs >= 4  # alternating dark/light reflection bands along D
    assert col.max() > 5 * col.min()  # hard dark/light contrast
    plastic = generate("xtoon_highlight", SHAPE)
    assert not np.allclose(plastic, tex)


def test_ghost_alpha_direction():
    xray = generate("xtoon_ghost", SHAPE, alpha_min=0.1, alpha_max=0.9)
    a = xray[:, 0, 3]
    assert np.all(np.diff(a) > 0)  # opaque toward the silhouette (D = 0)
    assert_allclose(a[[0, -1]], [0.1, 0.9], atol=1e-6)
    fade = generate("xtoon_ghost", SHAPE, mode="fade", alpha_min=0.1, alpha_max=0.9)
    assert_allclose(fade[:, 0, 3], a[::-1], atol=1e-6)


@pytest.mark.parametrize(
    ("name", "param", "value"),
    [
        ("xtoon_lod", "mode", "sharpen"),
        ("xtoon_lod", "levels", 0),
        ("xtoon_aerial", "background", (2, 0, 0)),
        ("xtoon_backlight", "side", "top"),
        ("xtoon_highlight", "material", "wood"),
        ("xtoon_ghost", "gamma", 100.0),
    ],
)
def test_bad_params_name_the_parameter(name, param, value):
    with pytest.raises(ParameterError, match=f"^{param}"):
        generate(name, SHAPE, **{param: value})
