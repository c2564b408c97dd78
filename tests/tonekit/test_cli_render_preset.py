"""`tonekit render --preset`: the preset drives the render, given options override it."""

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli

pytestmark = pytest.mark.gl


def _run(*args):
    return CliRunner().invoke(cli, ["render", *map(str, args)])


def test_preset_renders_its_own_model_and_texture(tmp_path):
    out, aov = tmp_path / "h.png", tmp_path / "h.exr"
    res = _run("--preset", "half_transparent", "--size", "48x48", "-o", out, "--aov", aov)
    assert res.exit_code == 0, res.output
    assert io.read_image(out).shape == (48, 48, 4)
    ch = io.read_channels(aov)
    covered = ch["coverage"] > 0.5
    assert covered.any()
    # the preset's look (transparency at half detail) survives the CLI: mean alpha ~ 0.5
    assert 0.3 < ch["alpha"][covered].mean() < 0.7


def test_given_options_override_the_preset(tmp_path):
    base, over = tmp_path / "a.exr", tmp_path / "b.exr"
    _run("--preset", "classic_toon", "--size", "40x40", "-o", tmp_path / "a.png", "--aov", base)
    res = _run(
        "--preset",
        "classic_toon",
        "--size",
        "40x40",
        "-o",
        tmp_path / "b.png",
        "--aov",
        over,
        "--detail",
        "constant",
        "--param",
        "c=0.25",
    )
    assert res.exit_code == 0, res.output
    d = io.read_channels(over)["D"]
    cov = io.read_channels(over)["coverage"] > 0.5
    np.testing.assert_allclose(d[cov], 0.25, atol=1e-6)
    # an option the user did not give keeps the preset's value: same x AOV
    np.testing.assert_allclose(io.read_channels(base)["x"], io.read_channels(over)["x"], atol=1e-6)


def test_set_changes_the_presets_generator(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    _run("--preset", "classic_toon", "--size", "40x40", "-o", a)
    res = _run("--preset", "classic_toon", "--size", "40x40", "-o", b, "--set", "levels=6")
    assert res.exit_code == 0, res.output
    assert a.read_bytes() != b.read_bytes()


def test_animated_preset_writes_every_frame(tmp_path):
    out = tmp_path / "m.tif"
    res = _run("--preset", "metallic_sheen", "--size", "32x32", "--frames", 3, "-o", out)
    assert res.exit_code == 0, res.output
    seq = io.read_frames(out)
    assert seq.shape[:3] == (3, 32, 32)
    assert np.abs(seq[0] - seq[1]).max() > 0  # the lights move


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--preset", "hologramm", "-o", "x.png"], "did you mean 'hologram'"),
        (["--preset", "classic_toon", "--set", "levls=3", "-o", "x.png"], "did you mean 'levels'"),
        (["-o", "x.png"], "give a MODEL"),
        (["builtin:sphere", "--eye", "0,0,3", "--view", "0,0,1", "-o", "x.png"], "not both"),
    ],
)
def test_preset_user_errors(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    res = _run(*args)
    assert res.exit_code != 0
    assert needle in res.output and "Traceback" not in res.output
    assert not list(tmp_path.iterdir())


def test_builtins_are_framed_from_their_front_by_default(tmp_path):
    """Spot faces -z: without --eye/--view the CLI uses the built-in's front view."""
    from renderer.models import builtin_view

    assert builtin_view("builtin:spot") == (-1.0, 0.4, -1.0)
    assert builtin_view("builtin:sphere") is None and builtin_view("cow.obj") is None
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert _run("builtin:spot", "--size", "32x32", "-o", a).exit_code == 0
    assert _run("builtin:spot", "--size", "32x32", "--view=-1,0.4,-1", "-o", b).exit_code == 0
    assert a.read_bytes() == b.read_bytes()
