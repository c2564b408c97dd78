"""The schema of a preset file (every table, key, type, range and default).

The look's choices come from the renderer's own lists so that a preset can
never name a source the renderer does not have.
"""

from __future__ import annotations

from renderer.look import ALPHA_MODES, DETAIL_SOURCES, SAMPLE_COUNTS, SHAPES, X_SOURCES
from tonekit.schema import REQUIRED, Key

_PRESET = {
    "summary": Key("str", REQUIRED, "one line: what the effect looks like"),
    "figure": Key("str", "", "paper figure(s) the preset reproduces, e.g. '12' or '16, 17'"),
    "description": Key("str", "", "longer description: how the effect is made"),
    "model": Key("str", "builtin:spot", "model the preset is meant for (render default)"),
}

_TEXTURE = {
    "generator": Key("str", None, "registered generator name (tonekit texture list)"),
    "file": Key("str", None, "image file, relative to the preset file"),
    "detail_at": Key(
        "choice", "top", "where the file keeps full detail", choices=("top", "bottom")
    ),
    "shape": Key("shape", (64, 256), "[height, width] of a generated texture"),
    "seed": Key("int", 0, "random seed of the generator", low=0),
    "frames": Key("int", 0, "frames of an animated generator; 0 = static", low=0, high=1024),
    "params": Key("free", {}, "generator parameters, validated by the generator registry"),
}

_OUTLINE = {
    "width": Key("float", 1.0, "line width in pixels", low=0.0, low_open=True, high=16.0),
    "color": Key("color3", (0.0, 0.0, 0.0), "line colour (sRGB)"),
    "depth_threshold": Key(
        "float", 0.05, "relative depth jump that makes an edge", low=0.0, low_open=True
    ),
    "normal_threshold": Key(
        "float", 40.0, "crease angle in degrees", low=0.0, low_open=True, high=180.0
    ),
}

#: Look parameters (``[look.params]``): the renderer decides which apply to which
#: detail source; these are the types and ranges. "auto" = the renderer's automatic value.
LOOK_PARAMS = {
    "c": Key("float", None, "constant detail", low=0.0, high=1.0),
    "z_min": Key("float_or_auto", None, "depth at full detail", low=0.0, low_open=True),
    "z_max": Key("float_or_auto", None, "depth at the coarsest detail", low=0.0, low_open=True),
    "r": Key(
        "float",
        None,
        "depth/focus: z_max / z_min (> 1); orientation, light_direction: exponent",
        low=0.0,
        low_open=True,
    ),
    "focus": Key("float_or_auto", None, "focus distance z_c", low=0.0, low_open=True),
    "s": Key("float", None, "highlight shininess", low=0.0, low_open=True),
    "highlight_model": Key("choice", None, "highlight formula", choices=("phong", "blinn")),
    "smooth_iterations": Key("int", None, "smoothing passes (shape = smooth)", low=0, high=1000),
}

_LOOK = {
    "x_source": Key("choice", "lambert", "tone axis x", choices=X_SOURCES),
    "detail_source": Key(
        "choice", "constant", "detail axis D (attribute map)", choices=DETAIL_SOURCES
    ),
    "params": Key("free", {}, "parameters of the detail source"),
    "shape": Key(
        "choice", "none", "shape abstraction", choices=("none", *(s for s in SHAPES if s))
    ),
    "shape_amount": Key("float", None, "shape abstraction amount s", low=0.0, high=1.0),
    "shape_detail": Key("bool", False, "drive the shape amount by D"),
    "per_vertex": Key("bool", False, "evaluate per vertex (the paper's shader)"),
    "blend": Key("bool", False, "multiply the tone colour with the model colour"),
    "alpha": Key("choice", "opaque", "alpha mode", choices=ALPHA_MODES),
    "outline": Key("table", None, "outline lines; absent = none", keys=_OUTLINE),
    "background": Key("color4", (1.0, 1.0, 1.0, 1.0), "background RGBA (sRGB)"),
    "samples": Key("int", 4, "MSAA samples", low=1, high=max(SAMPLE_COUNTS)),
}

LIGHT_SPACES = ("world", "camera", "model", "view")

_LIGHT = {
    "kind": Key("choice", "directional", "light type", choices=("directional", "point")),
    "direction": Key("vec3", None, "directional: direction toward the light"),
    "position": Key("vec3", None, "point: position of the light"),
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
    "axis": Key("vec3", (0.0, 1.0, 0.0), "rotation axis (in the lights' space)"),
    "degrees": Key("float", 360.0, "rotation over the whole animation", low=-3600.0, high=3600.0),
    "start": Key("float", 0.0, "rotation at frame 0 in degrees", low=-360.0, high=360.0),
}

_ANIMATION = {
    "frames": Key("int", 1, "frames rendered", low=1, high=1024),
    "fps": Key(
        "float", 12.0, "frames per second of the output", low=0.0, low_open=True, high=240.0
    ),
    "time": Key(
        "pair",
        None,
        "tone-texture time [first, end): frame k samples "
        "first + (end - first) * k / frames; default [0, texture frames]",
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
    "look": Key("table", {}, "how the model is shaded", keys=_LOOK),
    "lights": Key("tables", None, "lights, key light first", keys=_LIGHT),
    "animation": Key("table", {}, "frames, time range, light motion", keys=_ANIMATION),
}

#: Used when a preset has no [[lights]]: one key light from the upper left, in front.
DEFAULT_LIGHTS = (
    {
        "kind": "directional",
        "direction": (-0.5, 0.6, 0.8),
        "position": None,
        "space": "camera",
        "intensity": 1.0,
    },
)
