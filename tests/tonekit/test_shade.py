"""`tonekit shade`: X-Toon on render passes, checked against references computed here."""

from __future__ import annotations

import itertools
import json
import math
import os
from pathlib import Path

import cv2
import numpy as np
import pytest
from click.testing import CliRunner
from tonekit.gallery.signatures import sample_tone_reference
from tonekit.generators.color import linear_to_srgb
from tonekit.renderer.look import DETAIL_SOURCES, X_SOURCES

from tonekit import generators, io
from tonekit.cli import cli
from tonekit.passes import detect_map, load_map, read_passes

pytestmark = pytest.mark.gl

BLENDER = Path(__file__).parents[2] / "gallery" / "data" / "blender"
PASSES = BLENDER / "spot_passes.exr"
CAMERA = BLENDER / "spot_passes.camera.json"
V = "ViewLayer."


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


def interior(coverage, px=1):
    k = np.ones((2 * px + 3, 2 * px + 3), np.uint8)
    return cv2.erode((coverage > 0.5).astype(np.uint8), k).astype(bool)


def one_surface(channels):
    """Pixels whose filtered normal is one surface's (not an average across an occlusion
    edge inside the silhouette: those take a neighbour's normal, test_shade_normals.py)."""
    from tonekit.renderer.gbuffer import MIXED_NORMAL_LENGTH

    n = np.stack([channels[V + f"Normal.{c}"] for c in "XYZ"], -1)
    cov = np.maximum(channels[V + "Combined.A"], 1e-6)
    return np.linalg.norm(n, axis=-1) / cov >= MIXED_NORMAL_LENGTH


@pytest.fixture(scope="module")
def blender():
    channels, attributes = io.read_layers(PASSES)
    cam = json.loads(CAMERA.read_text())
    return channels, attributes, cam


def test_blender_file_is_as_its_readme_says(blender):
    channels, attributes, cam = blender
    bound = detect_map(channels)
    assert bound.map.name == "blender" and bound.prefix == "ViewLayer."
    assert set(bound.channels) == {"normal", "position", "depth", "uv", "diffuse", "coverage"}
    assert "worldToCamera" not in attributes  # Blender writes no camera: the JSON has it
    cov = channels[V + "Combined.A"]
    full = cov >= 1.0
    p = np.stack([channels[V + f"Position.{c}"] for c in "XYZ"], -1)
    eye, target = np.array(cam["eye"]), np.array(cam["target"])
    fwd = (target - eye) / np.linalg.norm(target - eye)
    np.testing.assert_allclose(((p - eye) @ fwd)[full], channels[V + "Depth.Z"][full], atol=1e-5)
    assert channels[V + "Depth.Z"][cov == 0].min() > 1e9  # background depth 1e10


def _shade(tmp_path, *args, passes=PASSES, name="out"):
    out, aov = tmp_path / f"{name}.png", tmp_path / f"{name}.exr"
    res = run("shade", passes, "-o", out, "--aov", aov, "--camera", CAMERA, *args)
    assert res.exit_code == 0, res.output
    return io.read_image(out), io.read_channels(aov)


def _sun(cam):
    d = np.array(cam["sun_direction_toward_light"], np.float64)
    return d / np.linalg.norm(d)


def test_x_is_lambert_of_the_normal_pass(tmp_path, blender):
    channels, _, cam = blender
    sun = _sun(cam)
    _, aov = _shade(tmp_path, "--light", "dir:" + ",".join(map(str, sun)))
    n = np.stack([channels[V + f"Normal.{c}"] for c in "XYZ"], -1).astype(np.float64)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    ref = np.clip(n @ sun, 0.0, 1.0)
    inside = interior(channels[V + "Combined.A"]) & one_surface(channels)
    assert inside.sum() > 0.99 * interior(channels[V + "Combined.A"]).sum()
    np.testing.assert_allclose(aov["x"][inside], ref[inside], atol=1e-5)


