"""TOML nested hundreds of levels deep: one line naming the file, from every TOML reader.

Issue 18, section 3: a preset, channel map or scene file nested a few hundred levels deep
(arrays or inline tables) gave a 3,000-line RecursionError traceback in every reader. Each
reader goes through the one guarded loader (:mod:`tonekit.tomlfile`).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from tonekit.cli import cli

REPO = Path(__file__).parents[2]
BLENDER = REPO / "gallery" / "data" / "blender"
DEEP = 600  # tomllib's recursion gives out near 330 levels with Python's default limit


def nested(kind: str, n: int = DEEP) -> str:
    if kind == "array":
        return "[" * n + "]" * n
    if kind == "table":
        return "{a = " * n + "1" + "}" * n
    raise AssertionError(kind)


def deep_preset(tmp_path, kind) -> Path:
    path = tmp_path / f"deep_{kind}.toml"
    path.write_text(
        '[preset]\nsummary = "deep"\n[texture]\ngenerator = "cel"\n'
        f"[look]\nparams = {nested(kind)}\n"
    )
    return path


def deep_map(tmp_path, kind) -> Path:
    path = tmp_path / f"map_{kind}.toml"
    path.write_text(f'[map]\nsummary = "deep"\n[channels]\nnormal = {nested(kind)}\n')
    return path


def one_line_error(res, path):
    assert res.exit_code == 1, res.output
    text = res.output.strip()
    assert "Traceback" not in text and "RecursionError" not in text
    assert len(text.splitlines()) == 1, text[:2000]
    assert str(path) in text and "nested" in text and "levels deep" in text, text
    return text


KINDS = ["array", "table"]


@pytest.mark.parametrize("kind", KINDS)
def test_render_preset(tmp_path, kind):
    path = deep_preset(tmp_path, kind)
    res = CliRunner().invoke(cli, ["render", "--preset", str(path), "-o", str(tmp_path / "a.png")])
    one_line_error(res, path)


@pytest.mark.parametrize("kind", KINDS)
def test_shade_preset(tmp_path, kind):
    path = deep_preset(tmp_path, kind)
    res = CliRunner().invoke(cli, ["shade", str(BLENDER / "spot_passes.exr"), "--camera",
                                   str(BLENDER / "spot_passes.camera.json"), "--preset",
                                   str(path), "-o", str(tmp_path / "a.png")])  # fmt: skip
    one_line_error(res, path)


@pytest.mark.parametrize("kind", KINDS)
def test_shade_passes_map(tmp_path, kind):
    path = deep_map(tmp_path, kind)
    res = CliRunner().invoke(cli, ["shade", str(BLENDER / "spot_passes.exr"), "--camera",
                                   str(BLENDER / "spot_passes.camera.json"), "--passes",
                                   str(path), "-o", str(tmp_path / "a.png")])  # fmt: skip
    one_line_error(res, path)


@pytest.mark.parametrize("kind", KINDS)
def test_export_preset(tmp_path, kind):
    path = deep_preset(tmp_path, kind)
    res = CliRunner().invoke(
        cli, ["export", "--preset", str(path), "--target", "glsl", "-o", str(tmp_path / "e")]
    )
    one_line_error(res, path)
    assert not (tmp_path / "e").exists()


@pytest.mark.parametrize("kind", KINDS)
def test_presets_show(tmp_path, kind):
    path = deep_preset(tmp_path, kind)
    one_line_error(CliRunner().invoke(cli, ["presets", "show", str(path)]), path)


@pytest.mark.parametrize("kind", KINDS)
def test_library_readers_raise_their_own_error(tmp_path, kind):
    from tonekit.gallery.scene import SceneError, load_scene
    from tonekit.gallery.table1 import load_table_spec

    from tonekit.passes import PassesError, load_map
    from tonekit.presets import Preset, PresetError, load_preset

    path = deep_preset(tmp_path, kind)
    with pytest.raises(PresetError, match="levels deep"):
        load_preset(path)
    with pytest.raises(PresetError, match="levels deep"):
        Preset.from_text(path.read_text())
    with pytest.raises(PassesError, match="levels deep"):
        load_map(deep_map(tmp_path, kind))
    scene = tmp_path / "scene.toml"
    scene.write_text(f'[figure]\ntitle = "deep"\n[scene]\npreset = {nested(kind)}\n')
    with pytest.raises(SceneError, match=re.escape(str(scene)) + ".*levels deep"):
        load_scene(scene)
    with pytest.raises(SceneError, match="levels deep"):
        load_table_spec(scene)


def test_dotted_keys_deeper_than_any_file_needs(tmp_path):
    from tonekit.presets import PresetError, load_preset

    path = tmp_path / "dotted.toml"
    path.write_text('[preset]\nsummary = "d"\n[look]\n' + "a." * 3000 + "b = 1\n")
    with pytest.raises(PresetError, match="nested 3001 levels deep"):
        load_preset(path)


def test_the_guard_counts_only_real_nesting():
    from tonekit.tomlfile import MAX_DEPTH, bracket_depth, loads

    text = (
        'a = "[[[[{{{{"\nb = \'[[[[\'\nc = """\n[[[[\\"""\n"""\n'
        "d = '''[[[['''\n# [[[[[[[[\ne = [[1, 2], {x = [3]}]\n[t]\n[[arr]]\n"
    )
    assert bracket_depth(text) == 3
    import tomllib

    assert loads(text, where="t") == tomllib.loads(text)
    ok = "a = " + "[" * MAX_DEPTH + "]" * MAX_DEPTH
    assert loads(ok, where="t")["a"] == tomllib.loads(ok)["a"]
    with pytest.raises(Exception, match="nested 33 levels"):
        loads("a = " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), where="t")


def test_every_shipped_toml_file_loads_through_the_guard():
    from tonekit.tomlfile import load

    files = [
        *(REPO / "tonekit" / "presets" / "data").glob("*.toml"),
        *(REPO / "tonekit" / "passes" / "maps").glob("*.toml"),
        *(REPO / "gallery" / "scenes").glob("*.toml"),
    ]
    assert len(files) > 30
    for path in files:
        assert isinstance(load(path), dict)


def test_no_reader_parses_toml_around_the_guard():
    """One loader: no module but :mod:`tonekit.tomlfile` calls tomllib itself (in its code;
    a docstring's example may show the TOML text loading back)."""
    import ast

    offenders = []
    for folder in ("tonekit", "generators", "renderer", "gallery"):
        for path in (REPO / folder).rglob("*.py"):
            if path.name == "tomlfile.py":
                continue
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if (
                    isinstance(node, ast.Call)
                    and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("load", "loads")
                    and isinstance(node.func.value, ast.Name)
                    and node.func.value.id == "tomllib"
                ):
                    offenders.append(f"{path.relative_to(REPO)}:{node.lineno}")
    assert offenders == []
