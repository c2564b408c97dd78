"""Colour output: tone-texture orientation and texel centres, linear-light blending,
alpha modes (naive / front / layered), animated textures, outline, determinism."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from renderer_helpers import SIZE, linear_to_srgb, quad, solid_tone, srgb_to_linear
from tonekit.renderer import Camera, Light, Look, Outline, Renderer

pytestmark = pytest.mark.gl

HEAD_ON = Camera(eye=(0, 0, 2.0), target=(0, 0, 0), fov=50, near=0.5, far=5)
PLANE = quad(0.0, half=1.5)  # fills the 64x64 view of HEAD_ON
FRONT_LIGHT = [Light.directional((0, 0, 1))]  # x = 1 on the plane
BACK_LIGHT = [Light.directional((0, 0, -1))]  # x = 0 on the plane
ONE = 1e-6  # float32 output of exact texel values


def centre(img):
    return img[SIZE[1] // 2, SIZE[0] // 2]


def test_tone_rows_and_columns_orientation(renderer):
    """Row 0 = D = 1 (full detail), column 0 = x = 0, sampled exactly at texel centres."""
    w, h = 5, 3
    tex = np.zeros((h, w, 4), np.float32)
    tex[..., 0] = np.arange(w)[None, :] / (w - 1)  # red encodes the column
    tex[..., 1] = np.arange(h)[:, None] / (h - 1)  # green encodes the row
    tex[..., 3] = 1
    cases = [  # (D, lights, expected (column, row))
        (1.0, FRONT_LIGHT, (w - 1, 0)),
        (1.0, BACK_LIGHT, (0, 0)),
        (0.0, FRONT_LIGHT, (w - 1, h - 1)),
        (0.5, BACK_LIGHT, (0, 1)),
    ]
    for d, lights, (col, row) in cases:
        f = renderer.render(
            PLANE, tex, camera=HEAD_ON, lights=lights, look=Look(params={"c": d}, samples=1)
        )
        assert_allclose(
            f.color[..., :3],
            np.broadcast_to(tex[row, col, :3], (*SIZE, 3)),
            atol=ONE,
            err_msg=f"D={d} expected column {col} row {row}",
        )
        assert_allclose(f.aovs["D"], d, atol=ONE)


def test_x_half_hits_middle_column_centre(renderer):
    """x = 0.5 on a 3-column texture is column 1 exactly (texel-centre mapping)."""
    tex = np.zeros((1, 3, 4), np.float32)
    tex[0, :, 0] = (0.1, 0.7, 0.2)
    tex[..., 3] = 1
    # half_lambert with a light perpendicular to n gives x = 0.5 everywhere.
    f = renderer.render(
        PLANE,
        tex,
        camera=HEAD_ON,
        lights=[Light.directional((1, 0, 0))],
        look=Look(x_source="half_lambert", samples=1),
    )
    assert_allclose(f.aovs["x"], 0.5, atol=ONE)
    assert_allclose(f.color[..., 0], 0.7, atol=1e-5)


def test_blending_multiplies_in_linear_light(renderer):
    tone = solid_tone((0.5, 0.8, 0.2, 1))
    model_tex = np.broadcast_to(np.float32([0.6, 0.4, 0.9, 1]), (4, 4, 4)).copy()
    vcol = np.tile(np.float32([0.9, 1.0, 0.5, 1]), (len(PLANE.positions), 1))
    plane = quad(0.0, half=1.5, texture=model_tex, colors=vcol, base_color=(0.7, 0.7, 1.0, 1))
    f = renderer.render(plane, tone, camera=HEAD_ON, lights=FRONT_LIGHT, look=Look(blend=True))
    lin = (
        srgb_to_linear(tone[0, 0, :3])
        * srgb_to_linear(model_tex[0, 0, :3])
        * srgb_to_linear(vcol[0, :3])
        * srgb_to_linear((0.7, 0.7, 1.0))
    )
    assert_allclose(centre(f.color)[:3], linear_to_srgb(lin), atol=1e-4)
    naive_srgb = tone[0, 0, :3] * model_tex[0, 0, :3] * vcol[0, :3] * (0.7, 0.7, 1.0)
    assert np.abs(centre(f.color)[:3] - naive_srgb).max() > 0.01  # really linear light
    off = renderer.render(plane, tone, camera=HEAD_ON, lights=FRONT_LIGHT, look=Look())
    assert_allclose(centre(off.color)[:3], tone[0, 0, :3], atol=1e-5)


@pytest.mark.parametrize("rgb", [(0.6, 0.4, 0.9), (153 / 255, 102 / 255, 230 / 255)])
def test_blending_is_exact_for_float_and_8bit_model_textures(renderer, rgb):
    """Opaque 8-bit textures take the sRGB8 storage path, others float: same result."""
    tone = solid_tone((1.0, 1.0, 1.0, 1))
    model_tex = np.broadcast_to(np.float32([*rgb, 1]), (4, 4, 4)).copy()
    plane = quad(0.0, half=1.5, texture=model_tex)
    f = renderer.render(plane, tone, camera=HEAD_ON, lights=FRONT_LIGHT, look=Look(blend=True))
    # the sampler's sRGB decode of an exact 8-bit value matches the float decode
    assert_allclose(centre(f.color)[:3], model_tex[0, 0, :3], atol=2e-3)


def test_model_alpha_multiplies_tone_alpha_only_when_blending(renderer):
    tone = solid_tone((1, 1, 1, 0.5))
    plane = quad(0.0, half=1.5, base_color=(1, 1, 1, 0.5))
    on = renderer.render(plane, tone, camera=HEAD_ON, look=Look(blend=True, alpha="front"))
    off = renderer.render(plane, tone, camera=HEAD_ON, look=Look(alpha="front"))
    assert_allclose(on.aovs["alpha"], 0.25, atol=ONE)
    assert_allclose(off.aovs["alpha"], 0.5, atol=ONE)


def test_transparent_background_straight_alpha(renderer):
    tone = solid_tone((0.2, 0.6, 0.9, 0.5))
    small = quad(0.0, half=0.5)
    f = renderer.render(
        small, tone, camera=HEAD_ON, look=Look(alpha="front", background=(0, 0, 0, 0))
    )
    assert_allclose(centre(f.color), (0.2, 0.6, 0.9, 0.5), atol=1e-4)  # colour not darkened
    assert f.color[0, 0, 3] == 0.0
    opaque_bg = renderer.render(
        small, tone, camera=HEAD_ON, look=Look(alpha="front", background=(1, 0, 0, 1))
    )
    lin = 0.5 * srgb_to_linear((0.2, 0.6, 0.9)) + 0.5 * srgb_to_linear((1, 0, 0))
    assert_allclose(centre(opaque_bg.color), (*linear_to_srgb(lin), 1.0), atol=1e-4)
    assert_allclose(opaque_bg.color[0, 0], (1, 0, 0, 1), atol=1e-6)


def two_layers(order):
    """Two parallel quads: green behind (z = -0.5), red in front (z = 0); alpha 0.5 each."""
    back = quad(-0.5, half=0.6, base_color=(0, 1, 0, 1), name="back")
    front = quad(0.0, half=0.6, base_color=(1, 0, 0, 1), name="front")
    return [back, front] if order == "back_first" else [front, back]


HALF = solid_tone((1, 1, 1, 0.5))


def layer_render(renderer, order, mode):
    return renderer.render(
        two_layers(order),
        HALF,
        camera=HEAD_ON,
        lights=FRONT_LIGHT,
        look=Look(blend=True, alpha=mode, background=(0, 0, 1, 1)),
    )


def test_front_removes_hidden_surface_naive_shows_it(renderer):
    """Fig. 11: with naive blending the hidden (green) layer leaks through; front fixes it."""
    expect_front = linear_to_srgb(0.5 * np.array([1, 0, 0]) + 0.5 * np.array([0, 0, 1]))
    naive = centre(layer_render(renderer, "back_first", "naive").color)
    front = centre(layer_render(renderer, "back_first", "front").color)
    assert naive[1] > 0.3  # green leakage
    assert_allclose(front[:3], expect_front, atol=1e-4)  # no hidden-surface contribution
    assert_allclose(
        centre(layer_render(renderer, "front_first", "front").color)[:3], expect_front, atol=1e-4
    )
    # Naive depends on draw order: drawn front first, the back layer is depth-rejected.
    assert_allclose(
        centre(layer_render(renderer, "front_first", "naive").color)[:3], expect_front, atol=1e-4
    )
    # AOVs are of the nearest surface in every mode.
    f = layer_render(renderer, "back_first", "naive")
    assert_allclose(centre(f.aovs["depth"]), 2.0, atol=1e-5)


def test_layered_is_order_independent_and_sees_both_layers(renderer):
    a = layer_render(renderer, "back_first", "layered").color
    b = layer_render(renderer, "front_first", "layered").color
    assert_allclose(a, b, atol=1e-5)
    c = centre(a)
    assert c[1] > 0.05 and c[0] > c[1]  # both layers, the front one dominating
    # Where only one layer covers (outside both quads: background) the background shows.
    assert_allclose(a[0, 0, :3], (0, 0, 1), atol=1e-6)


def test_animated_texture_interpolates_frames(renderer):
    frames = np.zeros((3, 2, 2, 4), np.float32)
    colours = [(1.0, 0.0, 0.2), (0.0, 1.0, 0.6), (0.3, 0.3, 1.0)]
    for i, c in enumerate(colours):
        frames[i, ..., :3] = c
    frames[..., 3] = 1
    lin = srgb_to_linear(np.array(colours))

    def at(t):
        f = renderer.render(PLANE, frames, camera=HEAD_ON, look=Look(samples=1), time=t)
        return centre(f.color)[:3]

    assert_allclose(at(1.0), colours[1], atol=1e-5)
    assert_allclose(at(0.5), linear_to_srgb((lin[0] + lin[1]) / 2), atol=1e-4)
    assert_allclose(at(2.5), linear_to_srgb((lin[2] + lin[0]) / 2), atol=1e-4)  # wraps
    assert_allclose(at(-0.25), linear_to_srgb(0.25 * lin[2] + 0.75 * lin[0]), atol=1e-4)
    assert_allclose(at(4.0), colours[1], atol=1e-5)


def test_outline_marks_silhouette(renderer):
    from renderer_helpers import uv_sphere

    sph = uv_sphere(48, 24)
    cam = Camera(eye=(0, 0, 3.2), target=(0, 0, 0), fov=45, near=0.5, far=8)
    white = solid_tone((1, 1, 1, 1))
    look = Look(outline=Outline(width=1.0, color=(1, 0, 0)), samples=1)
    f = renderer.render(sph, white, camera=cam, look=look)
    cov = f.aovs["coverage"] > 0
    red = (f.color[..., 0] > 0.9) & (f.color[..., 1] < 0.1)
    from scipy.ndimage import binary_erosion

    rim = cov & ~binary_erosion(cov)
    assert (red >= rim).all()  # the whole one-pixel inner rim of the silhouette...
    assert not (red & binary_erosion(cov, iterations=3)).any()  # ...and no line inside
    assert not (red & ~cov).any()  # lines lie on the surface, never on the background
    wide = renderer.render(
        sph, white, camera=cam, look=look.replace(outline=Outline(width=3.0, color=(1, 0, 0)))
    )
    assert ((wide.color[..., 0] > 0.9) & (wide.color[..., 1] < 0.1)).sum() > 2 * red.sum()


def test_msaa_smooths_edges_aovs_stay_exact(renderer):
    white = solid_tone((0, 0, 0, 1))
    small = quad(0.0, half=0.5, normal=(0, 0, 1))
    tilted = type(small)(
        positions=small.positions @ np.array([[0.9, 0.43589, 0], [-0.43589, 0.9, 0], [0, 0, 1]]),
        normals=small.normals,
        indices=small.indices,
        uvs=small.uvs,
    )
    ms = renderer.render(tilted, white, camera=HEAD_ON, look=Look(samples=4))
    one = renderer.render(tilted, white, camera=HEAD_ON, look=Look(samples=1))
    grey = lambda c: ((c[..., 0] > 0.02) & (c[..., 0] < 0.98)).sum()  # noqa: E731
    assert grey(ms.color) > 20 and grey(one.color) == 0
    assert set(np.unique(ms.aovs["coverage"])) == {0.0, 1.0}


def test_same_inputs_same_bytes(renderer, sphere):
    look = Look(detail_source="depth", alpha="layered", outline=True)
    a = renderer.render(sphere, HALF, look=look)
    b = renderer.render(sphere, HALF, look=look)
    assert a.color.tobytes() == b.color.tobytes()
    with Renderer(size=SIZE) as other:
        c = other.render(sphere, HALF, look=look)
    assert a.color.tobytes() == c.color.tobytes()
    for k in a.aovs:
        assert a.aovs[k].tobytes() == c.aovs[k].tobytes(), k


def test_front_on_a_closed_sphere_hides_its_back_faces(renderer, sphere):
    """Naive shows the back half of a transparent sphere wherever it was drawn first."""
    cam = Camera(eye=(0, 0, 3.2), target=(0, 0, 0), fov=45, near=0.5, far=8)
    tone = solid_tone((0.9, 0.1, 0.1, 0.5))
    look = Look(alpha="front", background=(0, 0, 1, 1), samples=1)
    front = renderer.render(sphere, tone, camera=cam, look=look)
    naive = renderer.render(sphere, tone, camera=cam, look=look.replace(alpha="naive"))
    inside = binary_erosion_mask(front.aovs["coverage"] > 0)
    expect = linear_to_srgb(0.5 * srgb_to_linear((0.9, 0.1, 0.1)) + 0.5 * np.array([0, 0, 1]))
    assert_allclose(
        front.color[inside][:, :3], np.broadcast_to(expect, (inside.sum(), 3)), atol=1e-4
    )
    leak = np.abs(naive.color[..., :3] - front.color[..., :3]).max(axis=-1)[inside]
    assert (leak > 0.05).mean() > 0.05  # a visible part of the back shows through


def binary_erosion_mask(mask, iterations=2):
    from scipy.ndimage import binary_erosion

    return binary_erosion(mask, iterations=iterations)
