"""The files every export holds: ``look.json``, ``scene.json``, the tone texture, the model.

``look.json`` is the contract between tonekit and the target: the look's Look-table data,
its define set, every uniform of the exported program with its value, GLSL type and
meaning (:data:`renderer.uniforms.UNIFORMS`), the tone texture's conventions and the
passes the look needs. ``scene.json`` is the scene it was exported with: size, camera,
lights, time. Both are written from the same values tonekit renders with.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import tonekit
from tonekit.renderer.gpu import srgb_to_linear
from tonekit.renderer.look import look_defines, resolve_params
from tonekit.renderer.programs import define_set
from tonekit.renderer.renderer import color_pass_defines, xtoon_uniforms
from tonekit.renderer.uniforms import (
    OUTPUT_UNIFORMS,
    UNIFORMS,
    composite_defines,
    frame_uniforms,
    outline_uniforms,
)

from .glsl import EXPORT_DEFINES, MESH_PROGRAMS
from .tone import is_animated, tone_entry, tone_shape, write_tone

#: Bumped when a field of look.json or scene.json changes meaning.
FORMAT_VERSION = 1
MODEL_FILE = "model.glb"
#: The exported program's vertex inputs -> the glTF attribute that feeds each.
ATTRIBUTES = {
    "in_position": "POSITION",
    "in_normal": "NORMAL",
    "in_uv": "TEXCOORD_0",
    "in_color": "COLOR_0",
    "in_smooth_normal": "_SMOOTH_NORMAL",
}


def _plain(value):
    """JSON-friendly: arrays and tuples as (nested) lists of floats, ints kept."""
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer, int)) and not isinstance(value, bool):
        return int(value)
    return value


def program_defines(scene) -> dict[str, dict]:
    """The define set of each exported program, as tonekit's renderer draws the look:
    ``look`` (the colour pass), ``aov`` (with an outline) and ``output``."""
    look = scene.settings.look
    base = look_defines(look, animated=is_animated(scene.settings.texture))
    out = {"look": {**base, **color_pass_defines(look)}}
    if look.outline is not None:
        out["aov"] = {**base, "PASS_AOV": None}
    out["output"] = composite_defines(look)
    return out


def look_data(scene) -> dict:
    """The content of ``look.json``."""
    s = scene.settings
    look, tex = s.look, s.texture
    params = resolve_params(look, camera=scene.camera, bounds=scene.bounds)
    lights = list(s.lights[0])
    values = frame_uniforms(
        look,
        params,
        scene.camera,
        lights,
        scene.bounds,
        scene.size,
        tone=tone_shape(tex),
        time=scene.time,
    )
    programs = program_defines(scene)
    defines = {**programs["look"], **EXPORT_DEFINES}
    names: set[str] = set()
    for kind in MESH_PROGRAMS:
        if kind in programs:
            spec = xtoon_uniforms(define_set({**programs[kind], **EXPORT_DEFINES}))
            names |= spec.required | spec.optional
    uniforms = {}
    for name in sorted(names):
        u = UNIFORMS[name]
        entry = {"type": u.glsl, "meaning": u.meaning, "changes_with": u.changes_with}
        if name == "u_tone":
            entry["value"] = "the tone texture: look.json's tone entry"
        elif name == "u_base_texture":
            entry["value"] = "the glTF material's baseColorTexture (a 1x1 white texture if none)"
        elif name == "u_base_color":
            entry["value"] = "the glTF material's baseColorFactor (linear rgb, alpha)"
        else:
            entry["value"] = _plain(values[name])
        uniforms[name] = entry
    bg = np.asarray(look.background, dtype=np.float64)
    return {
        "format": FORMAT_VERSION,
        "tonekit": tonekit.__version__,
        "preset": scene.preset.name,
        "look": look.to_data(),
        "params": _plain(dict(params)),
        "defines": {k: (None if v is None else _plain(v)) for k, v in sorted(defines.items())},
        "uniforms": uniforms,
        "matrices": "mat4/mat3 values are written row by row (m[row][col]); GLSL's "
        "uniformMatrix* takes them column by column: transpose, or pass transpose = true",
        "attributes": ATTRIBUTES,
        "bounds": _plain(scene.bounds),
        "bounds_meaning": "the model's world bounds (min, max corner): u_oit_depth follows "
        "the camera over them",
        "tone": tone_entry(tex),
        "passes": {
            "alpha": look.alpha,
            "blend": {
                "opaque": "none",
                "layered": "weighted blended OIT: see layered_meaning",
            }.get(
                look.alpha,
                "premultiplied over: src ONE, dst ONE_MINUS_SRC_ALPHA, in a linear target",
            ),
            "depth_prepass": look.alpha == "front",
            "depth": "depth test LESS; alpha front: a depth-only pre-pass of the same "
            "vertex shader, then the colour pass with LEQUAL and no depth writes; alpha "
            "layered: no depth test",
            "layered": look.alpha == "layered",
            "layered_meaning": "weighted blended OIT (McGuire & Bavoil 2013): look.frag "
            "writes two targets (RGBA float: accumulation and revealage; weight in r), "
            "cleared to (0, 0, 0, 1), blended with src ONE, dst ONE for rgb and src ZERO, "
            "dst ONE_MINUS_SRC_ALPHA for alpha, no depth test; the output pass resolves "
            "them over u_background (u_color = target 0, u_oit_weight = target 1)",
            "samples": look.samples,
            "clear": _plain([*(srgb_to_linear(bg[:3]) * bg[3]), bg[3]]),
            "clear_meaning": "the background, premultiplied linear RGBA: clear the colour "
            "target with it",
            "output": "look.frag writes premultiplied linear RGBA into a float (or half "
            "float) target; output.frag reads it (u_color) and writes straight-alpha sRGB",
            "aov": look.outline is not None,
            "aov_meaning": "with an outline, first an AOV pass (aov.vert|frag) into three "
            "single-sample float targets (RGBA32F) cleared to 0 with a depth buffer: depth "
            "test LESS with writes, no blending; the output pass reads targets 0 and 1",
        },
        "output": output_data(look),
    }


def output_data(look) -> dict:
    """The output pass's defines and uniforms (look.json ``output``)."""
    units = {
        "u_color": "the resolved colour pass (layered: OIT target 0)",
        "u_oit_weight": "the resolved OIT target 1",
        "u_aov_a": "AOV target 0",
        "u_aov_b": "AOV target 1",
    }
    values = outline_uniforms(look.outline) if look.outline is not None else {}
    names = ["u_color"]
    if look.alpha == "layered":
        bg = np.asarray(look.background, dtype=np.float64)
        values["u_background"] = [*(srgb_to_linear(bg[:3]) * bg[3]), bg[3]]
        names += ["u_oit_weight", "u_background"]
    if look.outline is not None:
        names += ["u_aov_a", "u_aov_b", *outline_uniforms(look.outline)]
    uniforms = {}
    for name in names:
        u = OUTPUT_UNIFORMS[name]
        uniforms[name] = {
            "type": u.glsl,
            "meaning": u.meaning,
            "changes_with": u.changes_with,
            "value": units[name] if name in units else _plain(values[name]),
        }
    return {"defines": dict(composite_defines(look)), "uniforms": uniforms}


