"""Tests for generators.gradients: gradient, transparent_gradient (Fig. 10), cel (Fig. 1)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from tonekit.generators import ParameterError, generate, get
from tonekit.generators._ramp import PALETTES
from tonekit.generators.color import linear_to_srgb, luminance, srgb_to_linear

SHAPE = (17, 64)


@pytest.mark.parametrize("name", ["gradient", "transparent_gradient", "cel"])
def test_contract(name):
    tex = generate(name, SHAPE, rng=0)
    assert tex.shape == (*SHAPE, 4)
    assert tex.dtype == np.float32
    assert tex.min() >= 0.0 and tex.max() <= 1.0
    assert get(name).category == "gradient"
    assert get(name).figure is not None


def test_gradient_axes_and_ends():
    start, end = (0.1, 0.2, 0.3, 1.0), (0.9, 0.6, 0.3, 0.5)
    tex = generate("gradient", SHAPE, start=start, end=end)
    assert_allclose(tex[:, 0], np.broadcast_to(start, (SHAPE[0], 4)), atol=1e-6)
    assert_allclose(tex[:, -1], np.broadcast_to(end, (SHAPE[0], 4)), atol=1e-6)
    tex_y = generate("gradient", SHAPE, start=start, end=end, axis="y")
    assert_allclose(tex_y[0], np.broadcast_to(start, (SHAPE[1], 4)), atol=1e-6)
    assert_allclose(tex_y[-1], np.broadcast_to(end, (SHAPE[1], 4)), atol=1e-6)
    both = generate("gradient", SHAPE, start=start, end=end, axis="both")
    assert_allclose(both[0, 0], start, atol=1e-6)
    assert_allclose(both[-1, -1], end, atol=1e-6)
    assert_allclose(both[-1, 0], both[0, -1], atol=1e-6)  # both corners are t = 0.5
    rev = generate("gradient", SHAPE, start=start, end=end, reverse=True)
    assert_allclose(rev, tex[:, ::-1], atol=1e-6)


def test_gradient_linear_space_and_gamma():
    tex = generate("gradient", (1, 3), space="linear")
    expected = linear_to_srgb(np.float32(0.5))
    assert_allclose(tex[0, 1, :3], [expected] * 3, atol=1e-6)
    g = generate("gradient", (1, 3), gamma=2.0)
    assert_allclose(g[0, 1, :3], [0.25] * 3, atol=1e-6)


def test_gradient_palette_uses_stops_and_start_end_alpha():
    tex = generate("gradient", SHAPE, palette="fire", start=(0, 0, 0, 0.2), end=(1, 1, 1, 0.8))
    assert_allclose(tex[0, 0, :3], PALETTES["fire"][0], atol=1e-6)
    assert_allclose(tex[0, -1, :3], PALETTES["fire"][-1], atol=1e-6)
    assert_allclose(tex[0, [0, -1], 3], [0.2, 0.8], atol=1e-6)


def test_transparent_gradient_alpha_falls_with_detail():
    tex = generate("transparent_gradient", SHAPE)
    alpha = tex[:, 0, 3]
    assert np.all(np.diff(alpha) < 0)  # strictly decreasing from D = 1 (row 0) to D = 0
    assert_allclose(alpha[[0, SHAPE[0] // 2, -1]], [1.0, 0.5, 0.0], atol=1e-6)  # Fig. 9: 0.5
    assert np.all(tex[..., 3] == tex[:, :1, 3])  # alpha depends on D only
    assert_allclose(tex[..., :3], np.broadcast_to(tex[:1, :, :3], tex[..., :3].shape))
    lum = luminance(tex[0])
    assert np.all(np.diff(lum) >= 0) and lum[-1] > lum[0] + 0.5


def test_transparent_gradient_configurable_alpha():
    tex = generate("transparent_gradient", SHAPE, alpha_top=0.2, alpha_bottom=0.9, gamma=2.0)
    alpha = tex[:, 0, 3]
    assert np.all(np.diff(alpha) > 0)
    d = np.linspace(1, 0, SHAPE[0])
    assert_allclose(alpha, 0.9 + (0.2 - 0.9) * d**2, atol=1e-6)


@pytest.mark.parametrize("levels", [2, 3, 5, 8])
def test_cel_sharp_has_exactly_n_levels(levels):
    tex = generate("cel", SHAPE, levels=levels)
    assert len(np.unique(tex[..., :3].reshape(-1, 3), axis=0)) == levels
    lum = luminance(tex[0])
    assert np.all(np.diff(lum) >= 0)
    assert lum[-1] > lum[0]
    assert np.array_equal(tex, np.broadcast_to(tex[:1], tex.shape))  # same in every row


def test_cel_band_edges_and_colours():
    shadow, light = (0.2, 0.1, 0.0), (1.0, 0.9, 0.8)
    tex = generate("cel", (1, 90), levels=3, shadow=shadow, light=light)
    assert_allclose(tex[0, 0, :3], shadow, atol=1e-6)
    assert_allclose(tex[0, -1, :3], light, atol=1e-6)
    assert_allclose(tex[0, 45, :3], np.add(shadow, light) / 2, atol=1e-6)
    x = np.linspace(0, 1, 90)
    lum = luminance(tex[0])
    jumps = np.flatnonzero(np.diff(lum) > 0) + 1
    assert_allclose(x[jumps], [1 / 3, 2 / 3], atol=1 / 89)


def test_cel_soft_is_smooth_and_monotonic():
    tex = generate("cel", SHAPE, levels=4, softness=0.8)
    lum = luminance(tex[0])
    assert np.all(np.diff(lum) >= -1e-6)
    assert len(np.unique(tex[0, :, 0])) > 4
    assert np.max(np.abs(np.diff(tex[0, :, 0]))) < 0.3  # no hard 1/3 jump left


@pytest.mark.parametrize(
    ("name", "param", "value"),
    [
        ("cel", "levels", 1),
        ("cel", "softness", 1.5),
        ("gradient", "axis", "z"),
        ("gradient", "gamma", 0.0),
        ("gradient", "start", "#zzzzzz"),
        ("gradient", "palette", "rainbow"),
        ("transparent_gradient", "alpha_top", -0.1),
    ],
)
def test_bad_params_name_the_parameter(name, param, value):
    with pytest.raises(ParameterError, match=f"^{param}"):
        generate(name, SHAPE, **{param: value})


def test_linear_average_helper_consistent():
    # srgb_to_linear/linear_to_srgb round trip the gradient's middle value.
    mid = generate("gradient", (1, 3), space="linear")[0, 1, 0]
    assert_allclose(srgb_to_linear(mid), 0.5, atol=1e-5)
