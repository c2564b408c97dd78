"""The look of a render, described once: the Look table.

:data:`LOOK_FIELDS` (and :data:`OUTLINE_FIELDS` for the outline's own fields) is the
one description of every Look field: name, kind, default, range or choices, one-line
doc, the CLI option that sets it and the GLSL define or uniform it drives. From it
come :class:`Look` and :class:`Outline` themselves (their fields, defaults, validation
and docstrings), their data form (:meth:`Look.to_data` / :meth:`Look.from_data`, the
``[look]`` table of a preset and the JSON of an export), the render CLI's options and
their ``--help`` (``tonekit.cli._look_options``), and the program's define set
(:func:`look_defines`). The sources a field chooses from (x, D, shape) are the tables
of :mod:`tonekit.renderer.sources`.

:func:`resolve_params` fills the automatic parameters (depth range, focus distance)
from the camera and the model bounds at render time.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from tonekit.core.params import TABLE_KINDS, Param, check_table, data_form

from ._validate import LookError, unknown
from .sources import (
    DETAIL_SOURCE,
    DETAIL_SOURCE_TABLE,
    SHAPE,
    SHAPE_TABLE,
    X_SOURCE,
    X_SOURCE_TABLE,
    Source,
)

ALPHA_MODES = ("opaque", "naive", "front", "layered")
PATTERN_SPACES = ("tone", "uv", "object", "screen")
SAMPLE_COUNTS = (1, 2, 4, 8, 16)


@dataclass(frozen=True)
class Field(Param):
    """One field of the Look (or of its Outline): tonekit's parameter descriptor
    (:class:`tonekit.core.params.Param`: kind, default, range or choices, doc; its check,
    description and JSON form) plus what the field drives.

    kinds: ``choice`` (``None`` among the choices is written ``"none"`` in data),
    ``bool``, ``float`` (a default ``None`` is automatic, see ``auto``), ``color`` (RGB;
    with ``alpha``, RGBA), ``free`` (``params``: the detail source's and the shape's
    parameters, checked by the Look against :mod:`tonekit.renderer.sources`), ``table``
    (``outline``: an :class:`Outline`, from :data:`OUTLINE_FIELDS`). ``option`` is the CLI
    flag; ``define``/``uniform`` what the field drives in the GLSL (``drives`` says it in
    words when it is more than one).
    """

    option: str = ""
    define: str = ""
    uniform: str = ""
    drives: str = ""

    def check(self, value, *, where: str | None = None, error=LookError):
        """The validated, normalised value (tuples for colours); :class:`LookError` else."""
        return Param.check(self, value, where=where, error=error)

    @property
    def drives_text(self) -> str:
        return self.drives or self.define or self.uniform


def _names(table: tuple[Source, ...]) -> tuple[str, ...]:
    return tuple(s.name for s in table)


#: The outline's fields (``Look.outline``), drawn from AOV discontinuities.
OUTLINE_FIELDS: tuple[Field, ...] = (
    Field(
        "width",
        "float",
        1.0,
        "line width in pixels",
        low=0.0,
        low_open=True,
        high=16.0,
        option="--outline-width",
        uniform="u_outline_r2",
    ),
    Field(
        "color",
        "color",
        (0.0, 0.0, 0.0),
        "line colour (sRGB)",
        option="--outline-color",
        uniform="u_outline_color",
    ),
    Field(
        "depth_threshold",
        "float",
        0.05,
        "relative depth jump |dz| / z that makes an edge",
        low=0.0,
        low_open=True,
        option="--outline-depth-threshold",
        uniform="u_depth_threshold",
    ),
    Field(
        "normal_threshold",
        "float",
        40.0,
        "angle in degrees between neighbouring normals that makes a crease",
        low=0.0,
        low_open=True,
        high=180.0,
        option="--outline-normal-threshold",
        uniform="u_normal_cos",
    ),
)

OUTLINE_FIELD = {f.name: f for f in OUTLINE_FIELDS}

#: Every field of the Look, in order.
LOOK_FIELDS: tuple[Field, ...] = (
    Field(
        "x_source",
        "choice",
        "lambert",
        "tone axis x",
        choices=_names(X_SOURCE_TABLE),
        option="--x",
        drives="X_SOURCE_<NAME>",
    ),
    Field(
        "detail_source",
        "choice",
        "constant",
        "detail axis D (attribute map)",
        choices=_names(DETAIL_SOURCE_TABLE),
        option="--detail",
        drives="D_SOURCE_<NAME>",
    ),
    Field(
        "params",
        "free",
        {},
        "parameters of the detail source (and of shape 'smooth')",
        option="--param",
        drives="the detail source's uniforms",
    ),
    Field(
        "shape",
        "choice",
        None,
        "shape abstraction of the normals",
        choices=(None, *_names(SHAPE_TABLE)),
        option="--shape",
        drives="SHAPE_<NAME>",
    ),
    Field(
        "shape_amount",
        "float",
        None,
        "shape abstraction amount s",
        low=0.0,
        high=1.0,
        auto="1 with a shape, else 0",
        option="--shape-amount",
        uniform="u_shape_amount",
    ),
    Field(
        "shape_detail",
        "bool",
        False,
        "drive the shape amount by the detail: s (1 - D)",
        option="--shape-detail",
        define="SHAPE_FROM_DETAIL",
    ),
    Field(
        "per_vertex",
        "bool",
        False,
        "evaluate x and D per vertex (the paper's shader)",
        option="--per-vertex",
        define="PER_VERTEX",
    ),
    Field(
        "blend",
        "bool",
        False,
        "multiply the tone colour with the model's (linear light)",
        option="--blend",
        define="USE_BLEND",
    ),
    Field(
        "alpha",
        "choice",
        "opaque",
        "transparency mode",
        choices=ALPHA_MODES,
        option="--alpha",
        drives="USE_ALPHA and the render passes",
    ),
    Field(
        "pattern_space",
        "choice",
        "tone",
        "where the tone texture is sampled: tone = X-Toon's (x, D) lookup; uv, object "
        "(triplanar) or screen = a tonal art map of marks at the surface's own coordinate",
        choices=PATTERN_SPACES,
        option="--pattern-space",
        define="PATTERN_<NAME>",
    ),
    Field(
        "pattern_scale",
        "float",
        None,
        "mark size: art-map texels per uv unit, per object unit, or per pixel (screen)",
        low=0.0,
        low_open=True,
        option="--pattern-scale",
        uniform="u_pattern_scale",
        auto="uv: one tile per uv unit; object: a texel a pixel at the model's centre; "
        "screen: a texel a pixel",
    ),
    Field(
        "outline",
        "table",
        None,
        "silhouette and crease lines (absent = none)",
        keys=OUTLINE_FIELD,
        option="--outline",
        drives="USE_OUTLINE",
    ),
    Field(
        "background",
        "color",
        (1.0, 1.0, 1.0, 1.0),
        "background RGBA, sRGB, straight alpha (alpha 0 = transparent)",
        alpha=True,
        option="--background",
        drives="the clear colour",
    ),
    Field(
        "samples",
        "choice",
        4,
        "MSAA samples of the colour image (1 = off)",
        choices=SAMPLE_COUNTS,
        option="--samples",
        drives="the colour target",
    ),
)

FIELD = {f.name: f for f in LOOK_FIELDS}
#: The names users write, from the tables.
X_SOURCES = FIELD["x_source"].choices
DETAIL_SOURCES = FIELD["detail_source"].choices
SHAPES = FIELD["shape"].choices


def _data(value):
    """A field value in data form (TOML/JSON): tuples as lists, None as "none"."""
    return "none" if value is None else data_form(value)


def _docstring(title: str, fields: tuple[Field, ...], tail: str = "") -> str:
    lines = [title, "", "Parameters (keyword-only; the Look table)", "----------"]
    for f in fields:
        lines.append(f"{f.name} : {f.describe()}")
    return "\n".join(lines) + tail


def _dataclass(name: str, fields: tuple[Field, ...], annotations: Mapping, namespace: dict):
    """A frozen, keyword-only dataclass whose fields, types and defaults are the table's:
    ``inspect.signature`` (and so ``help()`` and editors) shows each field's type."""
    spec = []
    for f in fields:
        default = (
            dataclasses.field(default_factory=dict)
            if f.kind == "free"
            else dataclasses.field(default=f.default)
        )
        spec.append((f.name, annotations.get(f.name, f.annotation), default))
    return dataclasses.make_dataclass(
        name, spec, frozen=True, kw_only=True, namespace={"__module__": __name__, **namespace}
    )


