"""``tonekit render`` through click's CliRunner."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli

pytestmark = pytest.mark.gl


def run(*args):
    return CliRunner().invoke(cli, ["render", *map(str, args)])


def test_render_writes_png_and_exr(tmp_path):
    png, exr = tmp_path / "out.png", tmp_path / "out.exr"
    res = run(
        "builtin:sphere",
        "-o",
        png,
        "--aov",
        exr,
        "--size",
        "48x32",
        "--generator",
        "cel",
        "--set",
        "levels=3",
        "--detail",
        "depth",
        "--light",
        "dir:0,1,1",
        "--light",
        "point:2,2,2:0.5",
        "--x",
        "lambert_sum",
        "--background",
        "transparent",
    )
    assert res.exit_code == 0, res.output
    img = io.read_image(png)
    assert img.shape == (32, 48, 4)
    assert img[0, 0, 3] == 0 and img[16, 24, 3] == 1  # transparent background, opaque sphere
    aov = io.read_channels(exr)
    assert {
        "x",
        "D",
        "depth",
        "alpha",
        "coverage",
        "normal.X",
        "normal.Y",
        "normal.Z",
        "uv.U",
        "uv.V",
    } <= set(aov)
    assert aov["coverage"].shape == (32, 48)
    assert 0 < aov["D"][aov["coverage"] > 0].min() < aov["D"].max() <= 1


def test_texture_file_and_animation(tmp_path):
    tex = np.zeros((8, 16, 4), np.float32)
    tex[..., 0] = np.linspace(0, 1, 16)
    tex[..., 3] = 1
    io.write_image(tmp_path / "tone.png", tex)
    res = run(
        "builtin:plane",
        "-o",
        tmp_path / "a.png",
        "--texture",
        tmp_path / "tone.png",
        "--size",
        "16x16",
        "--eye",
        "0,0,3",
        "--light",
        "dir:0,0,1",
    )
    assert res.exit_code == 0, res.output
    assert io.read_image(tmp_path / "a.png")[8, 8, 0] == pytest.approx(1.0, abs=1 / 255)
    res = run(
        "builtin:sphere",
        "-o",
        tmp_path / "a.tif",
        "--generator",
        "dissolve",
        "--texture-frames",
        "4",
        "--frames",
        "3",
        "--size",
        "16x16",
        "--fps",
        "5",
    )
    assert res.exit_code == 0, res.output
    frames = io.read_frames(tmp_path / "a.tif")
    assert frames.shape[0] == 3
    assert np.abs(frames[0] - frames[1]).max() > 0.05  # the texture animates
    res = run(
        "builtin:sphere",
        "-o",
        tmp_path / "a.gif",
        "--generator",
        "dissolve",
        "--texture-frames",
        "4",
        "--frames",
        "2",
        "--size",
        "16x16",
    )
    assert res.exit_code == 0, res.output
    gif = io.read_frames(tmp_path / "a.gif")
    assert gif.shape[:3] == (2, 16, 16)  # two different frames: GIF keeps both
    assert np.abs(gif[0] - gif[1]).max() > 0.05


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--size", "0x4"], "--size"),
        (["--alpha", "sorted"], "--alpha"),
        (["--detail", "depth", "--param", "r=1"], "--param"),
        (["--param", "c=abc"], "--param"),
        (["--param", "nokey"], "--param"),
        (["--light", "spot:1,2,3"], "--light"),
        (["--light", "point:1,2"], "--light"),
        (["--background", "2,0,0"], "--background"),
        (["--generator", "nope"], "--generator"),
        (["--set", "nope=1"], "nope"),
        (["--eye", "0,0,0", "--target", "0,0,0"], "same point"),
        (["--eye", "1,2"], "--eye"),
        (["--aov", "x.png"], "--aov"),
        (["--frames", "2"], "--output"),
        (["--frames", "2", "-o", "y.gif", "--generator", "cel"], "--frames"),
        (["--texture", "missing.png"], "missing.png"),
        (["--time", "nan"], "--time"),
        (["--shape-detail"], "--shape-detail: needs a shape"),
        (["--samples", "3"], "--samples"),
        (["--outline-width", "2"], "--outline-width"),
        (["--x", "phong"], "--x"),
        (["--size", "4096x4096", "--max-memory", "64M"], "over the memory budget of 64.0 MiB"),
    ],
)
def test_bad_option_one_line_no_traceback(tmp_path, args, needle):
    res = run("builtin:sphere", "-o", tmp_path / "x.png", "--size", "8x8", *args)
    assert res.exit_code != 0
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert needle in lines[0]
    assert "Traceback" not in res.output
    assert not isinstance(res.exception, Exception) or isinstance(res.exception, SystemExit)
    assert not (tmp_path / "x.png").exists()


def test_bad_model_one_line(tmp_path):
    res = run("builtin:spott", "-o", tmp_path / "x.png")
    assert res.exit_code != 0
    assert len(res.output.strip().splitlines()) == 1
    assert "builtin:spot" in res.output


def test_a_corrupt_texture_is_named_by_its_option(tmp_path):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not a png at all")
    res = run("builtin:sphere", "--texture", bad, "-o", tmp_path / "x.png", "--size", "8x8")
    assert res.exit_code != 0
    assert res.output.strip().splitlines() == [
        f"Error: --texture: cannot read '{bad}': " + (res.output.split(f"'{bad}': ", 1)[1].strip())
    ]
    assert "path:" not in res.output and not (tmp_path / "x.png").exists()
