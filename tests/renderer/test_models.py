"""Built-in models and smoothed normals (pure NumPy, no GL)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from tonekit.renderer.mesh import Mesh, MeshError
from tonekit.renderer.models import ModelError, builtin_names, load_model, smoothed_normals
from tonekit.renderer.models._builtins import DATA_DIR, builtin_path
from tonekit.renderer.models._normals import merge_positions

BUILTINS = ["ant", "bracket", "bunny", "plane", "sphere", "spot", "suzanne", "torus"]
PROCEDURAL = ["ant", "bracket", "plane", "sphere", "torus"]


def _face_normals(mesh: Mesh) -> np.ndarray:
    p = mesh.positions.astype(np.float64)
    f = mesh.indices.astype(np.int64)
    n = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _seam_mismatch(mesh: Mesh, normals: np.ndarray) -> float:
    """Largest difference between normals of vertices that share a position."""
    unique, inverse = merge_positions(mesh.positions)
    ref = np.zeros((len(unique), 3))
    ref[inverse] = normals  # any representative per position
    return float(np.abs(normals - ref[inverse]).max())


@pytest.fixture(scope="module")
def loaded():
    return {name: load_model(f"builtin:{name}") for name in BUILTINS}


def test_builtin_names():
    assert builtin_names() == BUILTINS


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_is_sane(loaded, name):
    meshes = loaded[name]
    assert len(meshes) >= 1
    for m in meshes:
        assert isinstance(m, Mesh)
        assert len(m.positions) >= 100 and len(m.indices) >= 100
        assert m.positions.dtype == np.float32 and m.indices.dtype == np.uint32
        assert np.isfinite(m.positions).all() and np.isfinite(m.normals).all()
        assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-5)
        assert int(m.indices.max()) < len(m.positions)
        # every vertex is used
        assert len(np.unique(m.indices)) == len(m.positions)
        if m.uvs is not None:
            assert np.isfinite(m.uvs).all()
        # No seam lines: vertices split at UV seams share their normal (the bracket's
        # vertices are also split at its creases, on purpose: see test_models_crease.py).
        if name != "bracket":
            assert _seam_mismatch(m, m.normals) < 1e-6


@pytest.mark.parametrize("name", PROCEDURAL)
def test_procedural_winding_agrees_with_normals(loaded, name):
    [m] = loaded[name]
    corner_normals = m.normals[m.indices.astype(np.int64)].sum(axis=1)
    facing = np.einsum("ij,ij->i", _face_normals(m), corner_normals)
    assert (facing > 0).all()  # counter-clockwise = front, as the renderer culls


def test_sphere_is_unit_and_textured_upright(loaded):
    [m] = loaded["sphere"]
    assert_allclose(np.linalg.norm(m.positions, axis=1), 1.0, atol=1e-6)
    assert_allclose(m.normals, m.positions, atol=1e-6)
    assert m.uvs.min() >= 0.0 and m.uvs.max() <= 1.0
    front = np.argmax(m.positions[:, 2])  # the +z point carries the texture centre
    assert_allclose(m.uvs[front], [0.5, 0.5], atol=0.02)
    top = m.positions[:, 1] > 0.999
    assert (m.uvs[top, 1] > 0.99).all()  # v = 1 at the north pole (top of the image)


def test_torus_fits_unit_sphere(loaded):
    [m] = loaded["torus"]
    assert_allclose(np.abs(m.positions).max(axis=0), [1.0, 0.25, 1.0], atol=1e-6)
    ring = np.linalg.norm(m.positions[:, [0, 2]], axis=1)
    tube = np.hypot(ring - 0.75, m.positions[:, 1])
    assert_allclose(tube, 0.25, atol=1e-6)


def test_plane_faces_plus_z_with_upright_uvs(loaded):
    [m] = loaded["plane"]
    assert_allclose(m.positions[:, 2], 0.0)
    assert_allclose(m.normals, np.tile([0.0, 0.0, 1.0], (len(m.normals), 1)))
    assert_allclose(m.bounds, [[-1, -1, 0], [1, 1, 0]])
    assert_allclose(m.uvs, (m.positions[:, :2] + 1.0) / 2.0, atol=1e-6)
    assert (_face_normals(m)[:, 2] > 0.99).all()


def test_ant_anatomy(loaded):
    [m] = loaded["ant"]
    p = m.positions.astype(np.float64)
    size = np.ptp(p, axis=0)
    assert 1.8 < size[0] < 2.4  # about unit scale, long along x
    assert size[1] < size[0] and size[2] < size[0]
    assert_allclose(p[:, 2].min(), -p[:, 2].max(), atol=1e-6)  # bilateral symmetry
    centre = np.abs(p[:, 2]) < 0.15

    def thickness(x0, x1):
        sel = centre & (p[:, 0] > x0) & (p[:, 0] < x1)
        return np.ptp(p[sel, 1])

    gaster, waist, head = thickness(-0.62, -0.54), thickness(-0.18, -0.14), thickness(0.64, 0.72)
    assert waist < 0.4 * gaster  # thin waist in front of a big gaster
    assert gaster > head  # the gaster (at the back) is the biggest part
    # Six feet on the ground: three along x on each side.
    feet = p[p[:, 1] < -0.2]
    for side in (feet[feet[:, 2] > 0], feet[feet[:, 2] < 0]):
        xs = np.sort(side[:, 0])
        assert (np.diff(xs) > 0.3).sum() == 2
    # Legs are bent: knees rise above the hips, well above the feet.
    assert p[np.abs(p[:, 2]) > 0.3, 1].max() > 0.35
    # Antennae reach forward and up, past the head.
    assert p[:, 0].max() > 1.0 and p[p[:, 0] > 0.9, 1].max() > 0.6


def test_spot_is_textured(loaded):
    [spot] = loaded["spot"]
    assert len(spot.indices) == 5856
    assert len(merge_positions(spot.positions)[0]) == 2930
    assert spot.uvs is not None and spot.uvs.shape == (len(spot.positions), 2)
    assert spot.texture.shape == (1024, 1024, 4)
    assert spot.texture[..., :3].std() > 0.1  # a real image, not a placeholder
    assert spot.base_color == (1.0, 1.0, 1.0, 1.0)  # Kd 1 1 1 in cow.mtl


def test_file_builtins(loaded):
    [bunny] = loaded["bunny"]
    assert len(bunny.indices) == 16301 and bunny.uvs is None and bunny.texture is None
    [suzanne] = loaded["suzanne"]
    assert len(suzanne.indices) == 968
    assert suzanne.uvs is not None
    assert suzanne.texture is None  # trimesh's grey placeholder must not become a texture
    assert suzanne.base_color == (1.0, 1.0, 1.0, 1.0)


def test_builtins_load_from_package(monkeypatch, tmp_path):
    for name in ("spot", "bunny", "suzanne"):
        path = builtin_path(name)
        assert path.is_file() and DATA_DIR in path.parents
    assert (DATA_DIR / "PROVENANCE.md").is_file()
    monkeypatch.chdir(tmp_path)
    assert len(load_model("builtin:spot")[0].indices) == 5856
    package = Path(DATA_DIR).parent
    for source in package.glob("*.py"):
        assert "/work/shared" not in source.read_text()


def test_builtin_flat_normals():
    [m] = load_model("builtin:sphere", smooth_normals=False)
    assert len(m.positions) == 3 * len(m.indices)
    assert_allclose(m.normals[m.indices[:, 0]], _face_normals(m), atol=1e-5)
    assert_allclose(m.normals[m.indices[:, 0]], m.normals[m.indices[:, 2]])
    assert m.uvs.shape == (len(m.positions), 2)


@pytest.mark.parametrize(
    ("spec", "hint"), [("builtin:sphre", "builtin:sphere"), ("builtin:Bunny", "builtin:bunny")]
)
def test_unknown_builtin_suggests(spec, hint):
    with pytest.raises(ModelError, match=f"unknown built-in model '{spec}'.*did you mean '{hint}'"):
        load_model(spec)


def test_unknown_builtin_lists_names():
    with pytest.raises(MeshError, match="builtin:ant, builtin:bracket, builtin:bunny"):
        load_model("builtin:xyzzy")


def test_smoothed_normals_zero_iterations_are_the_smooth_normals(loaded):
    [spot] = loaded["spot"]
    n = smoothed_normals(spot, iterations=0)
    assert n.dtype == np.float32 and n.shape == spot.normals.shape
    assert_allclose(n, spot.normals, atol=1e-5)


def test_smoothed_normals_remove_bumps():
    [sphere] = load_model("builtin:sphere")
    rng = np.random.default_rng(1)
    unique, inverse = merge_positions(sphere.positions)
    bumps = 1.0 + 0.04 * rng.standard_normal(len(unique))
    noisy = Mesh(
        positions=unique[inverse] * bumps[inverse, None],
        normals=sphere.normals,
        indices=sphere.indices,
        uvs=sphere.uvs,
    )
    from tonekit.renderer.models._normals import vertex_normals

    radial = sphere.positions.astype(np.float64)
    raw = vertex_normals(noisy.positions, noisy.indices.astype(np.int64))
    smooth = smoothed_normals(noisy, iterations=10)

    def error(n):
        return np.degrees(np.arccos(np.clip((n * radial).sum(axis=1), -1, 1))).mean()

    assert error(smooth) < 0.5 * error(raw)
    assert_allclose(np.linalg.norm(smooth, axis=1), 1.0, atol=1e-5)
    assert _seam_mismatch(noisy, smooth) < 1e-6
    # the mesh itself is untouched
    assert_allclose(noisy.positions, unique[inverse] * bumps[inverse, None], atol=1e-6)


@pytest.mark.parametrize("bad", [-1, 1.5, True, "3"])
def test_smoothed_normals_validates_iterations(loaded, bad):
    [m] = loaded["plane"]
    with pytest.raises(ValueError, match="iterations must be an int >= 0"):
        smoothed_normals(m, iterations=bad)
