"""Deferred shading of G-buffer passes: the same formulas as the mesh pass, from pixels."""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest
from tonekit.renderer import (
    Camera,
    GBuffer,
    Light,
    Look,
    Renderer,
    RendererError,
    load_model,
    model_bounds,
)
from tonekit.renderer.gbuffer import camera_rays
from tonekit.renderer.look import DETAIL_SOURCES, X_SOURCES

from tonekit import generators

pytestmark = pytest.mark.gl

SIZE = (64, 48)


@pytest.fixture(scope="module")
def scene():
    model = load_model("builtin:torus")
    camera = Camera(eye=(0.6, 1.4, 2.6), target=(0.0, 0.0, 0.0), near=0.5, far=8.0)
    lights = [Light.directional((-0.4, 0.8, 0.6)), Light.point((1.5, 1.0, 1.5), 0.7)]
    tone = generators.generate("xtoon_lod", (32, 64), rng=0)
    with Renderer(size=SIZE) as r:
        yield r, model, camera, lights, tone


def _interior(coverage: np.ndarray) -> np.ndarray:
    mask = (coverage > 0.5).astype(np.uint8)
    return cv2.erode(mask, np.ones((5, 5), np.uint8)).astype(bool)  # > 1 px inside


@pytest.mark.parametrize(("x", "d"), list(itertools.product(X_SOURCES, DETAIL_SOURCES)))
def test_round_trip_render_aovs_then_shade(scene, x, d):
    """render --samples 1 --aov, then shade those AOVs: the forward render's colour."""
    r, model, camera, lights, tone = scene
    look = Look(x_source=x, detail_source=d, samples=1)
    forward = r.render(model, tone, camera=camera, lights=lights, look=look)
    gb = GBuffer.from_aovs(forward.aovs, camera)
    bounds = model_bounds(model)  # the automatic depth/focus range of the forward render
    deferred = r.shade(gb, tone, camera=camera, lights=lights, look=look, bounds=bounds)
    inside = _interior(forward.aovs["coverage"])
    assert inside.sum() > 300
    err = np.abs(deferred.color - forward.color)[inside] * 255.0
    assert np.percentile(err, 99) <= 2.0, (x, d, np.percentile(err, 99))
    np.testing.assert_allclose(deferred.aovs["x"][inside], forward.aovs["x"][inside], atol=2e-3)
    np.testing.assert_allclose(deferred.aovs["D"][inside], forward.aovs["D"][inside], atol=2e-3)
    bg = forward.aovs["coverage"] == 0
    np.testing.assert_allclose(deferred.color[bg], forward.color[bg], atol=1e-6)


def test_depth_pass_rebuilds_the_world_position(scene):
    r, model, camera, lights, tone = scene
    f = r.render(model, tone, camera=camera, lights=lights, look=Look(samples=1))
    gb = GBuffer.from_aovs(f.aovs, camera)
    p = gb.world_positions(camera)
    inside = _interior(f.aovs["coverage"])
    # every rebuilt point lies on the torus: distance to the ring of radius 0.75 is 0.25
    ring = np.linalg.norm(p[..., [0, 2]], axis=-1)
    tube = np.hypot(ring - 0.75, p[..., 1])
    np.testing.assert_allclose(tube[inside], 0.25, atol=0.01)
    rays = camera_rays(camera, SIZE)
    np.testing.assert_allclose(rays @ np.asarray(camera.forward), 1.0, atol=1e-12)