# ------------------------------------------------------------------------- Outline
def _outline_post_init(self) -> None:
    for f in OUTLINE_FIELDS:
        object.__setattr__(self, f.name, f.check(getattr(self, f.name), where=f"outline.{f.name}"))


Outline = _dataclass(
    "Outline",
    OUTLINE_FIELDS,
    {},
    {
        "__post_init__": _outline_post_init,
        "__doc__": _docstring(
            "Silhouette + crease lines drawn from AOV discontinuities.", OUTLINE_FIELDS
        ),
    },
)


def _outline_from(value, where: str = "outline"):
    """None/False (no outline), True (the default one), an Outline, or a table of its fields."""
    if value is None or value is False:
        return None
    if value is True:
        return Outline()
    if isinstance(value, Outline):
        return value
    if isinstance(value, Mapping):
        for key in value:
            if key not in OUTLINE_FIELD:
                raise LookError(f"{where}.{key}", unknown("key", key, OUTLINE_FIELD))
        return Outline(**value)
    raise LookError(where, f"expected true, false or a table of outline fields, got {value!r}")


# ---------------------------------------------------------------------------- Look
def _look_post_init(self) -> None:
    s = object.__setattr__
    for f in LOOK_FIELDS:
        if f.kind not in TABLE_KINDS:
            s(self, f.name, f.check(getattr(self, f.name)))
    s(self, "outline", _outline_from(self.outline))
    for rule in FIELD_RULES:
        rule.check(self)
    if self.shape_amount is None:
        s(self, "shape_amount", 1.0 if self.shape else 0.0)
    s(self, "params", _check_params(self))