def scene_data(scene) -> dict:
    """The content of ``scene.json``."""
    cam = scene.camera
    return {
        "format": FORMAT_VERSION,
        "size": list(scene.size),
        "model": MODEL_FILE,
        "source_model": scene.model,
        "camera": {
            "eye": list(cam.eye),
            "target": list(cam.target),
            "up": list(cam.up),
            "fov": cam.fov,
            "near": cam.near,
            "far": cam.far,
            "fov_meaning": "vertical field of view in degrees; aspect = size[0] / size[1]",
        },
        "lights": [
            {"kind": li.kind, "vector": list(li.vector), "intensity": li.intensity}
            for li in scene.settings.lights[0]
        ],
        "lights_meaning": "world space; directional: vector = unit direction toward the "
        "light; point: vector = position. The first light is the key light",
        "time": scene.time,
        "bounds": _plain(scene.bounds),
    }


def write_json(path, data) -> None:
    """Deterministic, readable JSON."""
    path.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")


def write_common(scene, dest, *, readme: str) -> dict:
    """Write look.json, scene.json, tone.png, model.glb and README.md into ``dest`` (a
    fresh folder); return the look data."""
    from tonekit.renderer.models import smoothed_normals

    from .gltf import glb_bytes

    data = look_data(scene)
    write_json(dest / "look.json", data)
    write_json(dest / "scene.json", scene_data(scene))
    write_tone(scene.settings.texture, dest)
    smooth = None
    if scene.settings.look.shape == "smooth":
        it = data["params"]["smooth_iterations"]
        smooth = [smoothed_normals(m, iterations=it) for m in scene.meshes]
    (dest / MODEL_FILE).write_bytes(glb_bytes(scene.meshes, smooth_normals=smooth))
    (dest / "README.md").write_text(readme)
    return data


def readme_text(name: str, scene, **extra) -> str:
    """The README of a target (``templates/README-<name>.md``) filled in for this scene."""
    from string import Template

    text = (Path(__file__).with_name("templates") / f"README-{name}.md").read_text()
    w, h = scene.size
    look = scene.settings.look
    values = {
        "preset": scene.preset.name,
        "summary": scene.preset.summary or "",
        "size": f"{w}x{h}",
        "width": w,
        "height": h,
        "x_source": look.x_source,
        "detail_source": look.detail_source,
        "alpha": look.alpha,
        **extra,
    }
    return Template(text).substitute(values)
