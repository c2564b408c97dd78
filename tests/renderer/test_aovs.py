"""Every AOV against closed-form values from each pixel's ray (analytic sphere and planes).

Tolerances: the sphere is a 192 x 96 UV sphere (chord error < 2e-4, interpolated normals
within ~1e-3 of the true normal); float32 everywhere. Values are compared only on pixels
whose ray passes within 0.85 radius of the centre (well inside the silhouette), so MSAA
edges and faceting at grazing angles play no part.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from renderer_helpers import SIZE, quad, ray_plane, ray_sphere, solid_tone, unit, uv_sphere
from tonekit.renderer import Camera, Light, Look

pytestmark = pytest.mark.gl

CAM = Camera(eye=(0.4, 0.3, 3.5), target=(0, 0, 0), fov=40.0, near=0.5, far=10.0)
# Looks off-centre: the per-point view vector differs from the camera forward f.
OFF = Camera(eye=(0.0, 0.0, 3.0), target=(0.9, 0.5, 0.0), fov=60.0, near=0.5, far=10.0)
TONE = solid_tone((1, 1, 1, 1))
ATOL = 4e-3


def render(renderer, model, look=None, camera=CAM, lights=None, tone=TONE, **kw):
    return renderer.render(
        model,
        tone,
        camera=camera,
        lights=lights or [Light.directional((0.3, 0.6, 1.0))],
        look=look or Look(),
        **kw,
    )


def test_lambert_x_depth_normal_coverage(renderer, sphere):
    light = Light.directional((-0.5, 0.8, 0.6))
    f = render(renderer, sphere, lights=[light])
    p, n, m = ray_sphere(CAM, SIZE)
    assert m.sum() > 1000
    assert_allclose(f.aovs["x"][m], np.maximum(n @ unit(light.vector), 0)[m], atol=ATOL)
    depth = (p - CAM.eye) @ np.asarray(CAM.forward)
    assert_allclose(f.aovs["depth"][m], depth[m], rtol=1e-3)
    view_n = n @ CAM.view_matrix()[:3, :3].T
    assert_allclose(f.aovs["normal"][m], view_n[m], atol=ATOL)
    assert (f.aovs["coverage"][m] == 1).all()
    # Outside the sphere: nothing, and every AOV is 0 there.
    d = CAM.ray_directions(SIZE)
    oc = np.asarray(CAM.eye)
    miss = np.sqrt(np.maximum(oc @ oc - (d @ oc) ** 2, 0)) > 1.1
    assert miss.sum() > 500
    for name in ("coverage", "depth", "x", "D", "alpha"):
        assert (f.aovs[name][miss] == 0).all(), name
    assert (f.aovs["normal"][miss] == 0).all()


def test_point_light_lambert(renderer, sphere):
    lp = np.array([1.5, 2.0, 2.5])
    f = render(renderer, sphere, lights=[Light.point(lp)])
    p, n, m = ray_sphere(CAM, SIZE)
    x = np.maximum(np.sum(n * unit(lp - p), -1), 0)
    assert_allclose(f.aovs["x"][m], x[m], atol=ATOL)


def test_lambert_sum_and_half_lambert(renderer, sphere):
    lights = [
        Light.directional((1, 0.2, 0.5), 0.6),
        Light.point((-2, 1, 2), 0.5),
        Light.directional((0, -1, 0.3), 0.3),
    ]
    p, n, m = ray_sphere(CAM, SIZE)
    f = render(renderer, sphere, Look(x_source="lambert_sum"), lights=lights)
    x = np.zeros(SIZE[::-1])
    for li in lights:
        ldir = unit(li.vector) if li.kind == "directional" else unit(np.asarray(li.vector) - p)
        x += li.intensity * np.maximum(np.sum(n * ldir, -1), 0)
    assert_allclose(f.aovs["x"][m], np.clip(x, 0, 1)[m], atol=ATOL)
    f = render(renderer, sphere, Look(x_source="half_lambert"), lights=lights)
    assert_allclose(f.aovs["x"][m], (0.5 * n @ unit(lights[0].vector) + 0.5)[m], atol=ATOL)


POINTS = [
    Light.point((2.0, 1.0, 2.0)),
    Light.point((-1.5, 2.5, 1.0)),
    Light.point((0.5, -2.0, 3.0)),
]


def loop_direction(p, lights):
    """Eq. 2 as the paper computes it: an explicit loop over the lights."""
    acc = np.zeros_like(p)
    for li in lights:
        acc += np.asarray(li.vector) - p
    return unit(acc)


def test_light_direction_sources_match_the_loop(renderer, sphere):
    p, n, m = ray_sphere(CAM, SIZE)
    dirv = loop_direction(p, POINTS)
    f = render(
        renderer,
        sphere,
        Look(x_source="light_direction_normal", detail_source="light_direction", params={"r": 2.0}),
        lights=POINTS,
    )
    assert_allclose(f.aovs["x"][m], np.maximum(np.sum(n * dirv, -1), 0)[m], atol=ATOL)
    assert_allclose(f.aovs["D"][m], np.maximum(np.sum(n * dirv, -1), 0)[m] ** 2, atol=ATOL)
    f = render(renderer, sphere, Look(x_source="light_direction_key"), lights=POINTS)
    key = unit(np.asarray(POINTS[0].vector) - p)
    assert_allclose(f.aovs["x"][m], np.maximum(np.sum(dirv * key, -1), 0)[m], atol=ATOL)


def test_light_direction_directional_is_the_limit(renderer, sphere):
    """A directional light acts as a point light at infinity: Dir = its direction."""
    lights = [*POINTS, Light.directional((0.0, 1.0, 1.0))]
    p, n, m = ray_sphere(CAM, SIZE)
    f = render(renderer, sphere, Look(x_source="light_direction_normal"), lights=lights)
    assert_allclose(f.aovs["x"][m], np.maximum(n @ unit((0, 1, 1)), 0)[m], atol=ATOL)


def test_detail_constant_depth_focus(renderer, sphere):
    p, n, m = ray_sphere(CAM, SIZE)
    f = render(renderer, sphere, Look(detail_source="constant", params={"c": 0.3}))
    assert_allclose(f.aovs["D"][m], 0.3, atol=1e-6)
    z = (p - CAM.eye) @ np.asarray(CAM.forward)
    f = render(renderer, sphere, Look(detail_source="depth", params={"z_min": 2.5, "z_max": 3.0}))
    expect = np.clip(1 - np.log(z / 2.5) / np.log(3.0 / 2.5), 0, 1)
    assert 0.1 < expect[m].mean() < 0.9
    assert_allclose(f.aovs["D"][m], expect[m], atol=ATOL)
    assert f.info["params"]["r"] == pytest.approx(3.0 / 2.5)
    zc, zm, r = 2.75, 0.05, 4.0
    f = render(
        renderer, sphere, Look(detail_source="focus", params={"focus": zc, "z_min": zm, "r": r})
    )
    dist = np.linalg.norm(p - CAM.eye, axis=-1)
    far = 1 - np.log(dist / (zc + zm)) / np.log((zc + r * zm) / (zc + zm))
    near = 1 - np.log(dist / (zc - zm)) / np.log((zc - r * zm) / (zc - zm))
    expect = np.clip(np.where(dist > zc + zm, far, np.where(dist < zc - zm, near, 1.0)), 0, 1)
    assert (expect[m] == 1).any() and (expect[m] < 0.5).any()
    assert_allclose(f.aovs["D"][m], expect[m], atol=ATOL)


def test_detail_orientation_highlight(renderer, sphere):
    light = Light.directional((0.5, 0.5, 1.0))
    p, n, m = ray_sphere(CAM, SIZE)
    v = unit(np.asarray(CAM.eye) - p)
    f = render(renderer, sphere, Look(detail_source="orientation", params={"r": 2.5}))
    assert_allclose(f.aovs["D"][m], (np.abs(np.sum(n * v, -1)) ** 2.5)[m], atol=ATOL)
    l_ = unit(light.vector)
    refl = 2 * (n @ l_)[..., None] * n - l_  # reflect(-l, n)
    f = render(renderer, sphere, Look(detail_source="highlight", params={"s": 8}), lights=[light])
    assert_allclose(f.aovs["D"][m], (np.abs(np.sum(v * refl, -1)) ** 8)[m], atol=ATOL)
    f = render(
        renderer,
        sphere,
        Look(detail_source="highlight", params={"s": 8, "highlight_model": "blinn"}),
        lights=[light],
    )
    h = unit(l_ + v)
    assert_allclose(f.aovs["D"][m], (np.maximum(np.sum(n * h, -1), 0) ** 8)[m], atol=ATOL)


def test_detail_angle_uses_forward_not_view_vector(renderer, sphere):
    p, n, m = ray_sphere(OFF, SIZE)
    assert m.sum() > 200
    fwd = np.asarray(OFF.forward)
    f = render(renderer, sphere, Look(detail_source="angle"), camera=OFF)
    expect = 1 - np.arccos(np.clip(-n @ fwd, -1, 1)) / math.pi
    assert_allclose(f.aovs["D"][m], expect[m], atol=ATOL)
    # With the per-point view vector instead the values differ clearly: the test can fail.
    v = unit(np.asarray(OFF.eye) - p)
    wrong = 1 - np.arccos(np.clip(np.sum(n * v, -1), -1, 1)) / math.pi
    assert np.abs(wrong[m] - expect[m]).max() > 0.05


def test_plane_uv_depth_and_alpha(renderer):
    cam = Camera(eye=(0.3, -0.2, 2.0), target=(0, 0, 0), fov=50, near=0.5, far=5)
    tone = solid_tone((1, 1, 1, 0.4))
    f = render(renderer, quad(0.0, half=1.5), camera=cam, tone=tone)
    p = ray_plane(cam, SIZE, z=0.0)
    inside = (np.abs(p[..., 0]) < 1.4) & (np.abs(p[..., 1]) < 1.4)
    assert inside.all()  # the quad fills the view
    assert_allclose(f.aovs["uv"][inside], ((p[..., :2] + 1.5) / 3.0)[inside], atol=1e-4)
    assert_allclose(f.aovs["depth"], (p - cam.eye) @ np.asarray(cam.forward), rtol=1e-5)
    assert_allclose(f.aovs["alpha"], 0.4, atol=1e-6)


def test_shape_abstraction_sphere_on_plane(renderer):
    """n' = normalize(mix(n, p - c, s)) with c the bounds centre."""
    cam = Camera(eye=(0, 0, 2.0), target=(0, 0, 0), fov=50, near=0.5, far=5)
    light = Light.directional((0.7, 0.2, 0.4))
    plane = quad(0.0, half=1.5, n=8)
    p = ray_plane(cam, SIZE)
    for s in (1.0, 0.5):
        f = render(
            renderer, plane, Look(shape="sphere", shape_amount=s), camera=cam, lights=[light]
        )
        n_abs = unit(p)  # bounds centre = origin
        n_s = unit((1 - s) * np.array([0, 0, 1.0]) + s * n_abs)
        assert_allclose(f.aovs["x"], np.maximum(n_s @ unit(light.vector), 0), atol=2e-4)
        view_n = n_s @ cam.view_matrix()[:3, :3].T
        assert_allclose(f.aovs["normal"], view_n, atol=2e-4)
    # Driven by detail: s = amount * (1 - D); c = 0 -> full abstraction, c = 1 -> none.
    f0 = render(
        renderer,
        plane,
        Look(shape="sphere", shape_detail=True, params={"c": 0.0}),
        camera=cam,
        lights=[light],
    )
    f1 = render(
        renderer,
        plane,
        Look(shape="sphere", shape_detail=True, params={"c": 1.0}),
        camera=cam,
        lights=[light],
    )
    assert_allclose(f0.aovs["x"], np.maximum(unit(p) @ unit(light.vector), 0), atol=2e-4)
    assert_allclose(f1.aovs["x"], np.maximum(unit(light.vector)[2], 0), atol=2e-4)


