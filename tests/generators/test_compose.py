"""Tests for generators.compose: array functions and the registered compositions."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from tonekit.generators import ParameterError, generate, get
from tonekit.generators._ramp import PALETTES
from tonekit.generators.color import linear_to_srgb, srgb_to_linear
from tonekit.generators.compose import (
    SOURCES,
    apply_alpha_ramp,
    blend_along_detail,
    colorize,
    detail_weight,
    quantize,
)

SHAPE = (5, 8)
D = np.linspace(1.0, 0.0, SHAPE[0])


def _const(rgba, shape=SHAPE):
    return np.broadcast_to(np.asarray(rgba, np.float32), (*shape, 4)).copy()


def test_blend_srgb_opaque_is_a_row_mix():
    ca, cb = (0.9, 0.2, 0.1, 1.0), (0.1, 0.4, 0.8, 1.0)
    out = blend_along_detail(_const(ca), _const(cb), space="srgb")
    expected = D[:, None] * np.array(ca) + (1 - D[:, None]) * np.array(cb)
    assert_allclose(out[:, 0], expected, atol=1e-6)
    assert_allclose(out, np.broadcast_to(out[:, :1], out.shape))  # constant along x


def test_blend_linear_space():
    ca, cb = (1.0, 0.5, 0.0, 1.0), (0.0, 0.5, 1.0, 1.0)
    out = blend_along_detail(_const(ca), _const(cb))  # default: linear light
    mid = out[2, 0, :3]  # D = 0.5
    expected = linear_to_srgb(0.5 * srgb_to_linear(ca[:3]) + 0.5 * srgb_to_linear(cb[:3]))
    assert_allclose(mid, expected, atol=1e-6)


def test_blend_premultiplies_alpha():
    a = _const((1.0, 0.0, 0.0, 0.2))
    b = _const((0.0, 0.0, 1.0, 0.6))
    out = blend_along_detail(a, b, space="srgb")
    w = D[2]
    alpha = w * 0.2 + (1 - w) * 0.6
    assert_allclose(out[2, 0], [w * 0.2 / alpha, 0.0, (1 - w) * 0.6 / alpha, alpha], atol=1e-6)
    clear = blend_along_detail(_const((1, 0, 0, 0)), _const((0, 0, 1, 0)), space="srgb")
    assert_allclose(clear[2, 0], [0.5, 0.0, 0.5, 0.0], atol=1e-6)  # plain mix, no NaN


def test_blend_step_and_smooth_curves():
    a, b = _const((1, 1, 1, 1)), _const((0, 0, 0, 1))
    step = blend_along_detail(a, b, width=0.0, center=0.6, space="srgb")
    assert_allclose(step[:, 0, 0], (D >= 0.6).astype(np.float32))
    assert_allclose(detail_weight(D, curve="smooth"), D * D * (3 - 2 * D), atol=1e-6)
    assert_allclose(detail_weight(D, center=0.5, width=0.5), np.clip((D - 0.25) / 0.5, 0, 1))


def test_blend_animated_and_shape_errors():
    a = np.ones((3, *SHAPE, 4), np.float32)
    b = np.zeros((3, *SHAPE, 4), np.float32)
    out = blend_along_detail(a, b, space="srgb")
    assert out.shape == a.shape
    # b is transparent black: alpha fades along D, colour stays a's (premultiplied blend).
    assert_allclose(out[:, :, 0, 3], np.broadcast_to(D, (3, SHAPE[0])), atol=1e-6)
    assert_allclose(out[:, :-1, :, :3], 1.0)  # (the D = 0 row is clear: plain mix there)
    with pytest.raises(ParameterError, match="^b"):
        blend_along_detail(a[0], b[0, :3])
    with pytest.raises(ParameterError, match="^curve"):
        blend_along_detail(a, b, curve="cubic")
    with pytest.raises(ParameterError, match="^a"):
        blend_along_detail(np.ones((4, 4, 3)), b)


def test_apply_alpha_ramp():
    tex = _const((0.3, 0.4, 0.5, 0.5))
    mul = apply_alpha_ramp(tex, top=1.0, bottom=0.2, gamma=2.0)
    ramp = 0.2 + 0.8 * D**2
    assert_allclose(mul[:, 0, 3], 0.5 * ramp, atol=1e-6)
    assert_allclose(mul[..., :3], tex[..., :3])
    rep = apply_alpha_ramp(tex, mode="replace")
    assert_allclose(rep[:, 3, 3], D, atol=1e-6)
    with pytest.raises(ParameterError, match="^top"):
        apply_alpha_ramp(tex, top=2)
    with pytest.raises(ParameterError, match="^mode"):
        apply_alpha_ramp(tex, mode="add")


def test_colorize():
    greys = np.linspace(0, 1, 8, dtype=np.float32)
    tex = np.ones((1, 8, 4), np.float32)
    tex[0, :, :3] = greys[:, None]
    tex[0, :, 3] = 0.7
    dark, light = np.array([0.1, 0.0, 0.3]), np.array([1.0, 0.8, 0.2])
    out = colorize(tex, dark=dark, light=light)
    assert_allclose(out[0, :, :3], dark + (light - dark) * greys[:, None], atol=1e-5)
    assert_allclose(out[..., 3], 0.7)
    g2 = colorize(tex, gamma=2.0)
    assert_allclose(g2[0, :, 0], greys**2, atol=1e-5)
    pal = colorize(tex, palette="ice")
    assert_allclose(pal[0, [0, -1], :3], [PALETTES["ice"][0], PALETTES["ice"][-1]], atol=1e-5)
    with pytest.raises(ParameterError, match="^palette"):
        colorize(tex, palette="nope")
    with pytest.raises(ParameterError, match="^dark"):
        colorize(tex, dark=(2, 0, 0))


def test_quantize():
    tex = np.array([[[0.1, 0.4, 0.6, 0.9], [0.0, 0.0, 0.0, 0.3]]], np.float32)
    ch = quantize(tex, levels=3, mode="channels")
    assert_allclose(ch[0, 0], [0.0, 0.5, 0.5, 0.9])
    assert_allclose(quantize(tex, levels=3, mode="channels", alpha=True)[0, 0, 3], 1.0)
    val = quantize(tex, levels=3)  # value mode: max channel 0.6 -> 0.5, hue kept
    assert_allclose(val[0, 0, :3], np.array([0.1, 0.4, 0.6]) * 0.5 / 0.6, atol=1e-6)
    assert_allclose(val[0, 1], tex[0, 1])  # black stays black
    ramp = generate("gradient", (2, 64))
    assert len(np.unique(quantize(ramp, levels=5)[..., 0])) == 5
    with pytest.raises(ParameterError, match="^levels"):
        quantize(tex, levels=1)
    with pytest.raises(ParameterError, match="^mode"):
        quantize(tex, mode="hue")


def test_sources_list_generators_but_not_compositions():
    for name in ("cel", "gradient", "hologram", "dissolve", "xtoon_lod"):
        assert name in SOURCES
    for name in ("blend_detail", "alpha_ramp", "colorize", "quantize"):
        assert name not in SOURCES
        assert get(name).category == "compose"


def test_registered_compositions_match_array_functions():
    shape = (9, 16)
    cel = generate("cel", shape)
    grad = generate("gradient", shape)
    blended = generate("blend_detail", shape, top="cel", bottom="gradient", curve="smooth")
    assert_allclose(blended, blend_along_detail(cel, grad, curve="smooth"))
    assert_allclose(generate("alpha_ramp", shape, bottom=0.3), apply_alpha_ramp(cel, bottom=0.3))
    assert_allclose(
        generate("colorize", shape, base="cel", palette="sepia"), colorize(cel, palette="sepia")
    )
    assert_allclose(
        generate("quantize", shape, base="gradient", levels=3), quantize(grad, levels=3)
    )


@pytest.mark.parametrize("name", ["blend_detail", "alpha_ramp", "colorize", "quantize"])
def test_registered_contract_and_determinism(name):
    base_key = "bottom" if name == "blend_detail" else "base"
    kw = {base_key: "hologram"}
    a = generate(name, SHAPE, rng=11, **kw)
    assert a.shape == (*SHAPE, 4) and a.dtype == np.float32
    assert a.min() >= 0 and a.max() <= 1
    assert a.tobytes() == generate(name, SHAPE, rng=11, **kw).tobytes()
    assert not np.array_equal(a, generate(name, SHAPE, rng=12, **kw))


def test_blend_detail_two_random_sources_get_independent_streams():
    out = generate("blend_detail", (16, 16), top="dissolve", bottom="dissolve", rng=1)
    single = generate("dissolve", (16, 16), rng=1)
    assert out.shape == (16, 16, 4)
    assert not np.array_equal(out, single)


@pytest.mark.parametrize(
    ("name", "param", "value"),
    [
        ("blend_detail", "top", "nope"),
        ("blend_detail", "bottom", "blend_detail"),
        ("alpha_ramp", "gamma", 0.0),
        ("colorize", "base", "colorize"),
        ("quantize", "levels", 1),
    ],
)
def test_bad_params_name_the_parameter(name, param, value):
    with pytest.raises(ParameterError, match=f"^{param}"):
        generate(name, SHAPE, **{param: value})