@dataclass(frozen=True)
class FieldRule:
    """A Look field that means something only with another field's value: ``field`` may
    differ from its ``idle`` values only while ``needs`` is one of ``values``. The Look
    checks the rules (:class:`LookError` with ``reason``) and the studio's form reads them
    from ``GET /api/look/fields`` to hide the field (a hidden field takes its default)."""

    field: str
    needs: str
    values: tuple
    idle: tuple
    reason: str

    def applies(self, look) -> bool:
        return getattr(look, self.needs) in self.values

    def check(self, look) -> None:
        value = getattr(look, self.field)
        if not self.applies(look) and value not in self.idle:
            shown = "" if isinstance(value, bool) else f"{_data(value)} "
            raise LookError(self.field, shown + self.reason)

    def to_json(self) -> dict:
        return {
            "field": self.field,
            "needs": self.needs,
            "values": [_data(v) for v in self.values],
            "idle": [data_form(v) for v in self.idle],
            "reason": self.reason,
        }


_WITH_SHAPE = tuple(v for v in SHAPES if v is not None)
_PATTERNS = tuple(v for v in PATTERN_SPACES if v != "tone")
#: The cross-field rules of the Look, as data (see :class:`FieldRule`).
FIELD_RULES: tuple[FieldRule, ...] = (
    FieldRule(
        "shape_amount",
        "shape",
        _WITH_SHAPE,
        (None, 0.0),
        f"needs a shape ({', '.join(_WITH_SHAPE)})",
    ),
    FieldRule(
        "shape_detail", "shape", _WITH_SHAPE, (False,), f"needs a shape ({', '.join(_WITH_SHAPE)})"
    ),
    FieldRule(
        "pattern_scale",
        "pattern_space",
        _PATTERNS,
        (None,),
        f"sets the mark size of a pattern space ({', '.join(_PATTERNS)}), not of the tone "
        "space's (x, D) lookup",
    ),
)


def _check_params(look) -> dict[str, object]:
    if not isinstance(look.params, Mapping):
        raise LookError("params", f"expected a mapping, got {type(look.params).__name__}")
    sources = look.sources
    owner = f"for detail_source {look.detail_source!r}" + (
        f" with shape {look.shape!r}" if look.shape else ""
    )
    checked = check_table(
        {p.name: p for src in sources for p in src.params},
        look.params,
        prefix="params.",
        what="parameter",
        owner=owner,
        error=LookError,
        fill=False,
    )
    out = {k: v for k, v in checked.items() if v is not None}  # None: automatic
    for src in sources:
        if src.check is not None:
            src.check(out)
    return out


def _replace(self, **changes):
    """A copy with some fields changed (validated again)."""
    return dataclasses.replace(self, **changes)


