"""`tonekit texture`: list, one texture, animated output, the sheet, and user errors."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

import generators
from tonekit import io
from tonekit.cli import cli


@pytest.fixture
def run():
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(cli, [str(a) for a in args], catch_exceptions=False)

    return invoke


def test_list_table_and_json(run):
    res = run("texture", "list")
    assert res.exit_code == 0
    for name in generators.names():
        assert name in res.output
    data = json.loads(run("texture", "list", "--json").output)
    assert {d["name"] for d in data} == set(generators.names())
    assert all("params" in d and isinstance(d["params"], list) for d in data)


def test_write_one_texture_matches_python_api(run, tmp_path):
    name = "cel"
    out = tmp_path / "cel.png"
    res = run("texture", name, "--size", "64x32", "--seed", 3, "--set", "levels=3", "-o", out)
    assert res.exit_code == 0, res.output
    tex = io.read_image(out)
    expected = generators.generate(name, (32, 64), rng=3, levels=3)
    assert tex.shape == (32, 64, 4)
    np.testing.assert_allclose(tex, expected, atol=0.5 / 255 + 1e-6)


def test_same_seed_same_bytes(run, tmp_path):
    for name in ("a.png", "b.png"):
        run("texture", generators.names()[0], "--size", "32x16", "--seed", 5, "-o", tmp_path / name)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_animated_output(run, tmp_path):
    animated = [g.name for g in generators.all_generators() if g.animated]
    if not animated:
        pytest.skip("no animated generator registered")
    out = tmp_path / "anim.gif"
    res = run("texture", animated[0], "--size", "32x16", "--frames", 4, "-o", out)
    assert res.exit_code == 0, res.output
    assert io.read_frames(out).shape[:3] == (4, 16, 32)


def test_sheet(run, tmp_path):
    out = tmp_path / "sheet.png"
    res = run("texture", "sheet", "--size", "64x32", "-o", out)
    assert res.exit_code == 0, res.output
    img = io.read_image(out)
    assert img.shape[0] > 32 * (len(generators.names()) // 4) and img.shape[2] == 3


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["texture", "cell", "-o", "x.png"], "did you mean 'cel'"),
        (["texture", "cel", "--set", "levls=3", "-o", "x.png"], "did you mean 'levels'"),
        (["texture", "cel", "--set", "levels", "-o", "x.png"], "expected key=value"),
        (["texture", "cel", "--set", "levels=many", "-o", "x.png"], "levels: expected an integer"),
        (["texture", "cel", "--size", "64by32", "-o", "x.png"], "WIDTHxHEIGHT"),
        (["texture", "cel", "-o", "x.bmp2"], "unsupported extension"),
        (["texture", "cel", "--frames", "3", "-o", "x.gif"], "not animated"),
        (["texture", "cel", "-o", "no/such/dir/x.png"], "output folder does not exist"),
    ],
)
def test_user_errors_are_one_line_without_traceback(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, args)
    assert res.exit_code != 0
    assert needle in res.output
    assert "Traceback" not in res.output
    assert not list(tmp_path.glob("x.*"))
    # one readable error line (click's usage header aside)
    assert len([ln for ln in res.output.splitlines() if ln.startswith("Error")]) == 1


def test_help_on_every_generator(run):
    for name in generators.names():
        res = run("texture", name, "--help")
        assert res.exit_code == 0
        for p in generators.get(name).params:
            assert p.name in res.output