def test_view_space_lights_turn_with_the_camera(tmp_path, blender):
    channels, _, cam = blender
    _, aov = _shade(tmp_path, "--light", "dir:0,0,1", "--light-space", "view")
    eye, target = np.array(cam["eye"]), np.array(cam["target"])
    toward_eye = (eye - target) / np.linalg.norm(eye - target)  # view +z: toward the viewer
    n = np.stack([channels[V + f"Normal.{c}"] for c in "XYZ"], -1).astype(np.float64)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    inside = interior(channels[V + "Combined.A"]) & one_surface(channels)
    np.testing.assert_allclose(aov["x"][inside], np.clip(n @ toward_eye, 0, 1)[inside], atol=1e-5)


def test_depth_detail_is_eq_depth_on_blenders_depth(tmp_path, blender):
    channels, _, cam = blender
    z_min, r = 2.9, 1.4
    _, aov = _shade(tmp_path, "--detail", "depth", "--param", f"z_min={z_min}", "--param", f"r={r}")
    z = channels[V + "Depth.Z"].astype(np.float64)
    ref = np.clip(1.0 - np.log(np.maximum(z, 1e-30) / z_min) / math.log(r), 0.0, 1.0)
    inside = interior(channels[V + "Combined.A"])
    np.testing.assert_allclose(aov["D"][inside], ref[inside], atol=2e-5)
    assert aov["D"][inside].min() < 0.2 and aov["D"][inside].max() > 0.8  # a real range


@pytest.mark.parametrize("blend", [False, True])
def test_colour_is_the_tone_texture_at_x_and_one_minus_d(tmp_path, blender, blend):
    channels, _, cam = blender
    tone_path = tmp_path / "tone.png"
    tone = generators.generate("xtoon_lod", (32, 64), rng=0)
    io.write_image(tone_path, tone)
    tone = io.load_tone_texture(tone_path)  # the 8-bit texture the command reads
    args = ["--texture", tone_path, "--detail", "orientation", "--background", "1,1,1,0"]
    color, aov = _shade(tmp_path, *args, *(["--blend"] if blend else []))
    # the reference sampler of the gallery's shade_blender signature: NumPy, not the shader
    rgb, _ = sample_tone_reference(tone, aov["x"].astype(np.float64), aov["D"].astype(np.float64))
    if blend:
        diffuse = np.stack([channels[V + f"Diffuse Color.{c}"] for c in "RGB"], -1)
        rgb = rgb * diffuse  # in linear light
    ref = linear_to_srgb(np.clip(rgb, 0, 1))
    inside = interior(channels[V + "Combined.A"])
    err = np.abs(color[..., :3] - ref)[inside] * 255
    assert np.percentile(err, 99) <= 1.5, np.percentile(err, 99)
    if blend:  # the cow's dark patches are in the blended colour only
        assert color[..., :3][inside].min() < 0.2


def test_silhouette_pixels_get_straight_alpha_from_coverage(tmp_path, blender):
    channels, *_ = blender
    color, aov = _shade(tmp_path, "--background", "0,0,0,0")
    cov = channels[V + "Combined.A"]
    np.testing.assert_allclose(color[..., 3], cov, atol=1 / 255)
    edge = (cov > 0.1) & (cov < 0.9)
    assert edge.sum() > 50
    # straight alpha: a half-covered pixel is not darkened toward the black background
    np.testing.assert_allclose(aov["coverage"], cov, atol=1e-6)
    assert color[..., :3][edge].mean() > 0.5 * color[..., :3][interior(cov)].mean()


@pytest.mark.parametrize(("x", "d"), list(itertools.product(X_SOURCES, DETAIL_SOURCES)))
def test_render_aov_then_shade_gives_the_forward_colour(tmp_path, x, d):
    look = ["--x", x, "--detail", d, "--generator", "xtoon_lod", "--samples", "1"]
    look += ["--light", "dir:-0.4,0.8,0.6", "--light", "point:1.5,1,1.5:0.7"]
    fwd, aov = tmp_path / "f.png", tmp_path / "f.exr"
    res = run("render", "builtin:torus", "--size", "64x48", "-o", fwd, "--aov", aov, *look)
    assert res.exit_code == 0, res.output
    out = tmp_path / "s.png"
    res = run("shade", aov, "-o", out, *look)  # no flags for the camera: the EXR has it
    assert res.exit_code == 0, res.output
    inside = interior(io.read_channels(aov)["coverage"])
    err = np.abs(io.read_image(out) - io.read_image(fwd))[inside] * 255
    assert np.percentile(err, 99) <= 2.0, (x, d, np.percentile(err, 99))


