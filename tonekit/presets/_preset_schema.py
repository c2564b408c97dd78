"""The schema of a preset file (every table, key, type, range and default).

The ``[look]`` table is not restated here: it is the renderer's Look table, checked by
:meth:`tonekit.renderer.Look.from_data`, so that a preset can never name a field, a source or a
range the renderer does not have.
"""

from __future__ import annotations

from tonekit.generators.tam import TAM_DETAIL_ROWS, TAM_LEVELS
from tonekit.renderer.camera import DEFAULT_KEY_LIGHT
from tonekit.schema import REQUIRED, Key, shape_key, vector_key

_PRESET = {
    "summary": Key("str", REQUIRED, "one line: what the effect looks like"),
    "figure": Key("str", "", "paper figure(s) the preset reproduces, e.g. '12' or '16, 17'"),
    "description": Key("str", "", "longer description: how the effect is made"),
    "model": Key(
        "str",
        "builtin:spot",
        "model the preset is meant for (render default): builtin:NAME, or a file relative "
        "to the preset file",
    ),
    "up_axis": Key(
        "choice", "y", "the model file's up axis (z: CAD, STL, Blender)", choices=("y", "z")
    ),
    "crease": Key(
        "float",
        None,
        "crease angle in degrees: normals are split across edges "
        "sharper than this (absent: the model's own normals)",
        low=0.0,
        high=180.0,
    ),
}

_TEXTURE = {
    "generator": Key("str", None, "registered generator name (tonekit texture list)"),
    "file": Key("str", None, "image file, relative to the preset file"),
    "detail_at": Key(
        "choice", "top", "where the file keeps full detail", choices=("top", "bottom")
    ),
    "shape": shape_key((64, 256), "[height, width] of a generated texture"),
    "seed": Key("int", 0, "random seed of the generator", low=0),
    "frames": Key("int", 0, "frames of an animated generator; 0 = static", low=0, high=1024),
    # The TAM's own descriptors (tonekit.generators.tam): their ranges are written there, once.
    "tam_levels": Key.like(
        TAM_LEVELS, doc="tone levels of the tonal art map (a look with a pattern space)"
    ),
    "detail_rows": Key.like(TAM_DETAIL_ROWS, default=4),
    "params": Key("free", {}, "generator parameters, validated by the generator registry"),
}

#: ``[look]`` is the Look table (``tonekit.renderer.look.LOOK_FIELDS``):
#: :meth:`tonekit.renderer.Look.from_data` checks its keys, types and ranges, once, and names a bad
#: key with the closest valid one.
LOOK_DOC = "how the model is shaded: the fields of tonekit.renderer.look.LOOK_FIELDS"

LIGHT_SPACES = ("world", "camera", "model", "view")

#: The keys of one ``[[lights]]`` table.
LIGHT_KEYS = {
    "kind": Key("choice", "directional", "light type", choices=("directional", "point")),
    "direction": vector_key(None, "directional: direction toward the light"),
    "position": vector_key(None, "point: position of the light"),
    "space": Key(
        "choice",
        "world",
        "world; camera (axes x right, y up, z toward the viewer; "
        "a point light relative to the eye); model (point: model centre + position * "
        "bounding radius, world axes); view (point: model centre + position * bounding "
        "radius, camera axes)",
        choices=LIGHT_SPACES,
    ),
    "intensity": Key("float", 1.0, "light weight", low=0.0, high=100.0),
}

_LIGHT_ANIMATION = {
    "which": Key("choice", "key", "lights that move", choices=("key", "all")),
    "axis": vector_key((0.0, 1.0, 0.0), "rotation axis (in the lights' space)"),
    "degrees": Key("float", 360.0, "rotation over the whole animation", low=-3600.0, high=3600.0),
    "start": Key("float", 0.0, "rotation at frame 0 in degrees", low=-360.0, high=360.0),
}

_ANIMATION = {
    "frames": Key("int", 1, "frames rendered", low=1, high=1024),
    "fps": Key(
        "float", 12.0, "frames per second of the output", low=0.0, low_open=True, high=240.0
    ),
    "time": Key(
        "floats",
        None,
        "tone-texture time [first, end): frame k samples "
        "first + (end - first) * k / frames; default [0, texture frames]",
        items=("first", "end"),
        low=0.0,
    ),
    "lights": Key(
        "table", None, "light rotation over the frames; absent = still", keys=_LIGHT_ANIMATION
    ),
}

#: The whole file.
PRESET_SCHEMA = {
    "preset": Key("table", REQUIRED, "name, summary, paper figure", keys=_PRESET),
    "texture": Key("table", REQUIRED, "tone-detail texture recipe", keys=_TEXTURE),
    "look": Key("free", {}, LOOK_DOC),
    "lights": Key("tables", None, "lights, key light first", keys=LIGHT_KEYS),
    "animation": Key("table", {}, "frames, time range, light motion", keys=_ANIMATION),
}

#: Used when a preset has no [[lights]]: the renderer's default key light (upper left, in
#: front), so a preset without lights renders like the renderer without lights.
DEFAULT_LIGHTS = (
    {
        "kind": "directional",
        "direction": DEFAULT_KEY_LIGHT,
        "position": None,
        "space": "camera",
        "intensity": 1.0,
    },
)
