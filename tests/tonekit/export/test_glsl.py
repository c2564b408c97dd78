"""The plain GLSL target: both dialects compile, and the 330 pair drawn with plain
moderngl code (no tonekit renderer: the camera from scene.json, every other uniform from
look.json, the model from model.glb, the texture from tone.png) gives tonekit's frame."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import moderngl
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from export_helpers import (  # noqa: E402
    LOOKS,
    MEAN_MAX,
    P99_MAX,
    difference,
    interior,
    record,
    reference,
    scene_for,
    side_by_side,
)

from tonekit.export import export_scene  # noqa: E402
from tonekit.export.gltf import accessor_array, read_glb  # noqa: E402

pytestmark = pytest.mark.gl
ARTIFACTS = Path(__file__).resolve().parents[3] / "out" / "test-artifacts" / "export"
GL_SRGB8_ALPHA8 = 0x8C43


# ------------------------------------------------------------------ plain moderngl code
def look_at(eye, target, up) -> np.ndarray:
    f = np.subtract(target, eye)
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ np.asarray(eye)
    return m


def perspective(fov_deg, aspect, near, far) -> np.ndarray:
    t = 1.0 / math.tan(math.radians(fov_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = t / aspect, t
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def set_uniform(prog, name, value, gl_type: str) -> None:
    """Set a uniform from look.json's value (matrices row by row; an array may be longer
    than the active one, which the driver trims to the elements the program reads)."""
    if name not in prog:
        return
    u = prog[name]
    if gl_type.startswith("mat"):
        arr = np.swapaxes(np.asarray(value, dtype="f4"), -1, -2)  # rows -> columns
        if "[" in gl_type:
            out = np.zeros((u.array_length, *arr.shape[1:]), dtype="f4")
            out[: min(len(arr), u.array_length)] = arr[: u.array_length]
            arr = out
        u.write(np.ascontiguousarray(arr).tobytes())
    elif gl_type == "int":
        u.value = int(value)
    elif "[" in gl_type:
        arr = np.zeros((u.array_length, *np.shape(value)[1:]), dtype="f4")
        arr[: min(len(value), u.array_length)] = np.asarray(value)[: u.array_length]
        u.write(arr.tobytes())
    else:
        u.value = tuple(value) if isinstance(value, list) else float(value)


def png_texture(ctx, data: bytes, *, mipmaps: bool):
    """An sRGB texture, row 0 of the image first (as engines upload glTF and PNG images)."""
    import io as _io

    from PIL import Image

    img = np.asarray(Image.open(_io.BytesIO(data)).convert("RGBA"))
    tex = ctx.texture((img.shape[1], img.shape[0]), 4, img.tobytes(),
                      internal_format=GL_SRGB8_ALPHA8)  # fmt: skip
    if mipmaps:
        tex.build_mipmaps()
        tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    else:
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        tex.repeat_x = tex.repeat_y = False
    return tex


_COPY_LEVEL = """
#version 430
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba16f, binding = 0) writeonly uniform image2DArray u_dst;
uniform sampler2DArray u_src;
void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(p, textureSize(u_src, 0)))) return;
    imageStore(u_dst, p, texelFetch(u_src, p, 0));
}
"""


def art_map_texture(ctx, entry: dict, data: bytes):
    """tam.bin as look.json describes it: a half-float texture array whose mip levels are
    the drawn chain (moderngl writes only level 0 of an array: a compute copy does the rest)."""
    mips = entry["mips"]
    layers = entry["layers"]

    def level(m):
        raw = data[mips[m]["offset"] : mips[m]["offset"] + mips[m]["bytes"]]
        return np.frombuffer(raw, "<f2")

    tex = ctx.texture_array((entry["width"], entry["height"], layers), 4, level(0), dtype="f2")
    tex.build_mipmaps(0, len(mips) - 1)
    copy = ctx.compute_shader(_COPY_LEVEL)
    for m in range(1, len(mips)):
        w, h = mips[m]["width"], mips[m]["height"]
        src = ctx.texture_array((w, h, layers), 4, level(m).astype("f4").tobytes(), dtype="f4")
        src.use(0)
        copy["u_src"] = 0
        tex.bind_to_image(0, read=False, write=True, level=m)
        copy.run((w + 7) // 8, (h + 7) // 8, layers)
        ctx.memory_barrier()
        src.release()
    copy.release()
    tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    tex.repeat_x = tex.repeat_y = True
    return tex


def _node_matrix(node: dict) -> np.ndarray:
    if "matrix" in node:
        return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major
    return np.eye(4)


def upload_model(ctx, doc: dict, blob: bytes, inputs: dict) -> list[dict]:
    """Each glTF mesh node as vertex buffers named by the program input they feed (look.json's
    ``attributes``), an index buffer, its base-colour texture and factor, its node's world
    matrix and the tonekit extras of the node (its part) and its parent (its object)."""
    uploaded: dict[int, dict] = {}
    meshes = []

    def visit(index: int, parent: np.ndarray, owner: dict) -> None:
        node = doc["nodes"][index]
        world = parent @ _node_matrix(node)
        extras = node.get("extras", {}).get("tonekit", {})
        if "mesh" in node:
            if node["mesh"] not in uploaded:
                uploaded[node["mesh"]] = _upload_mesh(ctx, doc, blob, inputs, node["mesh"])
            meshes.append({**uploaded[node["mesh"]], "world": world,
                           "part": extras.get("part", "model"), "object": owner})  # fmt: skip
        for child in node.get("children", []):
            visit(child, world, extras if "casts_shadows" in extras else owner)

    for root in doc["scenes"][doc["scene"]]["nodes"]:
        visit(root, np.eye(4), {"object": 0, "casts_shadows": True})
    return meshes


def _upload_mesh(ctx, doc: dict, blob: bytes, inputs: dict, index: int) -> dict:
    prim = doc["meshes"][index]["primitives"][0]
    pbr = doc["materials"][prim["material"]]["pbrMetallicRoughness"]
    buffers = {}
    for gltf_name, acc in prim["attributes"].items():
        arr = accessor_array(doc, blob, acc)
        buffers[inputs[gltf_name]] = (ctx.buffer(arr.tobytes()), f"{arr.shape[1]}f")
    if "COLOR_0" not in prim["attributes"]:  # white, as tonekit multiplies with white
        n = doc["accessors"][prim["attributes"]["POSITION"]]["count"]
        buffers["in_color"] = (ctx.buffer(np.ones((n, 4), "f4").tobytes()), "4f")
    if "baseColorTexture" in pbr:
        image = doc["images"][doc["textures"][pbr["baseColorTexture"]["index"]]["source"]]
        view = doc["bufferViews"][image["bufferView"]]
        data = blob[view["byteOffset"] : view["byteOffset"] + view["byteLength"]]
        base = png_texture(ctx, data, mipmaps=True)
    else:
        base = ctx.texture((1, 1), 4, bytes([255] * 4))
    return {
        "buffers": buffers,
        "indices": ctx.buffer(accessor_array(doc, blob, prim["indices"]).tobytes()),
        "base": base,
        "factor": tuple(pbr["baseColorFactor"]),
    }


def geometry(meshes: list[dict], name: str) -> list[dict]:
    """The meshes a draw's ``geometry`` names: every mesh (``model``), a scene part's, or
    the shadow casters'."""
    if name == "casters":
        return [m for m in meshes if m["object"].get("casts_shadows", True)]
    if name == "model":
        return meshes
    return [m for m in meshes if m["part"] == name]


