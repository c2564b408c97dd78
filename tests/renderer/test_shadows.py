"""Cast shadows on analytic scenes: the shadow maps against closed forms.

Every scene is seen from straight above (a plane parallel to the image: pixels have one
size on it) and measured on the AOVs: ``object`` says which surface a pixel is, ``shadow``
the key light's visibility there. A directional light's shadow of a sphere is an ellipse
(its centre and area from the light's direction), a box resting on a plane casts a shadow
that starts at the contact edge, and a lit plane at any angle to the light casts none on
itself (no acne); a point light straight above a sphere casts a disc.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from renderer_helpers import box, ground, ray_ground, tilted_plane, top_down_camera, unit, uv_sphere
from tonekit.renderer import Camera, Drawable, FrameSettings, Light, Look, RendererError

SIZE = (128, 128)
MAP = 1024
FRAME = FrameSettings(samples=1, shadow_map_size=MAP)
WHITE = np.ones((2, 8, 4), np.float32)


@pytest.fixture(scope="module")
def r():
    from tonekit.renderer import Renderer

    try:
        renderer = Renderer(size=SIZE)
    except RendererError as exc:
        pytest.skip(f"no OpenGL context: {exc}")
    yield renderer
    renderer.release()


def _draw(r, meshes, camera, light, *, look=None, frame=FRAME, casting=None):
    look = look or Look()
    casting = casting or [True] * len(meshes)
    ds = [
        Drawable((m,), WHITE, look, object=i, name=m.name, casts_shadows=c)
        for i, (m, c) in enumerate(zip(meshes, casting, strict=True))
    ]
    return r.render_scene(ds, camera=camera, lights=[light], frame=frame)


def _pixel_area(camera) -> float:
    """World area of one pixel on the plane y = 0 (parallel to the image)."""
    h = camera.eye[1]
    side = 2 * h * math.tan(math.radians(camera.fov) / 2) / SIZE[1]
    return side * side


@pytest.mark.parametrize("ground_casts", [True, False])
@pytest.mark.parametrize(
    "direction",
    [(-1.0, 1.0, 0.0), (0.6, 1.0, -0.8), (0.0, 1.0, 1.2), (-0.5, 2.0, -0.3)],
)
def test_a_spheres_shadow_is_the_ellipse_of_the_closed_form(r, direction, ground_casts):
    """The sphere (centre c, radius R) seen from the light is a cylinder of radius R along l,
    cut by the plane y = 0: an ellipse centred at c - (c_y / l_y) l, of area pi R^2 / l_y.
    (The camera looks down from below the sphere, which it does not see.) A ground that
    casts nothing leaves the map fitted to the sphere alone: the ground lies beyond its far
    plane, behind the caster, and is shadowed the same."""
    c, radius = np.array([0.0, 1.0, 0.0]), 0.3
    l_dir = unit(direction)
    centre = c - c[1] / l_dir[1] * l_dir
    cam = top_down_camera(centre=(centre[0], centre[2]), height=0.6, fov=90.0)
    sphere = uv_sphere(128, 64, radius=radius, centre=c, name="sphere")
    f = _draw(
        r,
        [sphere, ground(half=3.0, centre=(centre[0], centre[2]))],
        cam,
        Light.directional(l_dir, shadows=True),
        casting=[True, ground_casts],
    )
    assert (f.aovs["object"] == 1).all()  # only the ground in view
    dark = 1.0 - f.aovs["shadow"]  # the shadowed fraction of each pixel
    area = dark.sum() * _pixel_area(cam)
    want = math.pi * radius**2 / l_dir[1]
    assert area == pytest.approx(want, rel=0.02), (area, want)
    points = ray_ground(cam, SIZE)
    found = (points * dark[..., None]).sum(axis=(0, 1)) / dark.sum()
    # the centre within 2 % of the ellipse's size (its major axis 2 R / l_y)
    assert np.linalg.norm(found[[0, 2]] - centre[[0, 2]]) < 0.02 * 2 * radius / l_dir[1]
    assert dark[0].max() == 0.0 and dark[-1].max() == 0.0  # all of it in view


def test_a_sphere_shadows_its_own_far_side(r):
    c = np.array([0.0, 1.0, 0.0])
    sphere = uv_sphere(96, 48, radius=0.3, centre=c, name="sphere")
    cam = Camera(eye=(2.0, 1.5, 2.0), target=(0, 0.7, 0), fov=40)
    f = _draw(r, [sphere, ground(half=3.0)], cam, Light.directional((-1, 1, 0.2), shadows=True))
    v = f.aovs["shadow"][f.aovs["object"] == 0]
    assert v.max() == 1.0 and v.min() < 0.01


@pytest.mark.parametrize("elevation", [25.0, 45.0, 70.0])
def test_a_box_resting_on_a_plane_casts_a_shadow_from_its_contact_edge(r, elevation):
    """A unit box on y = 0 lit from -x: its shadow on the ground starts at its +x face
    (x = 0.5) within a pixel, and ends at 0.5 + 1 / tan(elevation) (its top edge's)."""
    e = math.radians(elevation)
    light = Light.directional((-math.cos(e), math.sin(e), 0.0), shadows=True)
    cube = box((-0.5, 0.0, -0.5), (0.5, 1.0, 0.5), name="box")
    length = 1.0 / math.tan(e)
    # above the shadow's middle: the box's +x face turns its back to the camera's rays
    cam = top_down_camera(centre=(0.5 + length / 2, 0.0), height=1.2 * length + 1.5, fov=50.0)
    f = _draw(r, [cube, ground(half=4.0)], cam, light)
    points = ray_ground(cam, SIZE)
    px = math.sqrt(_pixel_area(cam))
    rows = np.abs(points[:, 0, 2]) < 0.35  # rows across the box's middle
    starts, ends = [], []
    for i in np.flatnonzero(rows):
        ground_px = np.flatnonzero((f.aovs["object"][i] == 1) & (points[i, :, 0] > 0.0))
        dark = ground_px[f.aovs["shadow"][i, ground_px] < 0.5]
        assert dark.size, "no shadow beside the box"
        starts.append(points[i, dark.min(), 0])
        ends.append(points[i, dark.max(), 0])
        # every ground pixel between the box and the shadow's end is dark (no gap)
        assert dark.size == dark.max() - dark.min() + 1
    # the first dark pixel's centre lies within a pixel of the contact edge x = 0.5
    assert max(abs(s - 0.5) for s in starts) <= px, (starts, px)
    assert np.median(ends) == pytest.approx(0.5 + length, abs=2 * px)


@pytest.mark.parametrize("angle", [10, 20, 30, 40, 50, 60, 70, 80])
def test_a_lit_plane_casts_no_shadow_on_itself_at_any_angle_to_the_light(r, angle):
    """No acne: of a plane at 10 to 80 degrees to the light, at most 0.1 % of the pixels
    are (even partly) shadowed."""
    a = math.radians(angle)
    plane = tilted_plane(0.0, half=1.5)
    light = Light.directional((math.cos(a), math.sin(a), 0.3 * math.cos(a)), shadows=True)
    cam = Camera(eye=(0.4, 3.0, 2.0), target=(0, 0, 0), fov=50, near=0.1, far=20)
    f = _draw(r, [plane], cam, light)
    v = f.aovs["shadow"][f.aovs["object"] == 0]
    assert v.size > 0.3 * SIZE[0] * SIZE[1]
    assert (v < 0.99).mean() <= 0.001, (angle, (v < 0.99).mean())


def test_a_lit_sphere_does_not_shadow_its_own_lit_side(r):
    """Self-shadowing without acne: where n . l > 0.05 the sphere is lit (its terminator
    shades itself, which x = n . l already does)."""
    sphere = uv_sphere(96, 48, radius=1.0, name="sphere")
    cam = Camera(eye=(0.0, 0.5, 4.0), target=(0, 0, 0), fov=40)
    light = Light.directional((-0.6, 0.5, 0.6), shadows=True)
    f = _draw(r, [sphere], cam, light)
    n_view = f.aovs["normal"]
    n = n_view @ cam.view_matrix()[:3, :3]  # view -> world
    nl = n @ unit(light.vector)
    lit = (f.aovs["object"] == 0) & (nl > 0.05)
    assert lit.sum() > 1000
    assert (f.aovs["shadow"][lit] < 0.99).mean() <= 0.001


def test_an_object_shadows_itself():
    """A floating plate and the ground below it as one mesh: the plate's shadow falls on its
    own object, the rectangle of the plate moved by h l_xz / l_y."""
    from tonekit.renderer import Mesh, Renderer

    plate = ground(1.0, half=0.4, n=2)
    floor = ground(0.0, half=3.0)
    both = Mesh(
        positions=np.concatenate([plate.positions, floor.positions]),
        normals=np.concatenate([plate.normals, floor.normals]),
        indices=np.concatenate([plate.indices, floor.indices + len(plate.positions)]),
        name="both",
    )
    l_dir = unit((0.5, 1.0, 0.2))
    shift = -1.0 / l_dir[1] * l_dir
    cam = top_down_camera(centre=(shift[0], shift[2]), height=0.8, fov=90.0)  # under the plate
    with Renderer(size=SIZE) as r:
        f = r.render_scene(
            [Drawable((both,), WHITE, Look(), name="both")],
            camera=cam,
            lights=[Light.directional(l_dir, shadows=True)],
            frame=FRAME,
        )
    assert (f.aovs["object"] == 0).all()
    points = ray_ground(cam, SIZE)
    under = (np.abs(points[..., 0] - shift[0]) < 0.35) & (np.abs(points[..., 2] - shift[2]) < 0.35)
    dark = 1.0 - f.aovs["shadow"]
    assert dark.sum() * _pixel_area(cam) == pytest.approx(0.8 * 0.8, rel=0.02)
    assert dark[under].min() > 0.99


def test_x_is_the_light_term_times_the_visibility(r):
    """lambert: x = max(n . l, 0) v at every pixel, v the AOV shadow; D unchanged."""
    c = np.array([0.0, 1.0, 0.0])
    l_dir = unit((-0.4, 1.0, 0.3))
    cam = Camera(eye=(1.5, 3.0, 3.0), target=(0, 0.3, 0), fov=45)
    sphere = uv_sphere(96, 48, radius=0.4, centre=c, name="sphere")
    look = Look(detail_source="depth")
    lit = _draw(r, [sphere, ground(half=2.5)], cam, Light.directional(l_dir), look=look)
    shadowed = _draw(
        r, [sphere, ground(half=2.5)], cam, Light.directional(l_dir, shadows=True), look=look
    )
    on = shadowed.aovs["coverage"] > 0
    np.testing.assert_allclose(
        shadowed.aovs["x"][on], (lit.aovs["x"] * shadowed.aovs["shadow"])[on], atol=2e-6
    )
    np.testing.assert_array_equal(shadowed.aovs["D"], lit.aovs["D"])
    assert (shadowed.aovs["shadow"][on] < 0.5).mean() > 0.02  # there is a shadow
    assert (lit.aovs["shadow"][on] == 1.0).all()  # no shadows: v = 1


def test_a_point_light_above_a_sphere_casts_the_disc_of_the_closed_form(r):
    """A point light at height H above a sphere (centre height h, radius R): the cone tangent
    to the sphere cuts y = 0 in a circle of radius H tan(asin(R / (H - h)))."""
    big_h, h, radius = 4.0, 1.5, 0.3
    light = Light.point((0.0, big_h, 0.0), shadows=True)
    sphere = uv_sphere(128, 64, radius=radius, centre=(0, h, 0), name="sphere")
    cam = top_down_camera(height=1.0, fov=70.0)  # below the sphere: all of the disc in view
    f = _draw(r, [sphere, ground(half=3.0)], cam, light)
    assert (f.aovs["object"] == 1).all()
    want_r = big_h * math.tan(math.asin(radius / (big_h - h)))
    dark = 1.0 - f.aovs["shadow"]
    area = dark.sum() * _pixel_area(cam)
    assert area == pytest.approx(math.pi * want_r**2, rel=0.02), (area, math.pi * want_r**2)
    points = ray_ground(cam, SIZE)
    centroid = (points * dark[..., None]).sum(axis=(0, 1)) / dark.sum()
    assert np.hypot(centroid[0], centroid[2]) < 0.02 * 2 * want_r


@pytest.mark.parametrize("angle", [10, 30, 50, 80])
def test_a_point_lit_plane_casts_no_shadow_on_itself(r, angle):
    """No acne under a point light: a plane lit at 10 to 80 degrees (at its middle), at most
    0.1 % of its pixels shadowed, across the cube faces' seams."""
    a = math.radians(angle)
    light = Light.point((2.5 * math.cos(a), 2.5 * math.sin(a), 0.2), shadows=True)
    plane = tilted_plane(0.0, half=1.5)
    cam = Camera(eye=(0.3, 3.0, 2.0), target=(0, 0, 0), fov=50, near=0.1, far=20)
    f = _draw(r, [plane], cam, light)
    v = f.aovs["shadow"][f.aovs["object"] == 0]
    assert (v < 0.99).mean() <= 0.001, (angle, (v < 0.99).mean())


def test_a_box_under_a_point_light_casts_its_shadow_from_the_contact_edge(r):
    light = Light.point((-1.5, 2.0, 0.0), shadows=True)
    cube = box((-0.5, 0.0, -0.5), (0.5, 1.0, 0.5), name="box")
    cam = top_down_camera(centre=(0.5, 0.0), height=4.0, fov=60.0)
    f = _draw(r, [cube, ground(half=4.0)], cam, light)
    points = ray_ground(cam, SIZE)
    px = math.sqrt(_pixel_area(cam))
    for i in np.flatnonzero(np.abs(points[:, 0, 2]) < 0.2):
        ground_px = np.flatnonzero((f.aovs["object"][i] == 1) & (points[i, :, 0] > 0.0))
        dark = ground_px[f.aovs["shadow"][i, ground_px] < 0.5]
        assert abs(points[i, dark.min(), 0] - 0.5) <= px
        # the top edge's shadow: the ray from the light over (0.5, 1) reaches y = 0 at x = 2.5
        assert points[i, dark.max(), 0] == pytest.approx(2.5, abs=2 * px)


def test_shadow_softness_widens_the_penumbra(r):
    c = np.array([0.0, 1.0, 0.0])
    cam = top_down_camera(centre=(-1.0, 0.0), height=3.0)
    sphere = uv_sphere(96, 48, radius=0.3, centre=c, name="sphere")
    widths = []
    for soft in (0.0, 1.0, 4.0):
        light = Light.directional((1.0, 1.0, 0.0), shadows=True, shadow_softness=soft)
        f = _draw(r, [sphere, ground(half=3.0)], cam, light)
        v = f.aovs["shadow"][f.aovs["object"] == 1]
        widths.append(((v > 0.02) & (v < 0.98)).sum())
    assert widths[0] < widths[1] < widths[2]


def test_a_receiver_that_does_not_receive_stays_lit_and_a_non_caster_casts_nothing(r):
    c = np.array([0.0, 1.0, 0.0])
    cam = top_down_camera(centre=(-1.0, 0.0), height=3.0)
    sphere = uv_sphere(64, 32, radius=0.3, centre=c, name="sphere")
    light = Light.directional((1.0, 1.0, 0.0), shadows=True)
    floor = ground(half=3.0)

    def frame(casts, receives):
        ds = [
            Drawable((sphere,), WHITE, Look(), object=0, name="sphere", casts_shadows=casts),
            Drawable((floor,), WHITE, Look(), object=1, name="ground", receives_shadows=receives),
        ]
        return r.render_scene(ds, camera=cam, lights=[light], frame=FRAME)

    on = frame(True, True)
    assert (on.aovs["shadow"][on.aovs["object"] == 1] < 0.5).sum() > 50
    for f in (frame(False, True), frame(True, False)):
        assert (f.aovs["shadow"][f.aovs["object"] == 1] == 1.0).all()


def test_more_than_four_shadow_casting_lights_are_refused(r):
    lights = [Light.directional((i, 1.0, 0.0), shadows=True) for i in range(5)]
    with pytest.raises(RendererError, match="at most 4"):
        r.render_scene([Drawable((ground(),), WHITE, Look(), name="g")], lights=lights)
