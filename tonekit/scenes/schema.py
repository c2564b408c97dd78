"""The schema of a scene file: every table, key, type, range and default.

Checked by tonekit's one schema engine (:mod:`tonekit.schema`), like presets. What a scene
shares with presets is not restated: a light is a preset's ``[[lights]]`` entry
(:data:`tonekit.presets.LIGHT_KEYS`) plus its shadow keys, ``[animation]`` is a preset's,
the background, samples and outline of ``[render]`` are the Look table's fields, and an
object's ``look`` and ``materials.<name>.look`` tables are checked by the Look table when
they are applied to the object's preset.
"""

from __future__ import annotations

from tonekit.presets import LIGHT_KEYS
from tonekit.presets._preset_schema import PRESET_SCHEMA
from tonekit.renderer.camera import MAX_SHADOW_SOFTNESS
from tonekit.renderer.look import FIELD, OUTLINE_FIELDS
from tonekit.renderer.plan import MAX_SHADOW_MAP, MIN_SHADOW_MAP
from tonekit.schema import REQUIRED, Key, vector_key

_SCENE = {
    "summary": Key("str", "", "one line: what the scene shows"),
    "description": Key("str", "", "longer description"),
}

_CAMERA = {
    "eye": vector_key(None, "camera position (absent: every object framed, seen from 'view')"),
    "target": vector_key(None, "the point looked at (default: the centre of every object)"),
    "up": vector_key((0.0, 1.0, 0.0), "camera up"),
    "fov_y_deg": Key("float", 40.0, "vertical field of view in degrees", low=1.0, high=179.0),
    "near": Key(
        "float", None, "near clip plane (default: holds every object)", low=0.0, low_open=True
    ),
    "far": Key(
        "float", None, "far clip plane (default: holds every object)", low=0.0, low_open=True
    ),
    "view": vector_key(
        None,
        "without eye: frame every object seen from this direction (from the objects toward "
        "the camera; default 0.3, 0.2, 1)",
    ),
}

#: Keys of ``[objects.materials."NAME"]``: the look of one material of the object's model.
MATERIAL_KEYS = {
    "preset": Key("str", None, "its preset (shipped name or file; default: the object's)"),
    "look": Key("free", {}, "overrides of that preset's [look]"),
}

#: Keys of one ``[[objects]]`` table.
OBJECT_KEYS = {
    "name": Key("str", REQUIRED, "unique name (letters, digits, _ . -)"),
    "model": Key(
        "str",
        REQUIRED,
        "model file relative to the scene file (OBJ, PLY, STL, glTF: a glTF scene keeps its "
        "node transforms), or builtin:NAME",
    ),
    "preset": Key(
        "str",
        "default",
        "its look, texture and settings: a shipped preset's name or a preset file relative "
        "to the scene file (the preset's own model is not used)",
    ),
    "translate": vector_key((0.0, 0.0, 0.0), "position in the scene"),
    "rotate_deg": vector_key(
        (0.0, 0.0, 0.0),
        "rotation in degrees, XYZ Euler: about x, then about the (world) y, then z",
    ),
    "scale": Key("float", 1.0, "uniform scale", low=0.0, low_open=True),
    "up_axis": Key(
        "choice", "y", "the model file's up axis (z: CAD, STL, Blender)", choices=("y", "z")
    ),
    "crease": Key(
        "float",
        None,
        "crease angle in degrees: normals split across sharper edges (absent: the model's own)",
        low=0.0,
        high=180.0,
    ),
    "casts_shadows": Key("bool", True, "drawn into the shadow maps"),
    "receives_shadows": Key("bool", True, "its x takes the lights' visibility"),
    "look": Key("free", {}, "overrides of the preset's [look] (tonekit.renderer.look.LOOK_FIELDS)"),
    "materials": Key(
        "free",
        {},
        'looks of the model\'s materials by name: [objects.materials."Body"] preset, look',
    ),
}

#: Keys of one ``[[lights]]`` table: a preset's light, and its shadow.
SCENE_LIGHT_KEYS = {
    **LIGHT_KEYS,
    "shadows": Key("bool", False, "casts shadows (a shadow map; at most 4 lights)"),
    "shadow_softness": Key(
        "float",
        1.0,
        "shadow edge softness: the filter's step in shadow-map texels (0 = hard)",
        low=0.0,
        high=MAX_SHADOW_SOFTNESS,
    ),
}

_OUTLINE = {f.name: Key.like(f) for f in OUTLINE_FIELDS}

_RENDER = {
    "size": Key(
        "ints",
        (512, 512),
        "image [width, height] in pixels",
        items=("width", "height"),
        low=1,
        high=16384,
    ),
    "background": Key.like(FIELD["background"]),
    "samples": Key.like(FIELD["samples"]),
    "time": Key("float", 0.0, "tone-texture time of frame 0 (texture frames)", low=0.0),
    "outline": Key(
        "table", None, "silhouette, crease and object-edge lines (absent = none)", keys=_OUTLINE
    ),
    "shadow_map_size": Key(
        "int",
        None,
        "texels of a shadow map's side (a point light's six faces: tiles of half that)",
        auto="twice the image's larger side, in [256, 4096]",
        low=MIN_SHADOW_MAP,
        high=MAX_SHADOW_MAP,
    ),
}

#: The whole file.
SCENE_SCHEMA = {
    "scene": Key("table", {}, "summary and description", keys=_SCENE),
    "camera": Key("table", None, "the camera (absent: every object framed)", keys=_CAMERA),
    "objects": Key("tables", REQUIRED, "the objects, in drawing order", keys=OBJECT_KEYS),
    "lights": Key(
        "tables",
        None,
        "lights, key light first (absent: the default key light)",
        keys=SCENE_LIGHT_KEYS,
    ),
    "render": Key(
        "table", {}, "image size, background, samples, time, outline, shadows", keys=_RENDER
    ),
    # A preset's [animation]: frames, fps, tone-texture time range, light rotation.
    "animation": Key(
        "table", {}, "frames, fps, time range, light motion", keys=PRESET_SCHEMA["animation"].keys
    ),
}