def per_mesh_value(m: dict, what: str):
    """A per-mesh uniform: the node's world matrix, its normal matrix, the material's
    colour, the object's index."""
    if what == "model_matrix":
        return m["world"]
    if what == "normal_matrix":
        return np.linalg.inv(m["world"][:3, :3]).T
    if what == "base_color":
        return list(m["factor"])
    return float(m["object"].get("object", 0))


def draw_meshes(ctx, prog, meshes, draw: dict, base_unit) -> None:
    per_mesh = {k: (u["per_mesh"], u["type"]) for k, u in draw["uniforms"].items()
                if "per_mesh" in u}  # fmt: skip
    for m in meshes:
        for name, (what, gl_type) in per_mesh.items():
            set_uniform(prog, name, per_mesh_value(m, what), gl_type)
        content = [(b, f, name) for name, (b, f) in m["buffers"].items() if name in prog]
        vao = ctx.vertex_array(prog, content, index_buffer=m["indices"], index_element_size=4)
        if base_unit is not None and "u_base_texture" in prog:
            m["base"].use(base_unit)
        vao.render(moderngl.TRIANGLES)
        vao.release()


_FACTORS = {
    "zero": moderngl.ZERO,
    "one": moderngl.ONE,
    "src_alpha": moderngl.SRC_ALPHA,
    "one_minus_src_alpha": moderngl.ONE_MINUS_SRC_ALPHA,
}