def test_shape_ellipsoid_and_smooth_replace_wrong_normals(renderer):
    """Normals deliberately wrong: the abstracted normal alone must give the true shading."""
    scale = (1.0, 0.6, 0.8)
    true = uv_sphere(96, 48, scale=scale)
    fake = type(true)(
        positions=true.positions,
        normals=np.tile([0, 0, 1.0], (len(true.positions), 1)),
        indices=true.indices,
        uvs=true.uvs,
    )
    cam = Camera(eye=(0, 0, 3.0), target=(0, 0, 0), fov=40, near=0.5, far=6)
    light = Light.directional((0.4, 0.5, 0.8))
    ref = render(renderer, true, camera=cam, lights=[light])
    m = ref.aovs["coverage"] > 0
    from scipy.ndimage import binary_erosion

    m = binary_erosion(m, iterations=4)
    ell = render(renderer, fake, Look(shape="ellipsoid"), camera=cam, lights=[light])
    assert_allclose(ell.aovs["x"][m], ref.aovs["x"][m], atol=2e-3)
    smooth = render(
        renderer,
        fake,
        Look(shape="smooth", params={"smooth_iterations": 0}),
        camera=cam,
        lights=[light],
    )
    assert_allclose(smooth.aovs["x"][m], ref.aovs["x"][m], atol=2e-2)
    flat = render(renderer, fake, camera=cam, lights=[light])
    assert np.abs(flat.aovs["x"][m] - ref.aovs["x"][m]).max() > 0.3  # the fake normals show