def _sources(self) -> tuple[Source, ...]:
    """The tables entries this look uses: its x source, its detail source, its shape."""
    out = (X_SOURCE[self.x_source], DETAIL_SOURCE[self.detail_source])
    return out + ((SHAPE[self.shape],) if self.shape else ())


def _accepted_params(self) -> dict[str, object]:
    """Parameter names this look accepts, with their defaults (None = automatic)."""
    out: dict[str, object] = {}
    for src in self.sources:
        out.update(src.defaults())
    return out


def _to_data(self) -> dict:
    """The look as plain data (a preset's ``[look]`` table, JSON): defaults included,
    automatic values omitted (TOML has no null), ``shape = "none"`` for no shape."""
    out: dict = {}
    for f in LOOK_FIELDS:
        value = getattr(self, f.name)
        if f.kind == "free":
            out[f.name] = dict(value)
        elif f.kind == "float" and value is None:
            continue  # automatic: TOML has no null
        elif f.kind == "table":
            if value is not None:
                out[f.name] = {g.name: _data(getattr(value, g.name)) for g in OUTLINE_FIELDS}
        else:
            out[f.name] = _data(value)
    return out


def _from_data(cls, data: Mapping, **changes):
    """A Look from plain data (:meth:`to_data`'s form): unknown keys get a suggestion,
    ``"none"`` is no shape, ``"auto"`` an automatic parameter; ``changes`` win."""
    if not isinstance(data, Mapping):
        raise LookError("look", f"expected a table, got {data!r}")
    for key in data:
        if key not in FIELD:
            raise LookError(key, unknown("key", key, FIELD))
    return cls(**{**data, **changes})  # the fields read the data form ("none", "auto", lists)


Look = _dataclass(
    "Look",
    LOOK_FIELDS,
    {
        "params": Mapping[str, float | int | str],
        "outline": Outline | Mapping[str, Any] | bool | None,
    },
    {
        "__post_init__": _look_post_init,
        "__doc__": _docstring(
            "Everything about how a model is shaded: tone and detail sources, their\n"
            "parameters, shape abstraction, blending, transparency, outline, background.",
            LOOK_FIELDS,
            "\n\nExamples\n--------\n"
            '>>> Look(detail_source="depth", params={"z_min": 1.0, "r": 3.0}).params["r"]\n'
            "3.0\n"
            '>>> Look.from_data({"alpha": "front", "shape": "none"}).alpha\n'
            "'front'\n",
        ),
        "replace": _replace,
        "sources": property(_sources),
        "accepted_params": property(_accepted_params),
        "to_data": _to_data,
        "from_data": classmethod(_from_data),
    },
)


#: Uniform -> the define that declares it in ``lights.glsl``: the GLSL asks for a light
#: feature, the source tables say which sources use it.
LIGHT_FEATURES = {
    "u_key_light": "XT_KEY_LIGHT",
    "u_ld_sum": "XT_LIGHT_DIRECTION",
    "u_lights": "XT_LIGHT_LIST",
}


def look_defines(look, *, animated: bool) -> dict[str, object]:
    """The define set of a look (without the pass): its sources' and its flags' defines."""
    d: dict[str, object] = {}
    for src in look.sources:
        d.update(src.defines(look.params))
        d.update({LIGHT_FEATURES[u]: None for u in src.uniforms if u in LIGHT_FEATURES})
    for f in LOOK_FIELDS:
        value = getattr(look, f.name)
        if f.kind == "bool" and f.define and value:
            d[f.define] = None
        elif f.kind == "choice" and "<NAME>" in f.define and value != f.default:
            d[f.define.replace("<NAME>", str(value).upper())] = None  # the default: no define
    if animated:
        d["ANIMATED"] = None
    return d


def resolve_params(look, *, camera, bounds: np.ndarray) -> dict[str, float | str]:
    """Every parameter of ``look`` with its value for this camera and model.

    Automatic values (see each :class:`~tonekit.renderer.sources.Param`'s ``auto``): depth
    ``z_min`` / ``z_max`` = nearest / farthest view depth of the bounding-box corners
    (``z_min`` at least the near plane), ``r = z_max / z_min``; focus ``focus`` = distance
    from the eye to the bounds centre, ``z_min = focus / 20``.
    """
    p = look.accepted_params
    p.update(look.params)
    for src in look.sources:
        if src.resolve is not None:
            src.resolve(p, camera, bounds)
    return p
