"""gallery.geometry: the mesh's own normals, which the signatures check shader formulas with.

Without GL: points placed on known triangles of real models (the ant's long thin
capsule triangles included) are found on their triangle, with its barycentric
coordinates. With GL: the normals recomputed from the mesh agree with the renderer's
normal AOV, two independent computations of the same thing.
"""

from __future__ import annotations

import numpy as np
import pytest
from tonekit.gallery import geometry
from tonekit.renderer import Camera, Light, load_model


@pytest.mark.parametrize("name", ["builtin:ant", "builtin:bunny", "builtin:suzanne"])
def test_nearest_triangle_of_points_on_the_mesh(name):
    model = load_model(name)
    index = geometry._index(model)
    assert geometry._index(model) is index  # built once per model
    rng = np.random.default_rng(0)
    t = rng.integers(0, len(index.a), 3000)
    bary = rng.dirichlet([1.0, 1.0, 1.0], len(t))
    p = np.einsum("pc,pcx->px", bary, index.corners[t])
    tri, b, dist = index.nearest(p)
    assert dist.max() <= index.tolerance
    # the same triangle, or one that holds the same point (an edge or a duplicate face)
    same = tri == t
    assert same.mean() > 0.98
    assert np.allclose(b[same], bary[same], atol=1e-6)
    w = np.clip(b, 0.0, None)
    q = np.einsum("pc,pcx->px", w / w.sum(axis=1, keepdims=True), index.corners[tri])
    assert np.abs(q - p).max() <= 10 * index.tolerance


def test_cell_centres_cover_the_triangle_inside():
    for n in (1, 2, 5):
        w = geometry._cell_centres(n)
        assert len(w) == n * n and np.allclose(w.sum(axis=1), 1.0) and (w > 0).all()
        assert len(np.unique(np.round(w, 9), axis=0)) == n * n
    assert np.allclose(geometry._cell_centres(1), 1 / 3)


def test_exact_distance_off_the_mesh():
    index = geometry._index(load_model("builtin:ant"))
    t = np.arange(0, len(index.a), 97)
    corner = index.corners[t, 0]
    away = -index.unit_normal[t] * 0.01  # 0.01 off the corner, along the face normal
    d = index.distance((corner + away)[:, None, :], t[:, None])[:, 0]
    assert np.allclose(d, 0.01, rtol=1e-6)


@pytest.mark.gl
@pytest.mark.parametrize("name", ["builtin:ant", "builtin:spot", "builtin:suzanne"])
def test_mesh_normals_agree_with_the_normal_aov(name):
    from tonekit.renderer import Renderer, model_bounds

    model = load_model(name)
    cam = Camera.frame(model_bounds(model), direction=(1.0, 0.6, 0.9))
    tone = np.ones((2, 2, 4), np.float32)
    with Renderer(size=(96, 96)) as r:
        frame = r.render(model, tone, camera=cam, lights=[Light.directional((0, 1, 1))])
    m = frame.aovs["coverage"] > 0.5
    n, residual = geometry.mesh_normals(frame, cam, model, mask=m)
    aov = geometry.world_normals(frame, cam)
    angle = np.degrees(np.arccos(np.clip(np.sum(n * aov, axis=-1), -1.0, 1.0)))[m]
    assert np.percentile(angle, 99) < 0.05 and angle.mean() < 0.01, (angle.mean(), angle.max())
    radius = float(np.linalg.norm(np.subtract(*model_bounds(model)))) / 2
    assert np.percentile(residual[m], 99) < 1e-5 * radius
    assert not n[~m].any()


@pytest.mark.parametrize("direction", [(0.0, 1.0, 0.0), (-0.8, 1.0, 0.35), (0.3, 0.4, -0.9)])
def test_occluded_toward_is_the_cylinder_behind_a_sphere(direction):
    """A directional light's rays blocked by the unit sphere: the points within its radius
    of the axis through its centre along l, behind it (the sphere's triangles lie within
    the sphere, so a margin of 2 % on the radius)."""
    sphere = load_model("builtin:sphere")
    rng = np.random.default_rng(1)
    l_dir = np.asarray(direction) / np.linalg.norm(direction)
    pts = rng.uniform(-2.0, 2.0, (40000, 3)) - 3.0 * l_dir  # mostly behind it
    got = geometry.occluded_toward(pts, l_dir, sphere, eps=1e-6)
    along = pts @ l_dir
    r = np.linalg.norm(pts - np.outer(along, l_dir), axis=1)
    behind = along < -1.0
    assert got[behind & (r < 0.98)].all()
    assert not got[r > 1.0].any()
    assert not got[along > 1.0].any()  # in front of the sphere: nothing between it and light
    assert got[behind].sum() > 1000