def test_per_vertex_interpolates_vertex_values(renderer):
    """Per-vertex x is the (perspective-correct = world barycentric) mix of vertex values."""
    cam = Camera(eye=(0, 0, 2.0), target=(0, 0, 0), fov=50, near=0.5, far=5)
    lp = np.array([0.2, 0.3, 0.5])  # close point light: x varies non-linearly across the quad
    plane = quad(0.0, half=1.5, n=1)
    f = render(renderer, plane, Look(per_vertex=True), camera=cam, lights=[Light.point(lp)])
    g = render(renderer, plane, Look(), camera=cam, lights=[Light.point(lp)])
    verts = plane.positions.astype(np.float64)
    xv = np.maximum(unit(lp - verts)[:, 2], 0)
    p = ray_plane(cam, SIZE)
    # Triangles (0,1,3) and (0,3,2) of the 2x2 vertex grid; barycentrics in the xy plane.
    u = (p[..., 0] + 1.5) / 3.0
    v = (p[..., 1] + 1.5) / 3.0
    lower = u >= v  # triangle (0, 1, 3)
    expect = np.where(
        lower,
        (1 - u) * xv[0] + (u - v) * xv[1] + v * xv[3],
        (1 - v) * xv[0] + (v - u) * xv[2] + u * xv[3],
    )
    edge = np.abs(u - v) > 0.03
    assert_allclose(f.aovs["x"][edge], expect[edge], atol=2e-4)
    x_pix = np.maximum(unit(lp - p)[..., 2], 0)
    assert_allclose(g.aovs["x"], x_pix, atol=2e-4)
    assert np.abs(f.aovs["x"] - g.aovs["x"]).max() > 0.2  # the two modes really differ
