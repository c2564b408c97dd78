"""`tonekit analyze`: table, JSON, --plot PNG, --texture, and one-line user errors."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli


@pytest.fixture
def run():
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(cli, [str(a) for a in args])

    return invoke


@pytest.fixture
def render(tmp_path):
    """A small banded disc PNG and its AOV EXR."""
    size = 48
    yy, xx = np.mgrid[:size, :size].astype(np.float32)
    cover = np.hypot(xx - 24, yy - 24) < 18
    x = np.clip((xx - 6) / 36, 0, 1) * cover
    depth = (2 + yy / size) * cover
    alpha = np.where(cover, 1 - yy / size, 0).astype(np.float32)
    tone = np.where(cover, 0.2 + 0.6 * np.floor(x * 3).clip(0, 2) / 2, 1.0)
    rgba = np.dstack([tone, tone, tone, np.ones_like(tone)]).astype(np.float32)
    png, exr = tmp_path / "frame.png", tmp_path / "frame.exr"
    io.write_image(png, rgba)
    io.write_channels(
        exr,
        {
            "x": x.astype(np.float32),
            "depth": depth.astype(np.float32),
            "alpha": alpha,
            "coverage": cover.astype(np.float32),
        },
    )
    return png, exr


def test_table(run, render):
    png, exr = render
    res = run("analyze", png, "--aov", exr)
    assert res.exit_code == 0, res.output
    for key in ("tone_levels", "rho_alpha_depth", "edge_density"):
        assert key in res.output


def test_json_parses_and_plot_writes_a_png(run, render, tmp_path):
    png, exr = render
    out = tmp_path / "curves.png"
    res = run("analyze", png, "--aov", exr, "--json", "--plot", out)
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["tone_levels"] == 3
    assert data["rho_alpha_depth"] < -0.9
    assert all(v is None or isinstance(v, float) for v in data.values())
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curves.png", "frame.exr", "frame.png"]


def test_texture_mode(run, tmp_path):
    ramp = np.tile(np.linspace(0, 1, 64, dtype=np.float32)[None, :, None], (16, 1, 4))
    path = tmp_path / "ramp.png"
    io.write_image(path, ramp)
    res = run("analyze", path, "--texture", "--json", "--plot", tmp_path / "t.png")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["tone_spearman"] == pytest.approx(1.0)
    assert (tmp_path / "t.png").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["missing.png"], ["missing.png"]),
        (["{png}", "--aov", "missing.exr"], ["missing.exr"]),
        (["{png}", "--plot", "{tmp}/c.png"], ["--plot", "--aov"]),
        (["{png}", "--mask", "coverage"], ["--mask", "coverage"]),
        (["{png}", "--aov", "{exr}", "--plot", "{tmp}/c.jpg"], ["--plot", ".png"]),
    ],
)
def test_user_errors_are_one_line(run, render, tmp_path, args, words):
    png, exr = render
    args = [a.format(png=png, exr=exr, tmp=tmp_path) for a in args]
    res = run("analyze", *args)
    assert res.exit_code != 0
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output
    for w in words:
        assert w in lines[0]


def test_sequence_mode(run, tmp_path):
    rng = np.random.default_rng(0)
    noise = rng.random((32, 32)).astype(np.float32)
    frames = np.ones((6, 32, 32, 4), np.float32)
    for i in range(6):
        frames[i, ..., 3] = (noise >= i / 5).astype(np.float32)
    path = tmp_path / "wipe.tif"
    io.write_frames(path, frames)
    res = run("analyze", path, "--sequence", "--json", "--plot", tmp_path / "s.png")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["frames"] == 6
    assert data["covered_range"] > 0.9
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"
