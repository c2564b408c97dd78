"""``tonekit render SCENE.toml``: a scene's frame, its options, and its shot on Dask workers."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli

pytestmark = pytest.mark.gl

SCENE = """
[scene]
summary = "a ball on a ground"

[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "classic_toon"
translate = [0.0, 1.0, 0.0]
scale = 0.5

[[objects]]
name = "ground"
model = "builtin:plane"
preset = "dissolve"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 2.0

[[lights]]
direction = [-0.5, 1.0, 0.3]
shadows = true

[render]
size = [48, 32]
shadow_map_size = 256
time = 6.0  # the dissolving ground half there
"""


def run(*args):
    return CliRunner().invoke(cli, ["render", *map(str, args)])


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(textwrap.dedent(SCENE))
    return path


def test_a_positional_toml_is_a_scene(tmp_path, scene):
    out, aov = tmp_path / "out.png", tmp_path / "out.exr"
    res = run(scene, "-o", out, "--aov", aov)
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output
    assert io.read_image(out).shape == (32, 48, 4)
    channels = io.read_channels(aov)
    assert {"object", "shadow", "x", "D"} <= set(channels)
    assert set(np.unique(channels["object"])) == {-1.0, 0.0, 1.0}
    assert channels["shadow"][channels["object"] == 1].min() < 0.5  # the ball's shadow
    res = run(scene, "-o", out, "--size", "20x10", "--background", "0,0,0", "--samples", "1")
    assert res.exit_code == 0, res.output
    img = io.read_image(out)
    assert img.shape == (10, 20, 4) and img[0, 0, :3].max() == 0.0


@pytest.mark.parametrize(
    ("args", "code", "words"),
    [
        (["--preset", "hologram"], 2, "--preset: a scene's objects name their presets"),
        (["--detail", "depth"], 2, "--detail: sets one look or texture"),
        (["--generator", "cel"], 2, "--generator: sets one look or texture"),
        (["--frames", "3"], 2, "a frame pattern"),
    ],
)
def test_options_of_one_look_are_refused_with_a_scene(tmp_path, scene, args, code, words):
    res = run(scene, "-o", tmp_path / "out.png", *args)
    assert res.exit_code == code, res.output
    assert words in res.output and len(res.output.strip().splitlines()) == 1, res.output


def test_a_bad_scene_file_is_one_line_naming_the_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(SCENE.replace('preset = "dissolve"', 'preset = "disolve"'))
    res = run(path, "-o", tmp_path / "out.png")
    assert res.exit_code == 1
    line = res.output.strip()
    assert len(line.splitlines()) == 1 and "objects[1].preset" in line and "dissolve" in line


def test_workers_without_a_scene_are_refused(tmp_path):
    res = run("builtin:sphere", "-o", tmp_path / "o.png", "--workers", "2")
    assert res.exit_code == 2 and "--workers: renders a scene's shot" in res.output


def test_a_shot_writes_a_frame_pattern_and_an_animation(tmp_path, scene):
    res = run(scene, "-o", tmp_path / "f.####.png", "--frames", "3")
    assert res.exit_code == 0, res.output
    frames = [io.read_image(tmp_path / f"f.{k:04d}.png") for k in range(3)]
    assert not np.array_equal(frames[0], frames[1])  # the dissolve ground moves
    res = run(scene, "-o", tmp_path / "shot.gif", "--frames", "3")
    assert res.exit_code == 0, res.output


@pytest.mark.slow
def test_a_shot_on_two_local_workers_gives_the_same_bytes_as_one(tmp_path, scene):
    pytest.importorskip("dask.distributed")
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    assert run(scene, "-o", a / "f.####.png", "--frames", "4").exit_code == 0
    res = run(scene, "-o", b / "f.####.png", "--frames", "4", "--workers", "2")
    assert res.exit_code == 0, res.output
    for k in range(4):
        assert (a / f"f.{k:04d}.png").read_bytes() == (b / f"f.{k:04d}.png").read_bytes()
    assert run(scene, "-o", a / "shot.tif", "--frames", "4").exit_code == 0
    assert run(scene, "-o", b / "shot.tif", "--frames", "4", "--workers", "2").exit_code == 0
    assert (a / "shot.tif").read_bytes() == (b / "shot.tif").read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize("workers", [1, 2])
def test_a_failed_frame_is_named_in_one_line(tmp_path, scene, workers):
    if workers > 1:
        pytest.importorskip("dask.distributed")
    (tmp_path / "f.0002.png").mkdir()  # frame 2 cannot be written: a folder is in the way
    res = run(scene, "-o", tmp_path / "f.####.png", "--frames", "4", "--workers", workers)
    assert res.exit_code == 1, res.output
    line = res.output.strip()
    assert len(line.splitlines()) == 1 and "f.0002.png" in line, res.output
    assert "Traceback" not in res.output and "distributed" not in res.output
