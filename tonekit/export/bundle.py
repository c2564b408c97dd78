"""The files every export holds: ``look.json``, ``scene.json``, the tone textures, the model.

``look.json`` is the contract between tonekit and the target: its **render plan**
(:mod:`tonekit.renderer.plan`, ``plan``: the passes with their programs, render state, targets,
textures and uniforms, each uniform a fixed value or a rule of the frame context; documented
in ``docs/plan.md``), every uniform of the exported programs with its value at the export's
frame, GLSL type and meaning (:data:`tonekit.renderer.uniforms.UNIFORMS`), each rule call's values
at that frame (``rule_values``), the frame context they were evaluated with (``context``)
and the tone textures' conventions. A one-look export (``kind: "look"``) holds its look's
Look-table data, defines and tone texture at the top level; a scene's (``kind: "scene"``)
holds them per part (``parts``) and its objects (``objects``, the nodes of ``model.glb``).
``scene.json`` is the view it was exported with: size, camera, lights, time. Both are written
from the same plan tonekit renders with (:mod:`tonekit.export.content`).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from string import Template

import tonekit
from tonekit.renderer import plan as _plan
from tonekit.renderer.look import resolve_params
from tonekit.renderer.models import smoothed_normals
from tonekit.renderer.rules import RULES
from tonekit.renderer.uniforms import OUTPUT_UNIFORMS, UNIFORMS

from .content import Content, content_of
from .gltf import glb_bytes, scene_glb_bytes
from .tone import tone_entry, write_tone

__all__ = [
    "ATTRIBUTES",
    "FORMAT_VERSION",
    "MODEL_FILE",
    "PROGRAM_PATH",
    "content_of",
    "look_data",
    "program_file",
    "scene_data",
    "write_common",
]

#: Bumped when a field of look.json or scene.json changes meaning. 2: the render plan
#: (``plan``, ``context``) replaces ``passes`` and ``output``. 3: ``kind`` (``look`` or
#: ``scene``); a scene's looks, tone textures and defines are per part (``parts``), its
#: objects in ``objects``; ``rule_values``; a program's files are ``plan.programs[name]
#: .files`` (a scene part's programs are named ``<pass>.<part>``, their files by the part's
#: stem); ``uniforms[name].value`` is absent where draws differ (``values`` lists them);
#: lights carry ``shadows`` and ``shadow_softness``.
FORMAT_VERSION = 3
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
_PER_MESH_VALUES = {
    "base_color": "the glTF material's baseColorFactor (linear rgb, alpha)",
    "model_matrix": "the mesh's model matrix (its glTF node's world matrix)",
    "normal_matrix": "inverse transpose of the model matrix's upper 3x3",
    "object_index": "the index of the object the mesh belongs to (its node's extras)",
}


def _plain(value):
    """JSON-friendly: arrays and tuples as (nested) lists of floats, ints kept."""
    return _plan._data(value)


def program_file(content: Content, program: str) -> str:
    """The file stem of an exported program: its name (``look``, ``output``), a scene part's
    ``<pass>.<part stem>`` (``look.ground``)."""
    base, _, part = program.partition(".")
    if not part:
        return program
    return f"{base}.{content.part(part).stem}"


def _sampler_value(content: Content, res: str) -> str:
    if res == "tone" or res.startswith("tone."):
        return "the tone texture: look.json's tone entry" + (
            f" of part {res[5:]!r}" if res.startswith("tone.") else ""
        )
    if res == "material.base_texture":
        return "the glTF material's baseColorTexture (a 1x1 white texture if none)"
    return f"the target {res!r} of an earlier pass"


def _uniform_table(content: Content, results: dict) -> dict:
    """Every uniform of the exported programs: type, meaning, what it changes with, its
    value at the export's frame (``values``, per pass and program, where the draws differ),
    and the rule that sets it per frame (if one does)."""
    out: dict[str, dict] = {}
    seen: dict[str, list] = {}
    for p in content.plan.passes:
        for d in p.draws:
            for name, res in d.textures.items():
                u = UNIFORMS.get(name) or OUTPUT_UNIFORMS[name]
                seen.setdefault(name, []).append((p.name, d.program, _sampler_value(content, res)))
                out.setdefault(name, _entry(u))
            for name, src in d.uniforms.items():
                u = UNIFORMS.get(name) or OUTPUT_UNIFORMS[name]
                entry = out.setdefault(name, _entry(u))
                if isinstance(src, _plan.PerMesh):
                    value = _PER_MESH_VALUES[src.what]
                elif isinstance(src, _plan.FromRule):
                    value = results[src.call][src.output]
                    value = value if src.index is None else value[src.index]
                    entry.setdefault("rule", src.call)
                else:
                    value = src.value
                seen.setdefault(name, []).append((p.name, d.program, _plain(value)))
    for name, entry in out.items():
        values = seen[name]
        if all(v == values[0][2] for _, _, v in values):
            entry["value"] = values[0][2]
        else:
            entry["values"] = [{"pass": p, "program": d, "value": v} for p, d, v in values]
    return dict(sorted(out.items()))


def _entry(u) -> dict:
    return {"type": u.glsl, "meaning": u.meaning, "changes_with": u.changes_with}


def _draw_values(draw: _plan.Draw, results: dict) -> dict:
    """A draw's uniform values at the exported frame (the per-mesh ones left out)."""
    return {k: _plain(v) for k, v in sorted(_plan.uniform_values(draw, results).items())}


