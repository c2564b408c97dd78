"""Command-line options built from the Look table (``tonekit.renderer.look.LOOK_FIELDS``).

One option per Look field (and per outline field), with its type, choices and help
from the table; a number or a colour is parsed and checked by the field's own
descriptor. Every option defaults to "not given", so that the options are overrides of
a preset: :class:`LookOptions` holds the ones given, and :func:`look_changes` turns them
into preset overrides. A new Look field becomes an option of ``tonekit render`` (and of
every command that takes a look) without code here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import click

from tonekit.renderer.look import FIELD, LOOK_FIELDS, OUTLINE_FIELD, OUTLINE_FIELDS, Field
from tonekit.renderer.sources import DETAIL_SOURCE_TABLE, SHAPE_TABLE

from ._names import Choice
from ._options import Assignment, DescriptorType, split_assignment


def _dest(f: Field, prefix: str = "look") -> str:
    return f"{prefix}__{f.name}"


def _params_help() -> str:
    per = [
        f"{s.name}: {', '.join(p.name for p in s.params)}"
        for s in (*DETAIL_SOURCE_TABLE, *SHAPE_TABLE)
        if s.params
    ]
    return "Detail-source parameter KEY=VALUE (a number, 'auto', or a name); repeatable. " + (
        "; ".join(per)
    )


def _option(f: Field, dest: str):
    help_ = f.describe() + ". Default: the preset's."
    if f.kind == "choice":
        return click.option(f.option, dest, type=Choice(f.choice_names), default=None, help=help_)
    if f.kind in ("bool", "table"):  # table: the outline, on or off
        flag = f.option[2:]
        return click.option(f"{f.option}/--no-{flag}", dest, default=None, help=help_)
    if f.kind in ("float", "color"):  # parsed and checked by the field's own descriptor
        meta = {"float": "FLOAT", "color": "R,G,B" + ("[,A]" if f.alpha else "")}[f.kind]
        kind = DescriptorType(f, auto="auto")  # "auto": the data form of an automatic value
        return click.option(f.option, dest, type=kind, default=None, metavar=meta, help=help_)
    if f.kind == "free":  # the detail source's parameters
        kind = Assignment(keys=lambda: _PARAM_NAMES, what="parameter")
        return click.option(f.option, dest, multiple=True, type=kind, help=_params_help())
    raise AssertionError(f.kind)


def look_options(func):
    """Decorator: one click option per Look field and per outline field."""
    fields = [(f, _dest(f)) for f in LOOK_FIELDS] + [
        (f, _dest(f, "outline")) for f in OUTLINE_FIELDS
    ]
    for f, dest in reversed(fields):
        func = _option(f, dest)(func)
    return func


@dataclass(frozen=True)
class LookOptions:
    """The look options given on the command line (every other field keeps the preset's).

    ``fields``: Look field name -> the value as click parsed it (``--alpha naive`` ->
    ``{"alpha": "naive"}``); ``params``: the ``--param KEY=VALUE`` texts; ``outline``:
    ``--outline`` (True), ``--no-outline`` (False) or neither (None); ``outline_fields``:
    outline field name -> value (``--outline-width 2`` -> ``{"width": 2.0}``).
    """

    fields: Mapping[str, Any] = field(default_factory=dict)
    params: tuple[str, ...] = ()
    outline: bool | None = None
    outline_fields: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "fields", MappingProxyType(dict(self.fields)))
        object.__setattr__(self, "outline_fields", MappingProxyType(dict(self.outline_fields)))

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> LookOptions:
        """The look options of a command's parsed ``params`` (see :func:`look_options`)."""
        fields, texts, outline = {}, (), None
        for f in LOOK_FIELDS:
            raw = params[_dest(f)]
            if f.kind == "free":  # --param KEY=VALUE: the detail source's parameters
                texts = tuple(raw or ())
            elif f.kind == "table":  # --outline/--no-outline
                outline = raw
            elif raw is not None:
                fields[f.name] = raw
        sub = {
            f.name: raw for f in OUTLINE_FIELDS if (raw := params[_dest(f, "outline")]) is not None
        }
        return cls(fields=fields, params=texts, outline=outline, outline_fields=sub)


def _value(f: Field, raw):
    """A given option's value in the Look's data form."""
    if f.kind == "choice":
        if raw == "none" and None in f.choices:
            return "none"
        return next(c for c in f.choices if str(c) == raw)
    if f.kind == "color":
        return list(raw)
    return raw


def _param_value(text: str):
    value = text.strip()
    try:
        return float(value)
    except ValueError:
        return value  # a name (highlight_model) or "auto"; the Look table checks it


#: The Look field of ``--param KEY=VALUE`` (the detail source's and shape's parameters).
_PARAMS_FIELD = next(f for f in LOOK_FIELDS if f.kind == "free")

#: Parameters that belong to a shape, not to a detail source.
_SHAPE_PARAMS = frozenset(p.name for s in SHAPE_TABLE for p in s.params)


def param_owners(name: str) -> list[str]:
    """The options that pick a source with parameter ``name`` (``['--detail depth', ...]``).

    >>> param_owners("z_min")
    ['--detail depth', '--detail focus']
    """
    tables = (
        (FIELD["detail_source"].option, DETAIL_SOURCE_TABLE),
        (FIELD["shape"].option, SHAPE_TABLE),
    )
    return [
        f"{opt} {s.name}"
        for opt, table in tables
        for s in table
        if any(p.name == name for p in s.params)
    ]


#: Every name ``--param`` takes, whatever the source (in table order, each once): another
#: is refused while click parses (one the chosen source lacks is refused with the look).
_PARAM_NAMES = tuple(
    dict.fromkeys(p.name for s in (*DETAIL_SOURCE_TABLE, *SHAPE_TABLE) for p in s.params)
)


def _restart_params(changes: dict, preset_look) -> dict:
    """``changes`` where ``--detail`` picks another source than the preset's: the preset's
    detail parameters belong to its own source, so the new one starts from its defaults
    (its shape's parameters stay; ``--param`` still sets any)."""
    detail = changes.get("look.detail_source")
    if preset_look is None or detail is None or detail == preset_look.get("detail_source"):
        return changes
    given = {k: v for k, v in changes.items() if k.startswith("look.params.")}
    out = {k: v for k, v in changes.items() if k not in given}
    out["look.params"] = {}
    for key, value in (preset_look.get("params") or {}).items():
        if key in _SHAPE_PARAMS:
            out[f"look.params.{key}"] = value
    out.update(given)
    return out


def look_changes(look: LookOptions, *, preset_outline, preset_look=None) -> tuple[dict, dict]:
    """(preset overrides, {preset key: option}) for the look options that were given.

    ``preset_outline`` is the preset's outline in data form (None when it has none), so
    that ``--outline-width`` changes that outline, and is refused without one.
    ``preset_look`` (the preset's ``[look]`` table): with it, ``--detail`` naming another
    source drops the preset's detail parameters, which belong to its own source.
    """
    changes: dict = {}
    origin: dict = {}
    param_option = _PARAMS_FIELD.option
    for text in look.params:
        key, value = split_assignment(text, param_option)
        changes[f"look.params.{key}"] = _param_value(value)
        origin[f"look.params.{key}"] = param_option
    for name, raw in look.fields.items():
        f = FIELD[name]
        changes[f"look.{name}"] = _value(f, raw)
        origin[f"look.{name}"] = f.option
    sub = {}
    for name, raw in look.outline_fields.items():
        f = OUTLINE_FIELD[name]
        sub[name] = _value(f, raw)
        origin[f"look.outline.{name}"] = f.option
    origin["look.outline"] = "--outline"
    outline_flag = look.outline
    if outline_flag is False:
        if sub:
            names = ", ".join(f"--outline-{k.replace('_', '-')}" for k in sub)
            raise click.UsageError(f"{names}: cannot be combined with --no-outline")
        changes["look.outline"] = False
    elif sub:
        if preset_outline is None and not outline_flag:
            names = ", ".join(f"--outline-{k.replace('_', '-')}" for k in sub)
            raise click.UsageError(
                f"{names}: the preset draws no outline; add --outline to draw one"
            )
        changes["look.outline"] = {}  # replace the outline as a whole: the preset's + these
        for key, value in {**(preset_outline or {}), **sub}.items():
            changes[f"look.outline.{key}"] = value
    elif outline_flag and preset_outline is None:
        changes["look.outline"] = True
    return _restart_params(changes, preset_look), origin