def test_partial_coverage_is_renormalised_and_composited(scene):
    """A silhouette pixel of a filtered pass: short normal, mixed position, coverage 0.5."""
    r, *_, tone = scene
    n = np.zeros((*SIZE[::-1], 3), np.float32)
    n[..., 2] = 1.0
    cov = np.ones(SIZE[::-1], np.float32)
    cov[:, : SIZE[0] // 2] = 0.5
    n_short = n * cov[..., None]  # filtered with the background's zero normal
    cam = Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0))
    pos = np.zeros_like(n)  # plane z = 0, mixed with the background's zero: still zero
    white = np.ones((4, 8, 4), np.float32)
    f = r.shade(
        GBuffer(normal=n_short, position=pos * cov[..., None], coverage=cov),
        white,
        camera=cam,
        lights=[Light.directional((0, 0, 1))],
        look=Look(background=(0, 0, 0, 0)),
    )
    np.testing.assert_allclose(f.color[:, : SIZE[0] // 2, 3], 0.5, atol=1 / 255)
    np.testing.assert_allclose(f.color[:, SIZE[0] // 2 :, 3], 1.0, atol=1 / 255)
    # straight alpha: the half-covered pixels keep the full tone colour
    np.testing.assert_allclose(f.color[:, :4, :3], 1.0, atol=1 / 255)
    np.testing.assert_allclose(f.aovs["x"][:, :4], 1.0, atol=1e-5)  # n renormalised


@pytest.mark.parametrize(
    ("look", "kwargs", "match"),
    [
        (
            Look(detail_source="orientation"),
            {"depth": None},
            "detail 'orientation' needs a position pass or a depth pass and a camera; the passes "
            "have coverage, normal",
        ),
        (
            Look(),
            {"depth": None, "lights": [Light.point((1, 1, 1))]},
            "tone 'lambert' needs a position pass or a depth pass and a camera",
        ),
        (Look(alpha="naive"), {}, "alpha 'naive' blends the hidden surfaces"),
        (Look(shape="sphere"), {}, "shape 'sphere' needs a mesh"),
        (Look(blend=True), {}, "blend needs a diffuse colour pass"),
    ],
)
def test_what_the_passes_lack_is_named(scene, look, kwargs, match):
    r, *_, tone = scene
    n = np.zeros((*SIZE[::-1], 3), np.float32)
    n[..., 2] = 1.0
    passes = {"normal": n, "depth": np.full(SIZE[::-1], 3.0), "coverage": np.ones(SIZE[::-1])}
    kwargs = dict(kwargs)
    lights = kwargs.pop("lights", None)
    passes.update(kwargs)
    cam = Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0))
    gb = GBuffer(**{k: v for k, v in passes.items() if v is not None})
    with pytest.raises(RendererError, match=match):
        r.shade(gb, tone, camera=cam, look=look, lights=lights)


def test_bad_passes_are_refused():
    n = np.zeros((4, 6, 3), np.float32)
    with pytest.raises(RendererError, match="every pass must have the same size"):
        GBuffer(normal=n, depth=np.ones((4, 5)))
    with pytest.raises(RendererError, match=r"normal pass must be \(H, W, 3\)"):
        GBuffer(normal=np.zeros((4, 6)))
    with pytest.raises(RendererError, match="coverage pass must be in"):
        GBuffer(normal=n, coverage=np.full((4, 6), 2.0))


def test_outline_and_blend_from_the_passes(scene):
    """Outlines come from the passes' AOVs; --blend multiplies by the diffuse pass (linear)."""
    r, model, camera, lights, tone = scene
    look = Look(detail_source="depth", samples=1, outline=True)
    forward = r.render(model, tone, camera=camera, lights=lights, look=look)
    gb = GBuffer.from_aovs(forward.aovs, camera)
    deferred = r.shade(
        gb, tone, camera=camera, lights=lights, look=look, bounds=model_bounds(model)
    )
    inside = _interior(forward.aovs["coverage"])
    err = np.abs(deferred.color - forward.color)[inside] * 255.0
    assert np.percentile(err, 99) <= 2.0
    ink = (forward.color[..., :3].max(axis=-1) < 0.05) & (forward.aovs["coverage"] > 0.5)
    assert ink.sum() > 20  # the outline is there, and the deferred one matches it
    red = np.zeros((*SIZE[::-1], 4), np.float32)
    red[..., 0], red[..., 3] = 0.5, 1.0  # linear 0.5 red
    blended = r.shade(
        GBuffer(normal=gb.normal, depth=gb.depth, coverage=gb.coverage, diffuse=red),
        np.ones((4, 8, 4), np.float32),
        camera=camera,
        lights=lights,
        look=Look(blend=True, samples=1),
        bounds=model_bounds(model),
    )
    srgb_half = 1.055 * 0.5 ** (1 / 2.4) - 0.055  # linear 0.5 x white tone, encoded
    np.testing.assert_allclose(blended.color[inside][:, 0], srgb_half, atol=1.5 / 255)
    np.testing.assert_allclose(blended.color[inside][:, 1:3], 0.0, atol=1 / 255)
