"""tonekit's one parameter descriptor: kinds, checks, text forms, JSON form, did you mean."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

from tonekit.core.params import (
    KINDS,
    REQUIRED,
    Param,
    ParamError,
    check_table,
    closest,
    find,
    unknown,
)


class Custom(ValueError):
    def __init__(self, name, reason):
        super().__init__(f"<{name}> {reason}")
        self.name, self.reason = name, reason


@pytest.mark.parametrize(
    ("param", "value", "expected"),
    [
        (Param("w", "float", 1.0, "w", low=0, high=4), 2, 2.0),
        (Param("w", "float", 1.0, "w"), np.float32(0.5), 0.5),
        (Param("n", "int", 1, "n", low=1), 3.0, 3),
        (Param("n", "int", 1, "n", low=1), np.int64(7), 7),
        (Param("b", "bool", True, "b"), np.bool_(False), False),
        (Param("s", "str", "", "s"), "abc", "abc"),
        (Param("m", "choice", "a", "m", choices=("a", "b")), "b", "b"),
        (Param("k", "choice", 4, "k", choices=(1, 2, 4)), 2.0, 2),
        (Param("sh", "choice", None, "sh", choices=(None, "sphere")), "none", None),
        (Param("c", "color", (0, 0, 0), "c"), [1, 0.5, 0], (1.0, 0.5, 0.0)),
        (Param("c", "color", (0, 0, 0), "c"), "#ff8000", (1.0, 128 / 255, 0.0)),
        (Param("c", "color", (0, 0, 0, 1), "c", alpha=True), (1, 1, 1), (1.0, 1.0, 1.0, 1.0)),
        (
            Param("c", "color", (0, 0, 0, 1), "c", alpha=True),
            np.array([0, 0, 0, 0.5]),
            (0, 0, 0, 0.5),
        ),
        (Param("v", "floats", None, "v", items=("x", "y", "z")), [1, 2, 3], (1.0, 2.0, 3.0)),
        (Param("f", "floats", (0.0,), "f", low=0, high=1), (0.25, 1), (0.25, 1.0)),
        (Param("hw", "ints", (1, 1), "hw", items=("height", "width"), low=1), [8, 32], (8, 32)),
        (Param("z", "float", None, "z", auto="from the bounds"), "auto", None),
        (Param("z", "float", None, "z", auto="from the bounds"), None, None),
        (Param("t", "free", {}, "t"), {"a": 1}, {"a": 1}),
    ],
)
def test_check_normalises_each_kind(param, value, expected):
    out = param.check(value)
    assert out == expected and type(out) is type(expected)


@pytest.mark.parametrize(
    ("param", "value", "message"),
    [
        (
            Param("w", "float", 1.0, "w", low=0, high=4),
            9,
            r"^w: expected a value in \[0, 4\], got 9$",
        ),
        (Param("w", "float", 1.0, "w", low=0, low_open=True), 0, r"in \(0, inf\], got 0"),
        (Param("w", "float", 1.0, "w"), "3", "^w: expected a number, got '3'$"),
        (Param("w", "float", 1.0, "w"), True, "expected a number, got True"),
        (Param("w", "float", 1.0, "w"), float("nan"), "expected a finite number"),
        (Param("n", "int", 1, "n"), 2.5, "^n: expected an integer, got 2.5$"),
        (Param("b", "bool", True, "b"), "yes", "^b: expected true or false, got 'yes'$"),
        (Param("s", "str", "", "s"), 3, "expected a string, got 3"),
        (
            Param("m", "choice", "phong", "m", choices=("phong", "blinn")),
            "phnog",
            r"^m: unknown value 'phnog'; did you mean 'phong'\? \(valid: phong, blinn\)$",
        ),
        (Param("k", "choice", 4, "k", choices=(1, 2, 4)), 3, "^k: expected one of 1, 2, 4, got 3$"),
        (Param("k", "choice", 1, "k", choices=(1, 2, 4)), True, "got True"),  # a flag is no count
        (Param("c", "color", (0, 0, 0), "c"), [1, 1], r"expected a colour \[r, g, b\] in \[0, 1\]"),
        (
            Param("c", "color", (0, 0, 0), "c"),
            [1, 1, 2],
            r"colour values in \[0, 1\], got \[1, 1, 2\]",
        ),
        (Param("c", "color", (0, 0, 0), "c"), "#ff000080", "'#rrggbb'"),  # no alpha here
        (
            Param("v", "floats", None, "v", items=("x", "y", "z")),
            [1, 2],
            r"\[x, y, z\] \(a list of 3",
        ),
        (Param("f", "floats", (0.0,), "f", low=0, high=1), [0, 2], r"^f\[1\]: expected a value"),
        (Param("f", "floats", (0.0,), "f"), [], "a list of numbers"),
        (Param("t", "free", {}, "t"), [1], "expected a table"),
        (Param("z", "float", 1.0, "z"), "auto", "expected a number, got 'auto'"),  # not automatic
    ],
)
def test_check_refuses_naming_the_parameter_and_echoing_the_value(param, value, message):
    with pytest.raises(ParamError, match=message) as info:
        param.check(value)
    assert info.value.name.startswith(param.name)
    assert str(info.value) == f"{info.value.name}: {info.value.reason}"


def test_the_caller_chooses_the_error_and_the_path():
    p = Param("width", "float", 1.0, "w", low=0)
    with pytest.raises(Custom) as info:
        p.check(-1, where="texture.params.width", error=Custom)
    assert info.value.name == "texture.params.width" and "got -1" in info.value.reason


@pytest.mark.parametrize(
    ("param", "text", "expected"),
    [
        (Param("w", "float", 1.0, "w"), " 2.5 ", 2.5),
        (Param("n", "int", 1, "n"), "3", 3),
        (Param("n", "int", 1, "n"), "3.0", 3),
        (Param("b", "bool", True, "b"), "off", False),
        (Param("b", "bool", True, "b"), "Yes", True),
        (Param("k", "choice", 4, "k", choices=(1, 2, 4)), "2", 2),
        (Param("sh", "choice", None, "sh", choices=(None, "sphere")), "none", None),
        (Param("c", "color", (0, 0, 0), "c"), "0,0.5,1", (0.0, 0.5, 1.0)),
        (Param("c", "color", (1, 1, 1, 1), "c", alpha=True), "transparent", (1.0, 1.0, 1.0, 0.0)),
        (Param("c", "color", (1, 1, 1, 1), "c", alpha=True), "#00000080", (0, 0, 0, 128 / 255)),
        (Param("hw", "ints", (1, 1), "hw", items=("height", "width")), "8, 32", (8, 32)),
        (Param("z", "float", None, "z", auto="x"), "auto", None),
    ],
)
def test_parse_reads_command_line_text(param, text, expected):
    assert param.parse(text) == expected


@pytest.mark.parametrize(
    ("param", "text", "message"),
    [
        (Param("w", "float", 1.0, "w"), "wide", "^w: expected a number, got 'wide'$"),
        (Param("n", "int", 1, "n"), "2.5", "expected an integer, got 2.5"),
        (Param("b", "bool", True, "b"), "maybe", "expected true or false, got 'maybe'"),
        (Param("c", "color", (0, 0, 0), "c"), "red", r"expected a colour \[r, g, b\]"),
        (Param("m", "choice", "a", "m", choices=("a", "b")), "c", "unknown value 'c'"),
    ],
)
def test_parse_refuses_with_the_same_words(param, text, message):
    with pytest.raises(ParamError, match=message):
        param.parse(text)


def test_descriptions():
    p = Param("width", "float", 1.0, "line width in pixels", low=0, low_open=True, high=16)
    assert p.expected() == "a number in (0, 16]"
    assert p.describe() == "line width in pixels (a number in (0, 16]; default 1)"
    assert p.describe_range() == "(0, 16]"
    c = Param("alpha", "choice", "opaque", "mode", choices=("opaque", "front"))
    assert c.describe() == "mode (one of opaque, front; default opaque)"
    assert c.describe_range() == "opaque|front"
    a = Param("z_min", "float", None, "near depth", low=0, auto="nearest depth of the bounds")
    assert a.describe().endswith("; default automatic: nearest depth of the bounds)")
    hw = Param("shape", "ints", (64, 256), "size", items=("height", "width"), low=1, high=8192)
    assert hw.expected() == "[height, width] (a list of 2 integers), each in [1, 8192]"
    assert hw.default_text() == "[64, 256]"
    assert Param("bg", "color", (1, 1, 1, 1), "bg", alpha=True).default_text() == "[1, 1, 1, 1]"
    assert Param("b", "bool", False, "b").default_text() == "false"


def test_json_form_is_plain_json_and_names_everything():
    p = Param("ink", "color", (0.1, 0.1, 0.1), "ink colour")
    data = json.loads(json.dumps(p.to_json()))
    assert data["kind"] == "color" and data["default"] == [0.1, 0.1, 0.1]
    assert data["describe"] == p.describe() and data["expected"] == p.expected()
    assert data["alpha"] is False and data["choices"] is None and data["required"] is False
    c = Param("shape", "choice", None, "shape", choices=(None, "sphere"))
    assert c.to_json()["choices"] == [None, "sphere"]
    assert c.to_json()["choice_names"] == ["none", "sphere"]
    t = Param("outline", "table", None, "t", keys={"width": Param("width", "float", 1.0, "w")})
    assert [k["name"] for k in t.to_json()["keys"]] == ["width"]


def test_a_bad_descriptor_fails_where_it_is_written():
    with pytest.raises(ValueError, match="unknown kind 'number'"):
        Param("r", "number", 1.0, "r")
    with pytest.raises(ValueError, match="default is not valid.*got 5"):
        Param("r", "float", 5.0, "r", high=1.0)
    with pytest.raises(ValueError, match="a choice needs choices"):
        Param("m", "choice", "a", "m")
    with pytest.raises(ValueError, match="alpha is for colours"):
        Param("n", "int", 1, "n", alpha=True)


def test_did_you_mean():
    assert closest("detial", ["detail_source", "x_source"]) == "detail_source"
    assert closest("zzz", ["alpha", "beta"]) is None
    msg = unknown("parameter", "levls", ["levels", "softness"], owner="for generator 'cel'")
    assert msg == (
        "unknown parameter 'levls' for generator 'cel'; did you mean 'levels'? "
        "(valid: levels, softness)"
    )
    assert unknown("key", "x", []) == "unknown key 'x' (valid: none)"
    with pytest.raises(ParamError, match="did you mean 'width'") as info:
        find([Param("width", "float", 1.0, "w")], "widht")
    assert info.value.name == "widht"


def test_check_table_fills_defaults_and_names_paths():
    keys = {
        "name": Param("name", "str", REQUIRED, "name"),
        "size": Param("size", "int", 4, "size", low=1),
        "tint": Param("tint", "table", {}, "tint", keys={"r": Param("r", "float", 0.5, "r")}),
        "items": Param("items", "tables", (), "i", keys={"n": Param("n", "int", 1, "n")}),
    }
    out = check_table(keys, {"name": "a", "items": [{"n": 2}, {}]})
    assert out == {"name": "a", "size": 4, "tint": {"r": 0.5}, "items": ({"n": 2}, {"n": 1})}
    with pytest.raises(ParamError, match=r"^look\.sise: unknown key 'sise'; did you mean 'size'"):
        check_table(keys, {"name": "a", "sise": 2}, prefix="look.")
    with pytest.raises(ParamError, match="^name: missing required key$"):
        check_table(keys, {})
    with pytest.raises(ParamError, match=r"^tint\.r: expected a number"):
        check_table(keys, {"name": "a", "tint": {"r": "red"}})
    with pytest.raises(ParamError, match=r"^items\[1\]\.n: expected an integer"):
        check_table(keys, {"name": "a", "items": [{}, {"n": 0.5}]})


def test_errors_pickle_with_their_parts():
    from tonekit.generators import ParameterError
    from tonekit.renderer import LookError

    for exc in (ParamError("a", "bad"), ParameterError("b: worse"), LookError("c", "worst")):
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is type(exc) and str(back) == str(exc) and back.name == exc.name
    assert issubclass(LookError, ParamError) and issubclass(ParameterError, ParamError)


def test_the_four_descriptors_are_one():
    # Generators' parameters, the sources', the Look's fields and the schema's keys are all
    # the one Param, with the one kind vocabulary.
    from tonekit.renderer import look, sources

    from tonekit import generators, schema
    from tonekit.presets._preset_schema import PRESET_SCHEMA

    found = [p for g in generators.all_generators() for p in g.params]
    found += [p for g in generators.all_generators() if g.tam for p in g.tam.params]
    found += list(generators.TAM_ARGS)
    found += [
        p
        for t in (sources.X_SOURCE_TABLE, sources.DETAIL_SOURCE_TABLE, sources.SHAPE_TABLE)
        for s in t
        for p in s.params
    ]
    found += [*look.LOOK_FIELDS, *look.OUTLINE_FIELDS]

    def keys(table):
        for k in table.values():
            yield k
            yield from keys(k.keys)

    found += list(keys(PRESET_SCHEMA))
    assert len(found) > 150
    for p in found:
        assert isinstance(p, Param) and p.kind in KINDS, p
        json.dumps(p.to_json())  # every one has a JSON form
    assert issubclass(look.Field, Param) and issubclass(schema.Key, Param)


def test_importing_the_descriptor_loads_nothing_heavy():
    code = (
        "import sys, tonekit.core.params; "
        "print(sorted(m for m in sys.modules if m.startswith(('tonekit', 'numpy'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['tonekit', 'tonekit.core', 'tonekit.core.params']"
