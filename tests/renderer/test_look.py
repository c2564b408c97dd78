"""The Look table: validation, data form, defines and uniforms all come from one table."""

from __future__ import annotations

import pytest
from tonekit.renderer import LOOK_FIELDS, Look, LookError, Outline
from tonekit.renderer.look import FIELD, look_defines
from tonekit.renderer.renderer import xtoon_uniforms
from tonekit.renderer.sources import BY_DEFINE, DETAIL_SOURCE_TABLE, X_SOURCE_TABLE


@pytest.mark.parametrize(
    ("kwargs", "field", "match"),
    [
        (dict(x_source="phong"), "x_source", "unknown value 'phong'"),
        (dict(x_source="lambrt"), "x_source", "did you mean 'lambert'"),
        (dict(detail_source="depth", params={"c": 0.5}), "params.c", "for detail_source 'depth'"),
        (dict(detail_source="depth", params={"zmin": 1}), "params.zmin", "did you mean 'z_min'"),
        (
            dict(detail_source="depth", params={"z_min": 1, "z_max": 3, "r": 2}),
            "params.z_max",
            "not both",
        ),
        (
            dict(detail_source="depth", params={"z_min": 2, "z_max": 1}),
            "params.z_max",
            "must be > z_min",
        ),
        (dict(detail_source="depth", params={"r": 1.0}), "params.r", r"in \(1, inf\]"),
        (
            dict(detail_source="focus", params={"focus": 1, "z_min": 0.5, "r": 4}),
            "params.focus",
            r"focus - r \* z_min > 0",
        ),
        (dict(params={"c": 2}), "params.c", r"in \[0, 1\], got 2"),
        (
            dict(detail_source="highlight", params={"highlight_model": "cook"}),
            "params.highlight_model",
            "valid: phong, blinn",
        ),
        (
            dict(shape="smooth", params={"smooth_iterations": 2.5}),
            "params.smooth_iterations",
            "integer",
        ),
        (dict(shape_amount=0.5), "shape_amount", "needs a shape"),
        (dict(shape_detail=True), "shape_detail", "needs a shape"),
        (dict(alpha="sorted"), "alpha", "valid: opaque, naive, front, layered"),
        (dict(samples=3), "samples", "expected one of 1, 2, 4, 8, 16, got 3"),
        (dict(samples=True), "samples", "got True"),
        (dict(background=(1, 1)), "background", r"\[r, g, b\] or \[r, g, b, a\] in \[0, 1\]"),
        (dict(blend="yes"), "blend", "true or false"),
        (dict(outline={"widht": 2}), "outline.widht", "did you mean 'width'"),
        (dict(outline={"width": 0}), "outline.width", r"in \(0, 16\]"),
        (dict(outline="thick"), "outline", "expected true, false or a table"),
    ],
)
def test_bad_fields_name_the_field(kwargs, field, match):
    with pytest.raises(LookError, match=match) as info:
        Look(**kwargs)
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ")


def test_look_is_keyword_only_and_built_from_the_table():
    import dataclasses

    assert [f.name for f in dataclasses.fields(Look)] == [f.name for f in LOOK_FIELDS]
    with pytest.raises(TypeError):
        Look("lambert")  # keyword-only, like the rest of the API
    defaults = Look()
    for f in LOOK_FIELDS:
        if f.kind in ("choice", "bool", "color"):
            assert getattr(defaults, f.name) == f.check(f.default), f.name
    for f in LOOK_FIELDS:  # every field has a doc and is settable from the command line
        assert f.doc and f.option.startswith("--"), f.name


def test_data_form_round_trips_and_uses_none_and_auto():
    look = Look(
        x_source="half_lambert",
        detail_source="depth",
        params={"z_min": 2.0, "r": 3.0},
        shape="ellipsoid",
        shape_amount=0.25,
        blend=True,
        alpha="front",
        outline=Outline(width=2.0, color=(0.1, 0.2, 0.3)),
        background=(0.2, 0.3, 0.4),
        samples=8,
    )
    data = look.to_data()
    assert data["background"] == [0.2, 0.3, 0.4, 1.0]
    assert data["outline"]["color"] == [0.1, 0.2, 0.3]
    assert Look.from_data(data) == look
    plain = Look().to_data()
    assert plain["shape"] == "none" and "outline" not in plain
    assert Look.from_data(plain) == Look()
    auto = Look.from_data({"detail_source": "depth", "params": {"z_min": "auto", "r": 2.0}})
    assert auto.params == {"r": 2.0}  # "auto" = the automatic value
    assert Look.from_data({"outline": True}).outline == Outline()
    assert Look.from_data({"outline": False}).outline is None
    with pytest.raises(LookError, match="did you mean 'detail_source'"):
        Look.from_data({"detial": "depth"})


def test_defines_and_uniforms_come_from_the_source_tables():
    for src in (*X_SOURCE_TABLE, *DETAIL_SOURCE_TABLE):
        assert BY_DEFINE[src.define] is src
    look = Look(
        x_source="lambert_sum",
        detail_source="highlight",
        params={"highlight_model": "blinn"},
        shape="sphere",
        shape_detail=True,
        per_vertex=True,
        blend=True,
    )
    d = look_defines(look, animated=True)
    assert {
        "X_SOURCE_LAMBERT_SUM",
        "D_SOURCE_HIGHLIGHT",
        "HIGHLIGHT_BLINN",
        "SHAPE_SPHERE",
        "XT_KEY_LIGHT",
        "XT_LIGHT_LIST",
        "SHAPE_FROM_DETAIL",
        "PER_VERTEX",
        "USE_BLEND",
        "ANIMATED",
        "MAX_LIGHTS",
    } == set(d)
    spec = xtoon_uniforms(frozenset((k, v) for k, v in {**d, "PASS_COLOR": None}.items()))
    for src in look.sources:
        assert src.uniforms <= spec.required
    assert FIELD["blend"].define == "USE_BLEND"


def test_help_text_lists_each_fields_range_and_default():
    assert "one of opaque, naive, front, layered; default opaque" in FIELD["alpha"].describe()
    assert "automatic: 1 with a shape, else 0" in FIELD["shape_amount"].describe()
    assert "x_source" in Look.__doc__ and "samples" in Look.__doc__


def test_the_signature_shows_each_fields_type_from_the_table():
    import inspect
    import typing

    from tonekit.renderer.look import OUTLINE_FIELDS

    for cls, fields in ((Look, LOOK_FIELDS), (Outline, OUTLINE_FIELDS)):
        sig = inspect.signature(cls)
        assert list(sig.parameters) == [f.name for f in fields]
        for f in fields:
            param = sig.parameters[f.name]
            assert param.kind is inspect.Parameter.KEYWORD_ONLY
            assert param.annotation is not object, f.name
            if f.kind not in ("free", "table"):  # the table's own type for the value fields
                assert param.annotation == f.annotation, f.name
    sig = inspect.signature(Look)
    assert typing.get_args(sig.parameters["alpha"].annotation) == (
        "opaque",
        "naive",
        "front",
        "layered",
    )
    assert sig.parameters["shape_amount"].annotation == float | None
    assert sig.parameters["blend"].annotation is bool
    assert "x_source: Literal['lambert'" in str(sig)