def tone_entries(look: dict) -> dict[str, dict]:
    """Tone input -> its look.json entry: ``tone`` (a one-look export), ``tone.<part>``."""
    if look["kind"] == "scene":
        return {p["tone_input"]: p["tone"] for p in look["parts"].values()}
    return {"tone": look["tone"]}


def draw_export(folder: Path, dialect: str = "330") -> np.ndarray:
    """The frame as an engine following README.md would draw it: run look.json's plan with
    plain moderngl code; (H, W, 4) float sRGB. The camera rule is computed here from
    scene.json's camera; every other rule's value is look.json's ``rule_values``."""
    look = json.loads((folder / "look.json").read_text())
    scene = json.loads((folder / "scene.json").read_text())
    plan = look["plan"]
    w, h = scene["size"]
    c = scene["camera"]
    view = look_at(c["eye"], c["target"], c["up"])
    camera = {  # the camera rule, from scene.json's camera
        "u_view_proj": perspective(c["fov"], w / h, c["near"], c["far"]) @ view,
        "u_view": view,
        "u_eye": c["eye"],
        "u_forward": list(np.subtract(c["target"], c["eye"]) / np.linalg.norm(
            np.subtract(c["target"], c["eye"]))),
    }  # fmt: skip

    def rule_value(u: dict):
        if plan["rules"][u["rule"]]["rule"] == "camera":
            value = camera[u["output"]]
        else:
            value = look["rule_values"][u["rule"]][u["output"]]
        return value if "index" not in u else value[u["index"]]

    ctx = moderngl.create_standalone_context(backend="egl")
    try:
        progs = {}
        for name, spec in plan["programs"].items():
            path = spec["files"].replace("<dialect>", dialect)
            vert, frag = (folder / path.replace("vert|frag", s) for s in ("vert", "frag"))
            progs[name] = ctx.program(vertex_shader=vert.read_text(),
                                      fragment_shader=frag.read_text())  # fmt: skip
        tones = {}
        for res, entry in tone_entries(look).items():
            if entry["kind"] == "art_map":
                tones[res] = art_map_texture(ctx, entry, (folder / entry["data"]).read_bytes())
            else:
                data = (folder / entry["file"]).read_bytes()
                tones[res] = png_texture(ctx, data, mipmaps=False)
        doc, blob = read_glb((folder / scene["model"]).read_bytes())
        meshes = upload_model(ctx, doc, blob, {v: k for k, v in look["attributes"].items()})
        gl = {}  # target -> texture or renderbuffer
        for name, t in plan["targets"].items():
            ms = t["samples"] if t["samples"] > 1 else 0
            size = tuple(t.get("size") or (w, h))
            if t["kind"] == "shadow":  # a shadow map: compared, bilinear, clamped
                gl[name] = ctx.depth_texture(size)
                gl[name].compare_func = "<="
                gl[name].filter = (moderngl.LINEAR, moderngl.LINEAR)
                gl[name].repeat_x = gl[name].repeat_y = False
            elif t["kind"] == "depth":
                gl[name] = ctx.depth_renderbuffer(size, samples=ms)
            elif ms:
                gl[name] = ctx.renderbuffer(size, 4, samples=ms, dtype="f4")
            else:
                gl[name] = ctx.texture(size, t["components"], dtype="f4")
        resolved = {}

        def sampled(name):  # a multisampled target is resolved once, when first sampled
            if plan["targets"][name]["samples"] == 1:
                return gl[name]
            if name not in resolved:
                resolved[name] = ctx.texture((w, h), 4, dtype="f4")
                ctx.copy_framebuffer(ctx.framebuffer([resolved[name]]), ctx.framebuffer([gl[name]]))
            return resolved[name]

        for p in plan["passes"]:
            st = p["state"]
            depth = gl[p["depth"]] if p["depth"] else None
            colors = [gl[t] for t in p["targets"]]
            fbo = ctx.framebuffer(colors, depth)
            fbo.use()
            if st["clear_color"] is not None and st["clear_depth"] is None and depth is not None:
                only = ctx.framebuffer(colors)  # colour only: the depth holds earlier passes'
                only.clear(*st["clear_color"])
            elif st["clear_color"] is not None or st["clear_depth"] is not None:
                fbo.clear(*(st["clear_color"] or (0, 0, 0, 0)), depth=st["clear_depth"] or 1.0)
            if st["clear_color"] is not None:  # a target with its own clear value
                for t in p["targets"]:
                    if plan["targets"][t].get("clear") is not None:
                        ctx.framebuffer([gl[t]]).clear(*plan["targets"][t]["clear"])
            if not st["color_write"] or not colors:  # no colour writes: the depth buffer alone
                fbo = ctx.framebuffer(depth_attachment=depth)
            fbo.depth_mask = st["depth_write"]
            fbo.viewport = tuple(st["viewport"]) if st.get("viewport") else (0, 0, *fbo.size)
            fbo.use()  # moderngl applies a framebuffer's masks when it is bound
            ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
            if st["depth_test"]:
                ctx.enable(moderngl.DEPTH_TEST)
                ctx.depth_func = {"less": "<", "lequal": "<="}[st["depth_test"]]
            if st["blend"]:
                ctx.enable(moderngl.BLEND)
                ctx.blend_func = tuple(_FACTORS[f] for f in st["blend"])
            for d in p["draws"]:
                prog = progs[d["program"]]
                for name, u in d["uniforms"].items():
                    if "per_mesh" in u:
                        continue  # draw_meshes sets each mesh's own
                    set_uniform(prog, name, u["value"] if "value" in u else rule_value(u),
                                u["type"])  # fmt: skip
                units = {}
                for unit, (name, res) in enumerate(d["textures"].items()):
                    units[res] = unit
                    if name in prog:
                        prog[name].value = unit
                    if res in tones:
                        tones[res].use(unit)
                    elif res != "material.base_texture":
                        sampled(res).use(unit)
                if d["geometry"] == "fullscreen":
                    ctx.vertex_array(prog, []).render(moderngl.TRIANGLES, vertices=3)
                else:
                    draw_meshes(ctx, prog, geometry(meshes, d["geometry"]), d,
                                units.get("material.base_texture"))  # fmt: skip
            fbo.depth_mask = True
        ofbo = ctx.framebuffer([gl[plan["output"]]])
        img = np.frombuffer(ofbo.read(components=4, dtype="f4"), "f4").reshape(h, w, 4)
        return img[::-1].copy()  # GL rows run bottom-up
    finally:
        ctx.release()