def _sequence(tmp_path, n=6):
    """n frames of passes of a turning torus (tonekit's AOV EXRs), and a dissolve texture."""
    folder = tmp_path / "shot"
    folder.mkdir()
    for k in range(1, n + 1):
        angle = 2 * math.pi * k / n
        eye = f"{2.6 * math.sin(angle):.4f},1.2,{2.6 * math.cos(angle):.4f}"
        res = run(
            "render",
            "builtin:torus",
            "--size",
            "48x32",
            "--samples",
            "1",
            "--eye",
            eye,
            "-o",
            tmp_path / "beauty.png",
            "--aov",
            folder / f"p.{k:04d}.exr",
        )
        assert res.exit_code == 0, res.output
    return folder


def test_sequence_local_and_skip_existing(tmp_path):
    shot = _sequence(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    args = [
        "shade",
        shot / "p.####.exr",
        "-o",
        out / "f.%04d.png",
        "--generator",
        "dissolve",
        "--texture-frames",
        "6",
        "--detail",
        "depth",
    ]
    res = run(*args, "--frames", "1-6")
    assert res.exit_code == 0, res.output
    frames = [io.read_image(out / f"f.{k:04d}.png") for k in range(1, 7)]
    assert len({f.tobytes() for f in frames}) == 6  # the camera turns, the texture advances
    (out / "f.0003.png").unlink()
    stamp = (out / "f.0002.png").stat().st_mtime_ns
    res = run(*args, "--skip-existing")  # frames found from the files on disk
    assert res.exit_code == 0 and "5 skipped" in res.output, res.output
    assert (out / "f.0002.png").stat().st_mtime_ns == stamp
    assert io.read_image(out / "f.0003.png").tobytes() == frames[2].tobytes()


def test_a_bad_frame_fails_the_run_with_its_name(tmp_path):
    shot = _sequence(tmp_path, n=3)
    (shot / "p.0002.exr").write_bytes(b"not an exr")
    out = tmp_path / "out"
    out.mkdir()
    res = run("shade", shot / "p.####.exr", "--frames", "1-3", "-o", out / "f.####.png")
    assert res.exit_code != 0
    assert "p.0002.exr" in res.output and len(res.output.strip().splitlines()) == 1
    assert (out / "f.0001.png").exists()  # frames already written stay valid
    io.read_image(out / "f.0001.png")
    assert not list(out.glob(".*"))  # no temporary files


def test_local_cluster_gives_the_same_bytes(tmp_path):
    pytest.importorskip("dask.distributed")
    shot = _sequence(tmp_path, n=4)
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    common = ["--frames", "1-4", "--generator", "hologram", "--detail", "orientation"]
    assert run("shade", shot / "p.####.exr", "-o", a / "f.####.png", *common).exit_code == 0
    res = run("shade", shot / "p.####.exr", "-o", b / "f.####.png", *common, "--workers", 2)
    assert res.exit_code == 0, res.output
    for k in range(1, 5):
        assert (a / f"f.{k:04d}.png").read_bytes() == (b / f"f.{k:04d}.png").read_bytes()


_WORKER_VARS = (
    "LP_NUM_THREADS",
    "OPENIMAGEIO_THREADS",
    "OMP_NUM_THREADS",
    "MALLOC_TRIM_THRESHOLD_",
)


def _worker_environment():
    return {k: os.environ.get(k) for k in _WORKER_VARS}


def test_local_workers_share_the_cores_and_keep_glibcs_memory_tuning():
    """Each of N local workers gets cores // N threads for llvmpipe, OpenImageIO and
    OpenMP, and not dask's MALLOC_TRIM_THRESHOLD_ (which pins glibc's mmap threshold, so
    that every large temporary of a frame is mapped and page-faulted anew)."""
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client

    from tonekit.shading import local_cluster, worker_env

    share = str(max(1, (os.cpu_count() or 1) // 2))
    assert worker_env(2)["LP_NUM_THREADS"] == share
    want = {
        "LP_NUM_THREADS": share,
        "OPENIMAGEIO_THREADS": share,
        "OMP_NUM_THREADS": share,
        "MALLOC_TRIM_THRESHOLD_": None,
    }
    with local_cluster(2) as cluster, Client(cluster) as client:
        for name, value in want.items():
            seen = client.run(os.getenv, name)  # os.getenv: importable in the workers
            assert len(seen) == 2 and set(seen.values()) == {value}, name


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (
            [
                "--detail",
                "orientation",
                "--channel",
                "normal=ViewLayer.Normal.X,ViewLayer.Normal.Y,ViewLayer.Normal.Z",
            ],
            "detail 'orientation' needs a position pass or a depth pass",
        ),
        (["--passes", "blendr"], "did you mean 'blender'"),
        (["--alpha", "naive"], "alpha 'naive' blends the hidden surfaces"),
        (["--blend", "--passes", "tonekit"], "needs a normal pass"),
    ],
)
def test_what_is_missing_is_said(tmp_path, args, needle):
    res = run("shade", PASSES, "-o", tmp_path / "x.png", "--camera", CAMERA, *args)
    assert res.exit_code != 0 and needle in res.output, res.output
    assert len(res.output.strip().splitlines()) == 1 and not (tmp_path / "x.png").exists()


def test_no_camera_is_a_clear_error(tmp_path):
    import shutil

    alone = tmp_path / "spot_passes.exr"  # without the camera file that lies beside it here
    shutil.copy(PASSES, alone)
    res = run("shade", alone, "-o", tmp_path / "x.png")
    assert res.exit_code != 0 and "give --camera CAMERA.json" in res.output
    assert "spot_passes.camera.json beside them" in res.output


def test_the_camera_file_beside_the_passes_is_used(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert run("shade", PASSES, "-o", a).exit_code == 0  # spot_passes.camera.json beside it
    assert run("shade", PASSES, "-o", b, "--camera", CAMERA).exit_code == 0
    assert a.read_bytes() == b.read_bytes()


def test_custom_map_from_toml_and_channels(tmp_path, blender):
    channels, *_ = blender
    m = tmp_path / "arnold.toml"
    m.write_text(
        '[map]\nspace = "world"\n[channels]\nnormal = ["ViewLayer.Normal.X", '
        '"ViewLayer.Normal.Y", "ViewLayer.Normal.Z"]\ndepth = ["ViewLayer.Depth.Z"]\n'
        'coverage = ["ViewLayer.Combined.A"]\n'
    )
    p = read_passes(PASSES, passes=str(m))
    assert set(p.arrays) == {"normal", "depth", "coverage"} and p.space == "world"
    assert load_map("tonekit").space == "camera"
    color, aov = _shade(tmp_path, "--passes", m, "--detail", "depth")
    assert (aov["coverage"] > 0).sum() == (channels[V + "Combined.A"] > 0).sum()


def test_analyze_reads_blender_passes_through_the_same_maps(tmp_path, blender):
    img, _ = _shade(tmp_path, "--detail", "depth", "--generator", "xtoon_lod")
    png = tmp_path / "out.png"
    res = run("analyze", png, "--aov", PASSES, "--camera", CAMERA, "--json")
    assert res.exit_code == 0, res.output
    metrics = json.loads(res.output)
    # coverage from Combined.A, depth from Depth.Z, angle from the normals in view space
    channels, *_ = blender
    covered = (channels[V + "Combined.A"] > 0.5).mean()
    assert metrics["covered_fraction"] == pytest.approx(covered, abs=0.01)
    assert metrics["rho_luma_depth"] is not None and metrics["rho_luma_angle"] is not None
    res = run("analyze", png, "--aov", PASSES, "--json")  # no camera: normals left out
    assert res.exit_code == 0 and "warning: --aov: world-space normals" in res.output


def test_a_tonal_art_map_look_shades_passes(tmp_path, blender):
    """stipple_tam on Blender's passes: object space from the passes' own positions."""
    channels, *_ = blender
    color, aov = _shade(tmp_path, "--preset", "stipple_tam")
    inside = interior(channels[V + "Combined.A"])
    luma = color[..., :3].mean(axis=-1)[inside]
    assert (luma < 0.5).mean() > 0.02 and (luma > 0.8).mean() > 0.3  # dots on paper
