"""The files every export holds: ``look.json``, ``scene.json``, the tone texture, the model.

``look.json`` is the contract between tonekit and the target: the look's Look-table data,
its **render plan** (:mod:`tonekit.renderer.plan`, ``plan``: the passes with their programs, render
state, targets, textures and uniforms, each uniform a fixed value or a rule of the frame
context; documented in ``docs/plan.md``), every uniform of the exported programs with its
value at the export's frame, GLSL type and meaning (:data:`tonekit.renderer.uniforms.UNIFORMS`),
the frame context those values were evaluated with (``context``) and the tone texture's
conventions. ``scene.json`` is the scene it was exported with: size, camera, lights, time.
Both are written from the same plan tonekit renders with.
"""

from __future__ import annotations

import json
from pathlib import Path
from string import Template

import tonekit
from tonekit.renderer import plan as _plan
from tonekit.renderer.look import resolve_params
from tonekit.renderer.models import smoothed_normals
from tonekit.renderer.rules import RULES
from tonekit.renderer.uniforms import OUTPUT_UNIFORMS, UNIFORMS

from .gltf import glb_bytes
from .tone import tone_entry, tone_shape, write_tone

#: Bumped when a field of look.json or scene.json changes meaning. 2: the render plan
#: (``plan``, ``context``) replaces ``passes`` and ``output``.
FORMAT_VERSION = 2
MODEL_FILE = "model.glb"
#: The exported program's vertex inputs -> the glTF attribute that feeds each.
ATTRIBUTES = {
    "in_position": "POSITION",
    "in_normal": "NORMAL",
    "in_uv": "TEXCOORD_0",
    "in_color": "COLOR_0",
    "in_smooth_normal": "_SMOOTH_NORMAL",
}
#: Where an exported program's files are, per dialect folder.
PROGRAM_PATH = "glsl/{dialect}/{program}.{stage}"
#: What a sampler of the exported programs is bound to, in words.
_SAMPLER_VALUES = {
    "tone": "the tone texture: look.json's tone entry",
    "material.base_texture": "the glTF material's baseColorTexture (a 1x1 white texture if none)",
}
_PER_MESH_VALUES = {
    "base_color": "the glTF material's baseColorFactor (linear rgb, alpha)",
    "model_matrix": "the mesh's model matrix (the glTF node's: the identity here)",
    "normal_matrix": "inverse transpose of the model matrix's upper 3x3",
}


def _plain(value):
    """JSON-friendly: arrays and tuples as (nested) lists of floats, ints kept."""
    return _plan._data(value)


def export_plan(scene) -> _plan.Plan:
    """The plan the exports write: tonekit's render plan of the scene's look with the
    export switches (:data:`tonekit.renderer.plan.EXPORT_DEFINES`), without the AOV read-back."""
    s = scene.settings
    return _plan.render_plan(s.look, tone_shape(s.texture), aovs=False, export=True)


def frame_context(scene) -> _plan.FrameContext:
    """The frame context of the scene's frame (its first frame's lights, at its time)."""
    return _plan.FrameContext(
        scene.camera, scene.bounds, tuple(scene.settings.lights[0]), scene.time, scene.size
    )


def context_data(ctx: _plan.FrameContext) -> dict:
    """A frame context as data (look.json ``context``)."""
    cam = ctx.camera
    return {
        "camera": {
            "eye": list(cam.eye),
            "target": list(cam.target),
            "up": list(cam.up),
            "fov": cam.fov,
            "near": cam.near,
            "far": cam.far,
        },
        "bounds": _plain(ctx.bounds),
        "lights": [
            {"kind": li.kind, "vector": list(li.vector), "intensity": li.intensity}
            for li in ctx.lights
        ],
        "time": ctx.time,
        "size": list(ctx.size),
    }


def program_defines(plan: _plan.Plan) -> dict[str, dict]:
    """The define set of each exported program of ``plan``: ``{name: defines}``."""
    return {name: dict(d.defines) for name, d in plan.programs().items()}


def _uniform_table(plan: _plan.Plan, results: dict) -> dict:
    """Every uniform of the exported programs: type, meaning, what it changes with, its
    value at the export's frame, and the rule that sets it per frame (if one does)."""
    out: dict[str, dict] = {}
    for p in plan.passes:
        for d in p.draws:
            for name, res in d.textures.items():
                u = UNIFORMS.get(name) or OUTPUT_UNIFORMS[name]
                value = _SAMPLER_VALUES.get(res, f"the target {res!r} of an earlier pass")
                out.setdefault(name, _entry(u, value))
            for name, src in d.uniforms.items():
                u = UNIFORMS.get(name) or OUTPUT_UNIFORMS[name]
                if isinstance(src, _plan.PerMesh):
                    out.setdefault(name, _entry(u, _PER_MESH_VALUES[src.what]))
                elif isinstance(src, _plan.FromRule):
                    entry = _entry(u, _plain(results[src.call][src.output]))
                    entry["rule"] = src.call
                    out.setdefault(name, entry)
                else:
                    out.setdefault(name, _entry(u, _plain(src.value)))
    return dict(sorted(out.items()))


def _entry(u, value) -> dict:
    return {"type": u.glsl, "meaning": u.meaning, "changes_with": u.changes_with, "value": value}


def look_data(scene) -> dict:
    """The content of ``look.json``."""
    s = scene.settings
    look, tex = s.look, s.texture
    params = resolve_params(look, camera=scene.camera, bounds=scene.bounds)
    plan = export_plan(scene)
    ctx = frame_context(scene)
    results = _plan.evaluate_rules(plan, ctx)
    programs = plan.programs()
    plan_data = plan.to_data()
    plan_data["programs"] = {
        name: {"vertex": d.vertex, "fragment": d.fragment, "files": PROGRAM_PATH.format(
            dialect="<dialect>", program=name, stage="vert|frag")}
        for name, d in programs.items()
    }  # fmt: skip
    return {
        "format": FORMAT_VERSION,
        "tonekit": tonekit.__version__,
        "preset": scene.preset.name,
        "look": look.to_data(),
        "params": _plain(dict(params)),
        "defines": {
            k: (None if v is None else _plain(v))
            for k, v in sorted(programs["look"].defines.items())
        },
        "uniforms": _uniform_table(plan, results),
        "matrices": "mat4/mat3 values are written row by row (m[row][col]); GLSL's "
        "uniformMatrix* takes them column by column: transpose, or pass transpose = true",
        "attributes": ATTRIBUTES,
        "bounds": _plain(scene.bounds),
        "bounds_meaning": "the model's world bounds (min, max corner) at export; the rules "
        "read each frame's own bounds (context.bounds)",
        "tone": tone_entry(tex),
        "plan": plan_data,
        "rules": {
            name: {
                "doc": r.doc,
                "reads": sorted(r.reads),
                "sets": list(r.sets),
                "args": list(r.args),
            }
            for name, r in RULES.items()
            if r.exported
        },  # fmt: skip
        "context": context_data(ctx),
    }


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
            "near_far_meaning": "clip distances; leave them out for tonekit's automatic "
            "clip planes of the camera's eye and target over the model's bounds",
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