# ------------------------------------------------------------------------------ tests
@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """look name -> (export folder, scene)."""
    root = tmp_path_factory.mktemp("glsl")
    out = {}
    for name in LOOKS:
        scene = scene_for(name)
        out[name] = (export_scene(scene, root / name, target="glsl"), scene)
    return out


def test_both_dialects_are_written_with_every_include_resolved(exported):
    folder, _ = exported["classic_toon"]
    for dialect, version in (("330", "#version 330 core"), ("es300", "#version 300 es")):
        for path in (folder / "glsl" / dialect).iterdir():
            text = path.read_text()
            assert text.splitlines()[0] == version
            assert "#include" not in text


@pytest.mark.parametrize("name", list(LOOKS))
def test_330_compiles_and_look_json_lists_every_active_uniform(exported, name):
    folder, _ = exported[name]
    look = json.loads((folder / "look.json").read_text())
    ctx = moderngl.create_standalone_context(backend="egl")
    try:
        src = folder / "glsl" / "330"
        prog = ctx.program(vertex_shader=(src / "look.vert").read_text(),
                           fragment_shader=(src / "look.frag").read_text())  # fmt: skip
        active = {k for k, v in prog._members.items() if isinstance(v, moderngl.Uniform)}
        assert active, "no active uniform: the program is not the look"
        assert active <= set(look["uniforms"]), active - set(look["uniforms"])
    finally:
        ctx.release()


