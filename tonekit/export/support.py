"""What each export target can express, checked field by field against the Look table.

A Look field that only selects a define or sets a uniform (``Field.define``, a
``<NAME>`` define pattern, ``Field.uniform``, or the detail parameters) is carried by the
exported shader itself, so the GLSL-based targets export it with no code of their own.
A field that changes the render passes (transparency, outline, sampling...) means work
for each target: a target lists the ones it handles and the values it can reproduce, and
any other non-default value is refused, by name, with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tonekit.errors import TonekitError
from tonekit.renderer.look import FIELD, LOOK_FIELDS


class ExportError(TonekitError):
    """A look (or scene) that a target cannot express; names the field and the target."""

    def __init__(self, key: str, reason: str):
        super().__init__(f"{key}: {reason}")
        self.key, self.reason = key, reason


def shader_field(f) -> bool:
    """Whether the exported shader carries field ``f`` by itself (a define or a uniform)."""
    return bool(f.define or f.uniform or "<NAME>" in f.drives or f.name == "params")


@dataclass(frozen=True)
class Target:
    """An export target's reach.

    ``shader_fields``: the target runs the exported GLSL, so every :func:`shader_field`
    is expressed. ``handles``: field -> the values it reproduces (``None``: any value).
    ``refuse``: field -> (values, reason) refused although the field is handled, e.g.
    the pattern spaces.
    """

    name: str
    shader_fields: bool
    handles: dict = field(default_factory=dict)
    refuse: dict = field(default_factory=dict)


#: The GLSL-based targets: the exported program, plus the passes the page (three.js) or
#: the README (plain GLSL) sets up: depth pre-pass for 'front', MSAA, the background.
_SHADER_PASSES = {
    "alpha": ("opaque", "naive", "front", "layered"),
    "background": None,
    "samples": None,
    "outline": None,  # the AOV pass and the output pass's line search
}
TARGETS: dict[str, Target] = {
    "threejs": Target("threejs", True, _SHADER_PASSES),
    "glsl": Target("glsl", True, _SHADER_PASSES),
}


def register(target: Target) -> None:
    """Add a target (the Blender target registers its node-based reach this way)."""
    TARGETS[target.name] = target


def check_look(look, target_name: str) -> None:
    """Raise :class:`ExportError` for the first Look field ``target_name`` cannot express."""
    target = TARGETS[target_name]
    for f in LOOK_FIELDS:
        value = getattr(look, f.name)
        key = f"look.{f.name}"
        if f.name in target.refuse:
            values, reason = target.refuse[f.name]
            if (values == "any" and value is not None) or (values != "any" and value in values):
                raise ExportError(
                    key, f"{_show(value)} cannot be exported to {target.name}: {reason}"
                )
        if target.shader_fields and shader_field(f):
            continue
        if f.name in target.handles:
            values = target.handles[f.name]
            if values is None or value in values:
                continue
            raise ExportError(
                key,
                f"{_show(value)} cannot be exported to {target.name} (it reproduces "
                f"{', '.join(map(_show, values))})",
            )
        if value != FIELD[f.name].default and not (f.name == "params" and not value):
            raise ExportError(
                key,
                f"{_show(value)} cannot be exported to {target.name}: the target does not "
                "express this field (only its default)",
            )


def _show(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, (bool, int, float, tuple)):
        return str(value)
    return f"a {type(value).__name__.lower()}"  # an Outline: its fields do not matter here
