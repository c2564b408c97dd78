"""Crease-angle normals and up_axis: CAD-like models shade flat faces flat."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from numpy.testing import assert_allclose
from tonekit.renderer import Camera, Light
from tonekit.renderer.models import DEFAULT_CREASE_ANGLE, ModelError, load_model

CUBE_OBJ = """# a cube as CAD exports it: 8 shared corners, no normals
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 4 8 7 3
f 1 5 8 4
f 2 3 7 6
"""


def _face_normals(mesh) -> np.ndarray:
    p = mesh.positions.astype(np.float64)
    i = mesh.indices
    n = np.cross(p[i[:, 1]] - p[i[:, 0]], p[i[:, 2]] - p[i[:, 0]])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _corner_error(mesh) -> np.ndarray:
    """Per triangle: how far its corner normals are from its face normal (max over corners)."""
    fn = _face_normals(mesh)
    corners = mesh.normals[mesh.indices]  # (F, 3, 3)
    return np.linalg.norm(corners - fn[:, None, :], axis=2).max(axis=1)


@pytest.fixture
def cube(tmp_path):
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    return tmp_path / "cube.obj"


@pytest.fixture
def cylinder(tmp_path):
    # Flat caps meeting a smooth side at 90 degrees; 32 segments (11.25 degrees apart).
    c = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=32)
    c.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # axis y
    (tmp_path / "cyl.stl").write_bytes(c.export(file_type="stl"))
    return tmp_path / "cyl.stl"


def test_default_crease_is_45_degrees():
    assert DEFAULT_CREASE_ANGLE == 45.0


def test_cube_without_normals_gets_flat_faces_by_default(cube):
    [mesh] = load_model(cube)
    assert _corner_error(mesh).max() < 1e-6  # every corner has its face's normal
    assert len(mesh.positions) == 24  # each corner split into its three faces


def test_cube_without_crease_is_smoothed_across_its_edges(cube):
    [mesh] = load_model(cube, crease_angle=180)
    assert len(mesh.positions) == 8
    assert _corner_error(mesh).min() > 0.5  # corners lean (1, 1, 1) / sqrt(3)


def test_cylinder_caps_flat_and_side_smooth(cylinder):
    [mesh] = load_model(cylinder, crease_angle=30)
    cap = np.abs(_face_normals(mesh)[:, 1]) > 0.99
    assert cap.sum() >= 60
    assert _corner_error(mesh)[cap].max() < 1e-6
    side = ~cap
    # On the side the normals are horizontal and radial (smooth), not the facets' normals.
    n = mesh.normals[mesh.indices[side]].reshape(-1, 3)
    p = mesh.positions[mesh.indices[side]].reshape(-1, 3)
    radial = p * [1, 0, 1]
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    assert_allclose(n, radial, atol=1e-6)
    # A crease below the 11.25 degrees between side facets makes the side faceted too.
    [faceted] = load_model(cylinder, crease_angle=5)
    assert _corner_error(faceted).max() < 1e-6


def test_file_normals_kept_unless_a_crease_is_given(tmp_path):
    text = CUBE_OBJ.replace("f 1 4 3 2", "vn 0 0.6 0.8\nf 1//1 4//1 3//1 2//1")
    text = "\n".join(ln for ln in text.splitlines() if not ln.startswith("f ") or "//" in ln)
    (tmp_path / "n.obj").write_text(text + "\n")
    [kept] = load_model(tmp_path / "n.obj")
    assert_allclose(kept.normals, np.tile([0, 0.6, 0.8], (len(kept.normals), 1)), atol=1e-6)
    [creased] = load_model(tmp_path / "n.obj", crease_angle=30)
    assert_allclose(creased.normals, np.tile([0, 0, -1.0], (len(creased.normals), 1)), atol=1e-6)


def test_uv_seams_survive_the_crease(tmp_path):
    # A flat quad with a UV seam down the middle: one normal, the seam split kept.
    text = (
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n"
        "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0 0\nvt 0 1\nvt 1 0\nvt 1 1\n"
        "f 1/1 2/2 5/4 4/3\nf 2/5 3/7 6/8 5/6\n"
    )
    (tmp_path / "seam.obj").write_text(text)
    [mesh] = load_model(tmp_path / "seam.obj", crease_angle=10)
    assert len(mesh.positions) == 8  # the two seam vertices stay doubled, nothing else split
    assert_allclose(mesh.normals, np.tile([0, 0, 1.0], (8, 1)), atol=1e-6)


def test_up_axis_z_turns_a_z_up_file_to_y_up(tmp_path):
    # A tall box along z (a Z-up "tower"), with its top at z = 3.
    box = trimesh.creation.box(extents=(1, 1, 3))
    box.apply_translation((0, 0, 1.5))
    (tmp_path / "tower.stl").write_bytes(box.export(file_type="stl"))
    [z_up] = load_model(tmp_path / "tower.stl", up_axis="z")
    [as_is] = load_model(tmp_path / "tower.stl")
    assert_allclose(as_is.bounds, [[-0.5, -0.5, 0], [0.5, 0.5, 3]], atol=1e-6)
    assert_allclose(z_up.bounds, [[-0.5, 0, -0.5], [0.5, 3, 0.5]], atol=1e-6)
    # A rotation: the normals turn with the positions and stay outward.
    centre = z_up.positions.mean(axis=0)
    assert (np.einsum("ij,ij->i", z_up.normals, z_up.positions - centre) > 0).all()
    assert_allclose(_corner_error(z_up), 0.0, atol=1e-6)


def test_up_axis_applies_to_builtins():
    [plane] = load_model("builtin:plane", up_axis="z")
    assert_allclose(plane.normals, np.tile([0, 1.0, 0], (len(plane.normals), 1)), atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"up_axis": "x"}, r"^up_axis: expected 'y' or 'z', got 'x'$"),
        ({"up_axis": "Z"}, r"got 'Z'"),
        ({"crease_angle": 200}, r"^crease_angle: expected an angle in degrees in \[0, 180\]"),
        ({"crease_angle": -1}, r"got -1"),
        ({"crease_angle": "30"}, r"got '30'"),
        ({"crease_angle": True}, r"got True"),
        ({"crease_angle": 30, "smooth_normals": False}, r"^crease_angle: applies to smooth"),
        ({"max_pixels": 0}, r"^max_pixels: expected an integer >= 1, got 0"),
    ],
)
def test_bad_options_are_named(cube, kwargs, match):
    with pytest.raises(ModelError, match=match):
        load_model(cube, **kwargs)


def test_builtin_bracket_is_cad_like():
    [mesh] = load_model("builtin:bracket")
    err = _corner_error(mesh)
    curved = err > 1e-6
    # Only the boss's side (48 segments, 2 triangles each) is smooth; every flat face is flat.
    assert curved.sum() == 96
    centre = mesh.positions[mesh.indices[curved]].reshape(-1, 3)
    assert_allclose(np.hypot(centre[:, 0] - 0.4, centre[:, 2]), 0.28, atol=1e-6)
    assert_allclose(mesh.bounds, [[-1, -0.6, -0.6], [1, 0.6, 0.6]], atol=1e-6)
    # Smoothed across its creases instead, the flat faces shade with gradients.
    [smooth] = load_model("builtin:bracket", crease_angle=180)
    assert (_corner_error(smooth)[~curved] > 1e-3).mean() > 0.9


# --- rendered: the x AOV over a flat face ----------------------------------------------------


def _x_over_visible_face(renderer, mesh, eye, light):
    tone = np.ones((4, 8, 4), np.float32)
    cam = Camera(eye=eye, target=(0, 0, 0))
    frame = renderer.render(mesh, tone, camera=cam, lights=[Light.directional(light)])
    inside = frame.aovs["coverage"] > 0.999
    assert inside.sum() > 200
    return frame.aovs["x"][inside]


@pytest.mark.gl
def test_rendered_x_is_constant_over_a_flat_face_only_with_the_crease(renderer, cube, cylinder):
    # Straight on, only the cube's front face (and the cylinder's top cap) is visible.
    light = (0.3, 0.5, 0.8)
    [creased] = load_model(cube)
    [smooth] = load_model(cube, crease_angle=180)
    x = _x_over_visible_face(renderer, creased, (0, 0, 4), light)
    assert np.ptp(x) < 1e-4
    assert_allclose(x.mean(), np.dot([0, 0, 1], light / np.linalg.norm(light)), atol=1e-3)
    assert np.ptp(_x_over_visible_face(renderer, smooth, (0, 0, 4), light)) > 0.1
    [cap] = load_model(cylinder)
    [cap_smooth] = load_model(cylinder, crease_angle=180)
    assert np.ptp(_x_over_visible_face(renderer, cap, (0, 4, 0.001), light)) < 1e-4
    assert np.ptp(_x_over_visible_face(renderer, cap_smooth, (0, 4, 0.001), light)) > 0.1
