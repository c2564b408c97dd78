"""``tonekit presets list`` and ``tonekit presets show``."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit.cli import cli
from tonekit.presets import preset_names


def run(*args):
    return CliRunner().invoke(cli, list(args))


def test_list_table_has_every_preset():
    res = run("presets", "list")
    assert res.exit_code == 0, res.output
    for name in preset_names():
        assert name in res.output
    assert "figure" in res.output


def test_list_json():
    res = run("presets", "list", "--json")
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)
    assert {r["name"] for r in rows} == set(preset_names())
    assert {"name", "summary", "figure"} <= set(rows[0])
    assert next(r for r in rows if r["name"] == "hologram")["figure"] == "12"


def test_show_prints_the_toml_text():
    res = run("presets", "show", "classic_toon")
    assert res.exit_code == 0, res.output
    assert "[texture]" in res.output and 'generator = "cel"' in res.output


def test_show_resolved_and_json():
    res = run("presets", "show", "hologram", "--resolved")
    assert res.exit_code == 0, res.output
    assert 'x_source = "light_direction_normal"' in res.output
    assert "samples = 4" in res.output  # a default, filled in
    res = run("presets", "show", "hologram", "--json")
    d = json.loads(res.output)
    assert d["look"]["detail_source"] == "depth" and d["figure"] == "12"


def test_show_a_file(tmp_path):
    text = (
        '[preset]\nsummary = "mine"\n[texture]\ngenerator = "cel"\n'
        '[look]\nx_source = "half_lambert"\n'
    )
    path = tmp_path / "mine.toml"
    path.write_text(text)
    res = run("presets", "show", str(path), "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["look"]["x_source"] == "half_lambert"


def test_show_unknown_is_one_line_error():
    res = run("presets", "show", "hologramm")
    assert res.exit_code == 2  # an unknown name on the command line: usage
    assert "did you mean 'hologram'" in res.output
    assert "Traceback" not in res.output


def test_show_bad_file_names_the_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[preset]\nsummary = "x"\n[texture]\ngenerator = "cel"\n[look]\ndetial = 1\n')
    res = run("presets", "show", str(path))
    assert res.exit_code == 1
    assert "look.detial" in res.output and "detail_source" in res.output


def _same_values(a, b) -> tuple[dict, dict]:
    """The resolved values of two presets, less where they came from."""
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        d.pop("name"), d.pop("path")
    return da, db


@pytest.mark.parametrize("name", preset_names())
def test_show_resolved_is_toml_that_loads_back_to_the_same_preset(name):
    from tonekit.presets import Preset, load_preset

    res = run("presets", "show", name, "--resolved")
    assert res.exit_code == 0, res.output
    data = tomllib.loads(res.output)  # valid TOML, as printed
    assert set(data) <= {"preset", "texture", "look", "lights", "animation"}
    again = Preset.from_text(res.output, name=name)
    original, reloaded = _same_values(load_preset(name), again)
    assert reloaded == original
    # and it is the *resolved* form: every default is written out
    assert data["look"].keys() == {k for k, v in original["look"].items() if v is not None}
    assert len(data["lights"]) == len(original["lights"]) >= 1


def test_show_resolved_leaves_out_none_and_keeps_file_textures(tmp_path):
    from tonekit import io
    from tonekit.presets import Preset, load_preset

    io.write_image(tmp_path / "ramp.png", np.full((4, 8, 4), 0.5, np.float32))
    path = tmp_path / "mine.toml"
    path.write_text(
        '[preset]\nsummary = "mine"\n[texture]\nfile = "ramp.png"\ndetail_at = "bottom"\n'
        '[[lights]]\nkind = "directional"\ndirection = [0.0, 1.0, 1.0]\n'
    )
    res = run("presets", "show", str(path), "--resolved")
    assert res.exit_code == 0, res.output
    assert "generator" not in res.output and "position" not in res.output  # None: left out
    data = tomllib.loads(res.output)
    assert data["texture"]["file"] == str((tmp_path / "ramp.png").resolve())
    elsewhere = Preset.from_text(res.output, name="mine")  # the path is absolute now
    original, reloaded = _same_values(load_preset(path), elsewhere)
    assert reloaded == original
