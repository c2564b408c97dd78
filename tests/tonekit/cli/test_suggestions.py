"""What a new user tripped on (issue 18, section 4): each unknown name says "did you mean",
and the exit status follows the README's rule (2: the command line, 1: a bad input).

``test_exit_codes`` checks the rule on every option; these are the issue's own examples,
and the bad inputs that exit 1.
"""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from tonekit.cli import cli


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def assert_one_line(res, code: int, *needles: str) -> None:
    assert res.exit_code == code, res.output
    assert res.output.startswith("Error: ") and res.output.count("\n") == 1, res.output
    for needle in needles:
        assert needle in res.output, res.output


@pytest.mark.parametrize(
    ("args", "suggestion"),
    [
        (["render", "--preset", "holograms"], "'hologram'"),
        (["render", "--set", "levls=3"], "'levels'"),
        (["render", "--generator", "hatchin"], "'hatching'"),
        (["render", "--param", "z_mn=1"], "'z_min'"),
        (["render", "--x", "lamber"], "'lambert'"),
        (["render", "--detail", "orientaton"], "'orientation'"),
        (["export", "builtin:spot", "--target", "three"], "'threejs'"),
        (["rendr", "-o", "out.png"], "'render'"),
        (["presets", "shw", "-o", "out.png"], "'show'"),
        (["render", "builtin:spto"], "'builtin:spot'"),
        (["export", "builtin:bunyn", "--target", "glsl"], "'builtin:bunny'"),
        (["render", "spot"], "'builtin:spot'"),
        (["render", "-o", "out.png", "--preset", "holograms"], "'hologram'"),
        (["texture", "hatchin"], "'hatching'"),
        (["texture", "hatching", "--set", "levls=3"], "'levels'"),
        (["render", "--blnd"], "'--blend'"),
        (["shade", "p.exr", "--passes", "blendr"], "'blender'"),
        (["shade", "p.exr", "--channel", "nromal=N.X,N.Y,N.Z"], "'normal'"),
    ],
)
def test_an_unknown_name_is_a_usage_error_that_says_did_you_mean(
    tmp_path, monkeypatch, args, suggestion
):
    monkeypatch.chdir(tmp_path)
    assert_one_line(run(*args, "-o", "out.png"), 2, f"did you mean {suggestion}?")


def test_a_tam_parameter_says_did_you_mean(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = run("texture", "hatching", "--tam", "4", "--set", "darknes=1", "-o", "t.tif")
    assert_one_line(res, 2, "--set", "did you mean 'darkness'?")


def test_a_parameter_of_another_detail_source_names_that_source(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = run("render", "builtin:sphere", "--param", "z_min=1", "-o", "out.png")
    assert_one_line(res, 2, "--param", "'z_min' belongs to --detail depth or --detail focus")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["render", "--max-memory", "lots"], "'--max-memory': expected a size"),
        (["render", "--light", "sun:1,2,3"], "--light"),
        (["render", "--param", "c"], "'--param': expected KEY=VALUE"),
        (["shade", "p.exr", "--frames", "1-x"], "--frames"),
        (["texture", "cel", "--tam", "99"], "--tam"),
        (["texture", "cel", "--detail-rows", "4"], "--detail-rows: applies to a TAM only"),
    ],
)
def test_a_malformed_value_or_combination_is_a_usage_error(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    assert_one_line(run(*args, "-o", "out.png"), 2, needle)


def test_bad_inputs_exit_1(tmp_path, monkeypatch):
    """A file that is missing, a folder given for a file, a broken preset file: exit 1."""
    monkeypatch.chdir(tmp_path)
    broken = tmp_path / "broken.toml"
    broken.write_text("[preset]\nsummary = 'x'\n[texture]\ngenerator = 'cel'\n[look]\ndetial = 1\n")
    for args, needle in (
        (["render", "builtin:sphere", "--texture", "missing.png"], "--texture"),
        (["render", "missing.obj"], "missing.obj"),
        (["render", "builtin:sphere", "--preset", "missing.toml"], "missing.toml"),
        (["render", "builtin:sphere", "--preset", broken], "did you mean 'detail_source'"),
    ):
        assert_one_line(run(*args, "-o", "out.png"), 1, needle)
    assert_one_line(run("render", "builtin:sphere", "-o", tmp_path), 1, "is a directory")
    assert_one_line(run("presets", "show", "missing.toml"), 1, "missing.toml")
    assert_one_line(run("analyze", tmp_path), 1, "is a directory")
    assert_one_line(run("presets", "show", "holograms"), 2, "did you mean 'hologram'?")