@pytest.mark.skipif(shutil.which("glslangValidator") is None, reason="glslang-tools missing")
@pytest.mark.parametrize("name", list(LOOKS))
def test_es300_compiles_with_glslang(exported, name):
    folder, _ = exported[name]
    files = sorted(str(p) for p in (folder / "glsl" / "es300").iterdir())
    proc = subprocess.run(["glslangValidator", *files], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_glslang_rejects_a_broken_es_shader(tmp_path):
    """The ES check can fail: a 330-only construct is an error for glslang in ES."""
    if shutil.which("glslangValidator") is None:
        pytest.skip("glslang-tools missing")
    bad = tmp_path / "bad.frag"
    bad.write_text("#version 300 es\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n")  # no precision
    proc = subprocess.run(["glslangValidator", str(bad)], capture_output=True, text=True)
    assert proc.returncode != 0


@pytest.mark.slow
@pytest.mark.parametrize("name", list(LOOKS))
def test_330_drawn_with_plain_moderngl_matches_tonekit_render(exported, name):
    folder, scene = exported[name]
    ref, coverage = reference(scene)
    image = draw_export(folder)
    stats = difference(image, ref, interior(coverage))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    side_by_side(ARTIFACTS / f"glsl_{name}.png", image, ref)
    record(ARTIFACTS / "glsl_stats.json", name, stats)
    assert stats["mean"] <= MEAN_MAX and stats["p99"] <= P99_MAX, stats


# ---------------------------------------------------------------------------- scenes
@pytest.fixture(scope="module")
def exported_scenes(tmp_path_factory):
    """scene name -> (export folder, loaded scene)."""
    from export_helpers import SCENES, loaded_scene

    root = tmp_path_factory.mktemp("glsl_scenes")
    out = {}
    for name in SCENES:
        loaded = loaded_scene(name)
        out[name] = (export_scene(loaded, root / name, target="glsl"), loaded)
    return out


def test_a_scene_lists_its_shadow_programs_with_the_others(exported_scenes):
    folder, loaded = exported_scenes["point_front"]
    look = json.loads((folder / "look.json").read_text())
    programs = look["plan"]["programs"]
    assert "shadow" in programs
    assert {f"look.{o.spec.name}" for o in loaded.objects} <= set(programs)
    for spec in programs.values():
        for stage in ("vert", "frag"):
            for dialect in ("330", "es300"):
                path = folder / spec["files"].replace("<dialect>", dialect).replace(
                    "vert|frag", stage
                )
                text = path.read_text()
                assert text.splitlines()[0].startswith("#version") and "#include" not in text
    shadow_passes = [p for p in look["plan"]["passes"] if p["draws"][0]["program"] == "shadow"]
    assert len(shadow_passes) == 6 + 1  # the point light's cube faces, the directional map
    assert all(p["draws"][0]["geometry"] == "casters" for p in shadow_passes)
    assert look["plan"]["targets"]["shadow0"]["kind"] == "shadow"


@pytest.mark.skipif(shutil.which("glslangValidator") is None, reason="glslang-tools missing")
def test_a_scenes_es300_programs_compile_with_glslang(exported_scenes):
    for folder, _ in exported_scenes.values():
        files = sorted(str(p) for p in (folder / "glsl" / "es300").iterdir())
        proc = subprocess.run(["glslangValidator", *files], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize("name", ["spot_bunny", "point_front"])
def test_a_scene_drawn_with_plain_moderngl_matches_tonekit_render(exported_scenes, name):
    """Every object with its own programs, tone texture or art map and transform, the
    shadow maps written by the shadow passes and sampled by the look programs: the plan
    run by plain moderngl code from look.json, scene.json and model.glb alone."""
    from export_helpers import scene_reference

    folder, loaded = exported_scenes[name]
    ref, coverage = scene_reference(loaded)
    image = draw_export(folder)
    stats = difference(image, ref, interior(coverage))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    side_by_side(ARTIFACTS / f"glsl_scene_{name}.png", image, ref)
    record(ARTIFACTS / "glsl_stats.json", f"scene_{name}", stats)
    assert stats["mean"] <= MEAN_MAX and stats["p99"] <= P99_MAX, stats
