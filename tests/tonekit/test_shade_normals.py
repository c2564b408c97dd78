"""``shade`` and normals that are not one surface's: zero, or averaged across a crease.

Issue 18, section 3: passes whose normals are all zero gave an all-white image and exit 0;
Blender's filtered normal pass averages two faces on a crease pixel (and a face with the
background on a silhouette), and renormalised that average is a direction no surface has:
1-px lit dashes along a cube's creases. Such pixels now take the normal of their nearest
fully covered neighbour (as mixed depth does), checked on Blender passes of a cube.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli

pytestmark = pytest.mark.gl

DATA = Path(__file__).parent / "data" / "blender_cube"
CUBE = DATA / "cube_passes.exr"
CUBE_CAMERA = DATA / "cube_passes.camera.json"
SPOT = Path(__file__).parents[2] / "gallery" / "data" / "blender" / "spot_passes.exr"
SPOT_CAMERA = SPOT.with_suffix(".camera.json")
V = "ViewLayer."
LIGHT = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
#: The visible faces of the cube, in Blender's world (Z up).
FACES = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


def shade_cube(tmp_path, *extra):
    out, aov = tmp_path / "cube.png", tmp_path / "cube.exr"
    res = run("shade", CUBE, "--camera", CUBE_CAMERA, "-o", out, "--aov", aov,
              "--preset", "classic_toon", "--light", "dir:" + ",".join(map(str, LIGHT)),
              *extra)  # fmt: skip
    assert res.exit_code == 0, res.output
    return io.read_image(out), io.read_channels(aov)


def test_the_fixture_has_mixed_normals_on_its_creases():
    ch, _ = io.read_layers(CUBE)
    n = np.stack([ch[V + f"Normal.{c}"] for c in "XYZ"], -1)
    cov = ch[V + "Combined.A"]
    full = cov >= 1.0
    length = np.linalg.norm(n, axis=-1)
    assert full.sum() > 3000
    assert (length[full] < 0.9).sum() > 100  # crease pixels: two faces averaged
    clean = full & (length > 0.999)
    unit = n[clean] / length[clean][:, None]
    assert np.abs(unit @ FACES.T).max(axis=1).min() > 0.999  # the rest is one face's normal


def test_crease_and_silhouette_pixels_are_shaded_as_one_face(tmp_path):
    color, aov = shade_cube(tmp_path)
    covered = aov["coverage"] > 0
    faces_x = np.maximum(FACES @ LIGHT, 0.0)  # x of each visible face: lambert of its normal
    gap = np.abs(aov["x"][covered][:, None] - faces_x[None, :]).min(axis=1)
    # every covered pixel is shaded with one face's x: no direction between two faces
    assert covered.sum() > 3500
    assert (gap > 1e-3).sum() == 0, (gap > 1e-3).sum()
    # and its colour is one face's colour (over fully covered pixels; the toon bands)
    full = aov["coverage"] >= 1.0
    rgb = np.round(color[..., :3][full] * 255).astype(int)
    assert len({tuple(c) for c in rgb}) <= 3


def test_normals_on_smooth_surfaces_are_kept(tmp_path):
    """Spot's passes: smooth, so the interior normals are kept as they are."""
    out, aov = tmp_path / "s.png", tmp_path / "s.exr"
    res = run("shade", SPOT, "--camera", SPOT_CAMERA, "-o", out, "--aov", aov,
              "--light", "dir:0,0,1", "--light-space", "world")  # fmt: skip
    assert res.exit_code == 0, res.output
    ch, _ = io.read_layers(SPOT)
    n = np.stack([ch[V + f"Normal.{c}"] for c in "XYZ"], -1)
    full = ch[V + "Combined.A"] >= 1.0
    length = np.linalg.norm(n, axis=-1)
    expect = np.maximum(n[..., 2] / np.maximum(length, 1e-9), 0.0)
    kept = full & (length > 0.95)
    assert kept.sum() > 0.97 * full.sum()
    np.testing.assert_allclose(io.read_channels(aov)["x"][kept], expect[kept], atol=2e-3)


