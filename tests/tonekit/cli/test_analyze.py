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
    plot = io.read_image(tmp_path / "t.png")  # a real plot: decodes, has drawn lines on it
    assert plot.shape[0] > 100 and plot.shape[1] > 100 and plot[..., :3].std() > 0.02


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


# ---------------------------------------------------------------- texture QA: units, verdicts


def _ramp(h=16, w=64):
    return np.tile(np.linspace(0, 1, w, dtype=np.float32)[None, :, None], (h, 1, 4))


def _verdicts(output: str) -> dict[str, str]:
    """``claim -> 'yes' | 'no'`` from the verdict lines of the texture table."""
    lines = output.split("verdicts", 1)[1].splitlines()[1:]
    return dict(ln.strip().split(" (", 1)[0].rsplit(": ", 1) for ln in lines if ln.strip())


def _bands():
    """Two flat tone bands; the dark one striped by row: flat edges that do not match."""
    tex = np.full((16, 64, 4), 0.8, np.float32)
    tex[:, :32, :3] = 0.2 + 0.1 * (np.arange(16) % 2)[:, None, None]
    return tex


def test_texture_table_has_units_and_verdicts(run, tmp_path):
    path = tmp_path / "ramp.png"
    io.write_image(path, _ramp())
    res = run("analyze", path, "--texture")
    assert res.exit_code == 0, res.output
    assert "unit" in res.output and "meaning" in res.output
    assert "luma" in res.output and "ratio" in res.output and "rho" in res.output
    assert _verdicts(res.output) == {
        "tone rises along x": "yes",
        "values within [0, 1]": "yes",
        "pattern tiles along x": "yes",  # less the ramp nothing is left: nothing to break
        "pattern tiles along y": "yes",  # every row the same
    }
    io.write_image(path, _bands())
    res = run("analyze", path, "--texture")
    assert _verdicts(res.output)["pattern tiles along x"] == "no"
    assert "a jump across the wrap between otherwise flat edges" in res.output  # ratio inf


def test_strict_fails_with_status_3_on_a_falling_tone(run, tmp_path):
    path = tmp_path / "reversed.png"
    io.write_image(path, _ramp()[:, ::-1])
    res = run("analyze", path, "--texture")
    assert res.exit_code == 0 and _verdicts(res.output)["tone rises along x"] == "no"
    res = run("analyze", path, "--texture", "--strict")
    assert res.exit_code == 3
    assert res.output.strip().splitlines()[-1] == (
        "Error: --strict: 1 required property failed: tone rises along x"
    )
    ok = tmp_path / "ramp.png"
    io.write_image(ok, _ramp())
    assert run("analyze", ok, "--texture", "--strict").exit_code == 0


def test_strict_checks_the_stored_range_of_a_float_texture(run, tmp_path):
    tex = _ramp()
    tex[..., 3] = 1.5  # an EXR may hold values outside [0, 1]; tonekit clips them on load
    path = tmp_path / "hdr.exr"
    io.write_image(path, tex)
    res = run("analyze", path, "--texture", "--strict")
    assert res.exit_code == 3, res.output
    assert _verdicts(res.output)["values within [0, 1]"] == "no"
    assert "clips to [0, 1]" in res.output


def test_tileable_makes_the_seam_verdict_required(run, tmp_path):
    h, w = 32, 64
    yy, xx = np.mgrid[:h, :w]
    ramp = np.linspace(0.1, 0.9, w)[None, :]
    periodic = ramp + 0.05 * np.sin(2 * np.pi * 3 * xx / w) * np.cos(2 * np.pi * 2 * yy / h)
    skew = ramp + 0.1 * (xx / w) * (yy / h)  # a pattern that does not wrap
    for name, grey in (("tile", periodic), ("skew", skew)):
        io.write_image(tmp_path / f"{name}.exr", np.repeat(grey[..., None], 4, -1).astype("f4"))
    tile, skew = tmp_path / "tile.exr", tmp_path / "skew.exr"
    assert run("analyze", tile, "--texture", "--strict", "--tileable", "xy").exit_code == 0
    assert run("analyze", skew, "--texture", "--strict").exit_code == 0  # tiling not required
    res = run("analyze", skew, "--texture", "--strict", "--tileable", "x")
    assert res.exit_code == 3 and "pattern tiles along x" in res.output.splitlines()[-1]


def test_texture_json_is_one_flat_object_of_the_report(run, tmp_path):
    from tonekit.analysis import texture_report
    from tonekit.analysis.texture_qa import TEXTURE_METRICS

    path = tmp_path / "bands.png"
    io.write_image(path, _bands())
    res = run("analyze", path, "--texture", "--json", "--strict")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert list(data) == list(texture_report(io.load_tone_texture(path)))
    assert all(v is None or isinstance(v, float) for v in data.values())
    assert data["seam_x_detrended"] is None  # inf has no JSON form: null, as documented
    assert set(data) == set(TEXTURE_METRICS)  # every metric has a unit and a meaning


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["{png}", "--strict"], ["--strict", "--texture"]),
        (["{png}", "--tileable", "x"], ["--tileable", "--texture"]),
        (["{tmp}/nothing.png", "--texture"], ["IMAGE: file not found", "nothing.png"]),
        (["{png}", "--aov", "{tmp}/none.exr"], ["--aov: file not found"]),
        (["{png}", "--aov", "{exr}", "--plot", "{png}"], ["--plot", "IMAGE input"]),
        (["{png}", "--aov", "{exr}", "--plot", "{tmp}/no/c.png"], ["--plot: folder"]),
    ],
)
def test_option_errors_name_the_option(run, render, tmp_path, args, words):
    png, exr = render
    before = sorted(tmp_path.rglob("*"))
    res = run("analyze", *[a.format(png=png, exr=exr, tmp=tmp_path) for a in args])
    assert res.exit_code in (1, 2)
    assert res.output.count("\n") == 1 and res.output.startswith("Error: "), res.output
    for w in words:
        assert w in res.output
    assert "path:" not in res.output
    assert sorted(tmp_path.rglob("*")) == before  # nothing written or overwritten