def _color_draw(content: Content, part: str) -> _plan.Draw:
    """The colour pass's draw of ``part`` (its look program)."""
    want = "look" if content.kind == "look" else f"look.{part}"
    return content.plan.programs()[want]


def _camera_data(cam) -> dict:
    """A :class:`tonekit.renderer.Camera` as data (look.json ``context``, scene.json)."""
    return {"eye": list(cam.eye), "target": list(cam.target), "up": list(cam.up),
            "fov": cam.fov, "near": cam.near, "far": cam.far}  # fmt: skip


def _light_data(li) -> dict:
    return {
        "kind": li.kind,
        "vector": list(li.vector),
        "intensity": li.intensity,
        "shadows": bool(li.shadows),
        "shadow_softness": float(li.shadow_softness),
    }


def context_data(ctx: _plan.FrameContext) -> dict:
    """A frame context as data (look.json ``context``)."""
    return {
        "camera": _camera_data(ctx.camera),
        "bounds": _plain(ctx.bounds),
        "lights": [_light_data(li) for li in ctx.lights],
        "time": ctx.time,
        "size": list(ctx.size),
    }


def _params(content: Content, look) -> dict:
    return _plain(dict(resolve_params(look, camera=content.camera, bounds=content.bounds)))


def _part_data(content: Content, part, results: dict) -> dict:
    """A scene part's entry of look.json ``parts``."""
    draw = _color_draw(content, part.name)
    calls = sorted({src.call for src in draw.uniforms.values() if isinstance(src, _plan.FromRule)})
    prefix = f".{part.name}"
    programs = {
        base: name
        for name in content.plan.programs()
        for base in [name.removesuffix(prefix)]
        if name.endswith(prefix)
    }
    return {
        "stem": part.stem,
        "objects": list(part.objects),
        "preset": part.preset.name,
        "key": part.key,
        "look": part.look.to_data(),
        "params": _params(content, part.look),
        "defines": {k: (None if v is None else _plain(v)) for k, v in sorted(draw.defines.items())},
        "tone_input": part.tone_input,
        "tone": tone_entry(part.texture, part.tone_stem),
        "receives_shadows": part.receives_shadows,
        "programs": programs,
        "uniforms": _draw_values(draw, results),
        "rules": {k: _call_data(content.plan.rules[k]) for k in calls},
        "bounds": _plain(content.part_bounds[part.name]),
    }


def _call_data(call: _plan.RuleCall) -> dict:
    return {"rule": call.rule, "args": _plain(dict(call.args)), "object": call.object}


def look_data(content: Content) -> dict:
    """The content of ``look.json``."""
    plan = content.plan
    results = content.rule_values()
    programs = plan.programs()
    plan_data = plan.to_data()
    plan_data["programs"] = {
        name: {"vertex": d.vertex, "fragment": d.fragment, "files": PROGRAM_PATH.format(
            dialect="<dialect>", program=program_file(content, name), stage="vert|frag")}
        for name, d in programs.items()
    }  # fmt: skip
    data: dict = {"format": FORMAT_VERSION, "kind": content.kind, "tonekit": tonekit.__version__}
    if content.kind == "look":
        part = content.parts[0]
        data.update({
            "preset": content.name,
            "look": part.look.to_data(),
            "params": _params(content, part.look),
            "defines": {
                k: (None if v is None else _plain(v))
                for k, v in sorted(programs["look"].defines.items())
            },
        })  # fmt: skip
    else:
        data["scene"] = {"name": content.name, "summary": content.summary}
        f = content.frame
        data["frame"] = {
            "background": _plain(f.background),
            "samples": f.samples,
            "outline": None if f.outline is None else _plain(dataclasses.asdict(f.outline)),
            "meaning": "what the frame has once (the scene's [render]): the parts' looks' "
            "own background, samples and outline are not used",
        }
        data["parts"] = {p.name: _part_data(content, p, results) for p in content.parts}
        data["objects"] = [
            {
                "index": o.index,
                "name": o.name,
                "transform": _plain(o.transform),
                "casts_shadows": o.casts_shadows,
                "receives_shadows": o.receives_shadows,
                "parts": list(dict.fromkeys(part for _, part in o.meshes)),
            }
            for o in content.objects
        ]
    data.update({
        "uniforms": _uniform_table(content, results),
        "rule_values": {k: _plain(v) for k, v in results.items()},
        "matrices": "mat4/mat3 values are written row by row (m[row][col]); GLSL's "
        "uniformMatrix* takes them column by column: transpose, or pass transpose = true",
        "attributes": ATTRIBUTES,
        "bounds": _plain(content.bounds),
        "bounds_meaning": "the world bounds (min, max corner) of every mesh at export; the "
        "rules read each frame's own bounds (context.bounds; a scene part's rules on that "
        "part read its own meshes', parts[name].bounds at export)",
    })  # fmt: skip
    if content.kind == "look":
        data["tone"] = tone_entry(content.parts[0].texture)
    data.update({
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
        },
        "context": context_data(content.context()),
    })  # fmt: skip
    return data


