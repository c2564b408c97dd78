"""``tonekit presets list`` and ``tonekit presets show``."""

from __future__ import annotations

import json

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
    assert "x_source = 'light_direction_normal'" in res.output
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
    assert res.exit_code == 1
    assert "did you mean 'hologram'" in res.output
    assert "Traceback" not in res.output


def test_show_bad_file_names_the_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[preset]\nsummary = "x"\n[texture]\ngenerator = "cel"\n[look]\ndetial = 1\n')
    res = run("presets", "show", str(path))
    assert res.exit_code == 1
    assert "look.detial" in res.output and "detail_source" in res.output
