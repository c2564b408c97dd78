"""Pattern spaces: tonal art maps sampled at the surface's own coordinates (uv, object,
screen), checked against the art map itself on analytic quads."""

from __future__ import annotations

import numpy as np
import pytest
from tonekit.renderer import (
    Camera,
    GBuffer,
    Light,
    Look,
    LookError,
    Mesh,
    Renderer,
    RendererError,
    TonalArtMap,
)

from tonekit import generators

pytestmark = pytest.mark.gl

SIZE = 128


def quad(z: float = 0.0, half: float = 1.0) -> Mesh:
    h = half
    return Mesh(
        positions=[[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]],
        normals=[[0, 0, 1]] * 4,
        indices=[[0, 1, 2], [0, 2, 3]],
        uvs=[[0, 0], [1, 0], [1, 1], [0, 1]],
    )


@pytest.fixture(scope="module")
def tam():
    return TonalArtMap(generators.make_art_maps("stipple", (64, 64), levels=4, rng=1))


@pytest.fixture(scope="module")
def renderer():
    with Renderer(size=(SIZE, SIZE)) as r:
        yield r


CAM = Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fov=40.0)
#: Light along the surface: x = max(n . l, 0) = 0, so every pixel shows the darkest level.
GRAZING = [Light.directional((1.0, 0.0, 0.0))]


def test_screen_space_shows_the_darkest_level_texel_for_texel(renderer, tam):
    f = renderer.render(
        quad(),
        tam,
        camera=CAM,
        lights=GRAZING,
        look=Look(pattern_space="screen", pattern_scale=1.0, samples=1),
    )
    level = tam.mips[0][0, -1]  # x = 0: the darkest level, full-detail row
    inside = f.aovs["coverage"] > 0.5
    rows, cols = np.nonzero(inside)
    # screen pixel (col, row) samples texel (col, H - 1 - row) of the level (GL's y is up)
    expect = level[(SIZE - 1 - rows) % 64, cols % 64]
    np.testing.assert_allclose(f.color[rows, cols, :3], expect[:, :3], atol=1.5 / 255)


def test_uv_space_follows_the_texture_coordinates(renderer, tam):
    f = renderer.render(
        quad(),
        tam,
        camera=CAM,
        lights=GRAZING,
        look=Look(pattern_space="uv", pattern_scale=64.0, samples=1),
    )
    level = tam.mips[0][0, -1]
    inside = f.aovs["coverage"] > 0.5
    uv = f.aovs["uv"][inside]
    # one tile per uv unit: the texel under (u, v); nearest texel, as the pattern is magnified
    tx = np.clip((uv[:, 0] * 64).astype(int), 0, 63)
    ty = np.clip((uv[:, 1] * 64).astype(int), 0, 63)
    got = f.color[inside][:, 0]
    want = level[ty, tx, 0]
    assert np.corrcoef(got, want)[0, 1] > 0.8


def _shifted_agreement(renderer, tam, space):
    """Luma correlation of two renders whose cameras are 12 px apart, compared 12 px apart."""
    px_per_unit = SIZE / (2 * 3.0 * np.tan(np.radians(20.0)))
    dx = 12.0 / px_per_unit
    look = Look(pattern_space=space, pattern_scale=40.0 if space == "object" else 1.0, samples=1)
    a = renderer.render(quad(half=3.0), tam, camera=CAM, lights=GRAZING, look=look).color
    moved = Camera(eye=(dx, 0.0, 3.0), target=(dx, 0.0, 0.0), fov=40.0)
    b = renderer.render(quad(half=3.0), tam, camera=moved, lights=GRAZING, look=look).color
    # a world point at column c in a is at column c - 12 in b
    return float(np.corrcoef(a[:, 12:, 0].ravel(), b[:, :-12, 0].ravel())[0, 1])


def test_object_space_marks_move_with_the_surface_screen_space_marks_do_not(renderer, tam):
    assert _shifted_agreement(renderer, tam, "object") > 0.9
    assert _shifted_agreement(renderer, tam, "screen") < 0.3


def test_the_same_formulas_in_the_deferred_pass(renderer, tam):
    look = Look(pattern_space="screen", pattern_scale=1.0, samples=1)
    f = renderer.render(quad(), tam, camera=CAM, lights=GRAZING, look=look)
    g = renderer.shade(GBuffer.from_aovs(f.aovs, CAM), tam, camera=CAM, lights=GRAZING, look=look)
    inside = f.aovs["coverage"] > 0.5
    np.testing.assert_allclose(g.color[inside], f.color[inside], atol=1 / 255)


def test_tone_space_and_pattern_spaces_refuse_the_other_texture(renderer, tam):
    tone = np.ones((4, 8, 4), np.float32)
    with pytest.raises(RendererError, match="samples a tonal art map"):
        renderer.render(quad(), tone, camera=CAM, look=Look(pattern_space="object"))
    with pytest.raises(RendererError, match="a tonal art map is sampled in a pattern space"):
        renderer.render(quad(), tam, camera=CAM)
    with pytest.raises(LookError, match="pattern_scale: 2.0 sets the mark size of a pattern space"):
        Look(pattern_scale=2.0)
    with pytest.raises(RendererError, match="at least 2 tone levels"):
        TonalArtMap(np.ones((1, 8, 8, 4), np.float32))
    with pytest.raises(RendererError, match="mip 1 must be half of mip 0"):
        TonalArtMap([np.ones((2, 8, 8, 4), np.float32), np.ones((2, 8, 4, 4), np.float32)])


def test_art_map_mips_are_the_drawn_ones(renderer):
    """Far away (a tiny quad) the sampler reads the drawn coarse levels, which keep the
    level's darkness (a filtered chain would too, but also blur marks to grey: the drawn
    chain keeps ink, so the darkest pixels stay dark)."""
    maps = generators.make_art_maps("hatching", (128, 128), levels=4, rng=0)
    tam = TonalArtMap(maps)
    far = Camera(eye=(0.0, 0.0, 12.0), target=(0.0, 0.0, 0.0), fov=40.0)
    look = Look(pattern_space="object", pattern_scale=128.0, samples=1)
    f = renderer.render(quad(), tam, camera=far, lights=GRAZING, look=look)
    from tonekit.renderer.gpu import srgb_to_linear

    def lum(frame):
        c = frame.color[frame.aovs["coverage"] > 0.5][:, :3].astype(np.float64)
        return srgb_to_linear(c) @ [0.2126, 0.7152, 0.0722]

    drawn = lum(f)
    assert abs((1 - drawn.mean()) - tam.level_darkness()[0, -1]) < 0.05  # the level's tone
    filtered = lum(
        renderer.render(quad(), TonalArtMap(maps[0]), camera=far, lights=GRAZING, look=look)
    )  # the GPU's own (filtered) mips
    # drawn marks stay ink; filtered ones average toward a grey of the same tone
    assert np.percentile(drawn, 5) < np.percentile(filtered, 5) - 0.05


def test_uv_space_needs_texture_coordinates(renderer, tam):
    bare = Mesh(
        positions=[[-1, -1, 0], [1, -1, 0], [1, 1, 0]],
        normals=[[0, 0, 1]] * 3,
        indices=[[0, 1, 2]],
        name="bare",
    )
    with pytest.raises(RendererError, match="pattern_space 'uv' needs texture coordinates; bare"):
        renderer.render(bare, tam, camera=CAM, look=Look(pattern_space="uv"))