def scene_data(content: Content) -> dict:
    """The content of ``scene.json``."""
    cam = content.camera
    data = {
        "format": FORMAT_VERSION,
        "size": list(content.size),
        "model": MODEL_FILE,
        ("source_model" if content.kind == "look" else "source_scene"): content.source,
        "camera": {
            **_camera_data(cam),
            "fov_meaning": "vertical field of view in degrees; aspect = size[0] / size[1]",
            "near_far_meaning": "clip distances; leave them out for tonekit's automatic "
            "clip planes of the camera's eye and target over the model's bounds",
        },
        "lights": [_light_data(li) for li in content.lights],
        "lights_meaning": "world space; directional: vector = unit direction toward the "
        "light; point: vector = position. The first light is the key light; shadows: it "
        "casts shadows (shadow_softness: the filter's step in shadow-map texels)",
        "time": content.time,
        "bounds": _plain(content.bounds),
    }
    return data


def write_json(path, data) -> None:
    """Deterministic, readable JSON."""
    path.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")


def _smooth_normals(content: Content, data: dict) -> dict:
    """``(mesh, part)`` -> its smoothed normals, for the parts with shape ``smooth``."""
    out = {}
    for obj in content.objects:
        for mesh, name in obj.meshes:
            part = content.part(name)
            if part.look.shape != "smooth":
                continue
            params = data["params"] if content.kind == "look" else data["parts"][name]["params"]
            it = params["smooth_iterations"]
            out[(id(mesh), name)] = smoothed_normals(mesh, iterations=it)
    return out


def write_common(scene, dest, *, readme: str) -> dict:
    """Write look.json, scene.json, the tone textures, model.glb and README.md into
    ``dest`` (a fresh folder); return the look data. ``scene``: a :class:`Content` (or
    what :func:`content_of` takes)."""
    content = scene if isinstance(scene, Content) else content_of(scene)
    data = look_data(content)
    write_json(dest / "look.json", data)
    write_json(dest / "scene.json", scene_data(content))
    written = set()
    for part in content.parts:
        if part.tone_stem not in written:
            write_tone(part.texture, dest, part.tone_stem)
            written.add(part.tone_stem)
    smooth = _smooth_normals(content, data)
    if content.kind == "look":
        meshes = [m for m, _ in content.objects[0].meshes]
        normals = [smooth[(id(m), "model")] for m in meshes] if smooth else None
        glb = glb_bytes(meshes, smooth_normals=normals)
    else:
        glb = scene_glb_bytes(content.objects, smooth_normals=smooth)
    (dest / MODEL_FILE).write_bytes(glb)
    (dest / "README.md").write_text(readme)
    return data


def _what(content: Content) -> str:
    """The README's one-line description of what was exported."""
    if content.kind == "look":
        look = content.parts[0].look
        return f"x = {look.x_source}, D = {look.detail_source}, alpha {look.alpha}"
    names = ", ".join(f"{o.name}" for o in content.objects)
    shadows = sum(1 for li in content.lights if li.shadows)
    casting = f", {shadows} light(s) casting shadows" if shadows else ""
    return f"a scene of {len(content.objects)} object(s): {names}{casting}"


def _scene_note(content: Content) -> str:
    """The README's paragraph on a scene's parts (empty for a one-look export)."""
    if content.kind == "look":
        return ""
    rows = [
        "| part | objects | preset | x | D | alpha |",
        "|---|---|---|---|---|---|",
    ]
    names = {o.index: o.name for o in content.objects}
    for p in content.parts:
        objs = ", ".join(names[i] for i in p.objects)
        look = p.look
        rows.append(
            f"| `{p.name}` | {objs} | {p.preset.name} | {look.x_source} | "
            f"{look.detail_source} | {look.alpha} |"
        )
    return (
        "\n## The scene\n\nEach object has its own look, drawn by the programs of its part "
        "(`look.json` `parts`; objects with an equal look and tone texture share one part). "
        "`model.glb` has a node an object, with its transform, over a node a mesh whose "
        "extras name its part (`extras.tonekit.part`).\n\n" + "\n".join(rows) + "\n"
    )


def readme_text(name: str, scene, **extra) -> str:
    """The README of a target (``templates/README-<name>.md``) filled in for this scene."""
    content = scene if isinstance(scene, Content) else content_of(scene)
    text = (Path(__file__).with_name("templates") / f"README-{name}.md").read_text()
    w, h = content.size
    values = {
        "preset": content.name,
        "summary": content.summary,
        "size": f"{w}x{h}",
        "width": w,
        "height": h,
        "what": _what(content),
        "scene_note": _scene_note(content),
        **extra,
    }
    return Template(text).substitute(values)
