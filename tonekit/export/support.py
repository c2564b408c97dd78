"""What each export target can express, checked field by field against the Look table.

A Look field that only selects a define or sets a uniform (``Field.define``, a
``<NAME>`` define pattern, ``Field.uniform``, or the detail parameters) is carried by the
exported shader itself, so the GLSL-based targets export it with no code of their own.
A field that changes the render passes (transparency, outline, sampling...) means work
for each target: a target lists the ones it handles and the values it can reproduce, and
any other non-default value is refused, by name, with the reason.

A scene (:func:`check_content`) is checked look by look, each named by its key in the scene
file (``objects[1].look.alpha``); what a frame has once (background, samples, outline) is
checked as ``render.*``, and a light that casts shadows as ``lights[i].shadows`` where the
target refuses ``shadows``.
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
    the pattern spaces; the key ``shadows`` (with the values ``(True,)``) refuses a scene's
    lights that cast shadows.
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


#: What a scene's frame has once, whatever its objects' looks say (``[render]``).
FRAME_FIELDS = ("background", "samples", "outline")


def check_look(look, target_name: str, *, prefix: str = "look", fields=None) -> None:
    """Raise :class:`ExportError` for the first Look field ``target_name`` cannot express.

    ``prefix``: where the look is written (the error's key is ``<prefix>.<field>``);
    ``fields``: the names of the fields to check (default every field)."""
    target = TARGETS[target_name]
    for f in LOOK_FIELDS:
        if fields is not None and f.name not in fields:
            continue
        value = getattr(look, f.name)
        key = f"{prefix}.{f.name}"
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


def check_content(content, target_name: str) -> None:
    """Raise :class:`ExportError` for the first thing of an export
    (:class:`tonekit.export.content.Content`) ``target_name`` cannot express: the look of a
    one-look export; a scene's looks (each by its key), its frame and its shadows."""
    if content.kind == "look":
        check_look(content.parts[0].look, target_name)
        return
    refused = TARGETS[target_name].refuse.get("shadows")
    if refused is not None:
        for i, light in enumerate(content.lights):
            if light.shadows:
                raise ExportError(
                    f"lights[{i}].shadows",
                    f"true cannot be exported to {target_name}: {refused[1]}",
                )
    check_look(content.frame, target_name, prefix="render", fields=FRAME_FIELDS)
    own = tuple(f.name for f in LOOK_FIELDS if f.name not in FRAME_FIELDS)
    for part in content.parts:
        check_look(part.look, target_name, prefix=part.key, fields=own)


def _show(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, (bool, int, float, tuple)):
        return str(value)
    return f"a {type(value).__name__.lower()}"  # an Outline: its fields do not matter here
