"""The GLSL preprocessor, without GL."""

from __future__ import annotations

import pytest
from tonekit.renderer.preprocess import (
    DEFINES_FILE,
    SHADER_DIR,
    PreprocessError,
    ShaderSource,
    parse_log,
    preprocess,
)

V = "#version 330 core\n"


def test_version_first_then_sorted_defines():
    src = preprocess(
        "main",
        defines={"ZED": 1, "ALPHA": None, "MID": "2.5"},
        loader={"main": "// header comment\n" + V + "void main() {}\n"},
    )
    lines = src.text.splitlines()
    assert lines[0] == "#version 330 core"
    assert lines[1:4] == ["#define ALPHA", "#define MID 2.5", "#define ZED 1"]
    assert lines[4:] == ["// header comment", "void main() {}"]
    assert src.origin(1) == ("main", 2)
    assert src.origin(2) == (DEFINES_FILE, 1)
    assert src.origin(6) == ("main", 3)


def test_same_define_set_same_text():
    loader = {"m": V + "x\n"}
    a = preprocess("m", defines={"B": None, "A": 3}, loader=loader)
    b = preprocess("m", defines={"A": 3, "B": None}, loader=loader)
    assert a.text == b.text


def test_include_resolution_and_line_map():
    files = {
        "main.glsl": V + 'int a;\n#include "lib/b.glsl"\nint c;\n',
        "lib/b.glsl": 'int b1;\n#include "lib/../d.glsl"  // comment\nint b2;\n',
        "d.glsl": "int d;\n",
    }
    src = preprocess("main.glsl", loader=files)
    body = src.text.splitlines()[1:]
    assert body == ["int a;", "int b1;", "int d;", "int b2;", "int c;"]
    assert [src.origin(i) for i in range(2, 7)] == [
        ("main.glsl", 2),
        ("lib/b.glsl", 1),
        ("d.glsl", 1),
        ("lib/b.glsl", 3),
        ("main.glsl", 4),
    ]


def test_pragma_once_includes_once():
    files = {"m": V + '#include "a"\n#include "a"\n', "a": "#pragma once\nint a;\n"}
    assert preprocess("m", loader=files).text.count("int a;") == 1
    files["a"] = "int a;\n"  # without the pragma: included twice, as in C
    assert preprocess("m", loader=files).text.count("int a;") == 2


def test_cycle_is_an_error():
    files = {"m": V + '#include "a"\n', "a": '#include "b"\n', "b": '#include "a"\n'}
    with pytest.raises(PreprocessError, match=r"include cycle: m -> a -> b -> a"):
        preprocess("m", loader=files)
    with pytest.raises(PreprocessError, match="cycle"):
        preprocess("m", loader={"m": V + '#include "m"\n'})


def test_depth_limit():
    files = {"m": V + '#include "f1"\n'}
    for i in range(1, 6):
        files[f"f{i}"] = f'#include "f{i + 1}"\n'
    files["f6"] = "int deep;\n"
    assert "int deep;" in preprocess("m", loader=files, max_depth=6).text
    with pytest.raises(PreprocessError, match="max_depth=5"):
        preprocess("m", loader=files, max_depth=5)


@pytest.mark.parametrize(
    ("files", "match"),
    [
        ({"m": "void main() {}\n" + V}, "first directive must be #version"),
        ({"m": "int x;\n"}, "first directive must be #version"),
        ({"m": V + '#include "a"\n', "a": V}, "only allowed first in the root"),
        ({"m": V + '#include "nope.glsl"\n'}, r"m:2: shader file 'nope.glsl' not found"),
        ({"m": V + "#include <a>\n"}, "expected #include"),
        ({"m": V + '#include "../../etc/passwd"\n'}, "leaves the shader directory"),
        ({"m": V + '#include "/abs.glsl"\n'}, "leaves the shader directory"),
    ],
)
def test_errors(files, match):
    with pytest.raises(PreprocessError, match=match):
        preprocess("m", loader=files)


def test_bad_defines():
    with pytest.raises(PreprocessError, match="not a GLSL identifier"):
        preprocess("m", defines={"1BAD": None}, loader={"m": V})
    with pytest.raises(PreprocessError, match="newline"):
        preprocess("m", defines={"A": "1\n#define B"}, loader={"m": V})
    with pytest.raises(PreprocessError, match="leave it out"):
        preprocess("m", defines={"A": False}, loader={"m": V})


def test_context_shows_numbered_original_lines():
    files = {"m": V + '#include "a"\n', "a": "l1\nl2\nl3 bad\nl4\nl5\n"}
    src = preprocess("m", defines={"X": 1}, loader=files)
    assembled = src.text.splitlines().index("l3 bad") + 1
    assert src.origin(assembled) == ("a", 3)
    ctx = src.context(assembled, radius=1)
    assert ctx.splitlines() == ["  2 | l2", "> 3 | l3 bad", "  4 | l4"]


def test_parse_log_formats():
    assert parse_log("0:12(5): error: x") == [(12, "error: x")]
    assert parse_log("0(7) : error C1008: y") == [(7, "error C1008: y")]
    assert parse_log("ERROR: 0:3: 'z' : undeclared") == [(3, "'z' : undeclared")]
    assert parse_log("random text") == []


def test_package_shaders_assemble():
    """Every package shader preprocesses; #version stays first."""
    stages = sorted(SHADER_DIR.glob("*.vert.glsl")) + sorted(SHADER_DIR.glob("*.frag.glsl"))
    assert len(stages) >= 4  # shipped as *.glsl (pyproject package-data)
    for path in stages:
        src = preprocess(path.name, defines={"X_SOURCE_LAMBERT": None, "D_SOURCE_DEPTH": None})
        assert isinstance(src, ShaderSource)
        assert src.text.startswith("#version 330 core\n")
        assert "#include" not in src.text