def _zero_normals(tmp_path, *, coverage=True):
    ch, attrs = io.read_layers(SPOT)
    for c in "XYZ":
        ch[V + f"Normal.{c}"] = np.zeros_like(ch[V + f"Normal.{c}"])
    if not coverage:
        ch = {k: v for k, v in ch.items() if not k.startswith(V + "Combined")}
    path = tmp_path / "zero.exr"
    io.write_channels(path, ch)
    return path


def test_passes_whose_normals_are_all_zero_are_refused(tmp_path):
    path = _zero_normals(tmp_path)
    res = run("shade", path, "--camera", SPOT_CAMERA, "-o", tmp_path / "x.png")
    assert res.exit_code == 1, res.output
    assert "no usable normal" in res.output and str(path) in res.output, res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


def test_zero_normals_without_a_coverage_pass_are_refused(tmp_path):
    path = _zero_normals(tmp_path, coverage=False)
    res = run("shade", path, "--camera", SPOT_CAMERA, "-o", tmp_path / "x.png")
    assert res.exit_code == 1, res.output
    assert "no usable normal" in res.output and len(res.output.strip().splitlines()) == 1


def test_an_empty_frame_warns_and_is_the_background(tmp_path):
    """Coverage 0 everywhere (the model left the frame): a frame of a shot, not an error."""
    ch, _ = io.read_layers(SPOT)
    empty = {k: np.zeros_like(v) for k, v in ch.items()}
    empty[V + "Depth.Z"] = np.full_like(ch[V + "Depth.Z"], 1e10)
    path = tmp_path / "empty.exr"
    io.write_channels(path, empty)
    res = run("shade", path, "--camera", SPOT_CAMERA, "-o", tmp_path / "x.png",
              "--background", "0,0,0,0")  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "warning:" in res.output and "cover nothing" in res.output, res.output
    assert float(io.read_image(tmp_path / "x.png")[..., 3].max()) == 0.0


def _shading_normals(n):
    from tonekit.renderer import GBuffer

    gb = GBuffer(normal=n, depth=np.full(n.shape[:2], 3.0), coverage=np.ones(n.shape[:2]))
    return gb.shading_normals()


def test_a_covered_pixel_with_a_zero_normal_takes_its_neighbours():
    n = np.zeros((8, 8, 3), np.float32)
    n[..., 2] = 1.0
    n[2:5, 3:5] = 0.0  # a hole in the normal pass, inside the surface
    n[:, 6:] = [0.0, 0.6, 0.8]  # a second face on the right
    s = _shading_normals(n)
    assert np.allclose(s[2:5, 3:5], [0.0, 0.0, 1.0], atol=1e-6)  # the nearest face's
    assert np.allclose(s[:, 6:], [0.0, 0.6, 0.8], atol=1e-6)
    assert s.dtype == np.float32


def test_a_crease_pixel_takes_the_face_it_leans_to():
    n = np.zeros((8, 8, 3), np.float32)
    n[:, :5] = [0.0, 0.0, 1.0]
    n[:, 6:] = [0.0, 1.0, 0.0]  # a cube's crease: 90 degrees
    for share, face in ((0.8, [0.0, 0.0, 1.0]), (0.25, [0.0, 1.0, 0.0])):
        m = n.copy()
        m[:, 5] = share * n[:, 4] + (1 - share) * n[:, 6]  # the filter's average over a crease
        assert np.linalg.norm(m[0, 5]) < 0.95  # mixed
        assert np.allclose(_shading_normals(m)[:, 5], face, atol=1e-6), share
    # an average of nearly equal normals (a smooth surface) is kept, renormalised
    m = n.copy()
    m[:, 6:] = [0.0, 0.1, 0.995]
    m[:, 5] = 0.5 * (m[:, 4] + m[:, 6])
    kept = _shading_normals(m)[:, 5]
    assert np.allclose(kept, m[:, 5] / np.linalg.norm(m[:, 5], axis=-1, keepdims=True), atol=1e-6)
