"""The rule table in every language: Python (renderer/rules.py), JavaScript (look.js's
RULES, run in node), Blender (the export script's RULE_IMPLEMENTATIONS).

A target that lacks a rule, or whose rule gives other values than Python's on random
frame contexts, fails here. The Blender node formulas of the rules that follow the camera
are checked by rendering (``tests/tonekit/export/test_blender.py``).
"""

from __future__ import annotations

import json
import math
import runpy
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from tonekit.renderer import Camera, Light
from tonekit.renderer.plan import FrameContext
from tonekit.renderer.rules import RULES, RuleError, clip_planes

ROOT = Path(__file__).resolve().parents[2]
LOOK_JS = ROOT / "tonekit" / "export" / "templates" / "look.js"
EXPORTED = sorted(name for name, r in RULES.items() if r.exported)
NODE = shutil.which("node")
needs_node = pytest.mark.skipif(NODE is None, reason="node (nodejs) is not installed")


def random_context(rng: np.random.Generator) -> FrameContext:
    """A camera somewhere around a random box, random lights, time and size."""
    lo = rng.uniform(-3, 1, 3)
    bounds = np.stack([lo, lo + rng.uniform(0.1, 3, 3)])
    centre = bounds.mean(axis=0)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    eye = centre + direction * rng.uniform(2.5, 12) * np.linalg.norm(bounds[1] - bounds[0])
    target = centre + rng.normal(scale=0.2, size=3)
    near, far = clip_planes(eye, target, bounds) if rng.random() < 0.5 else (0.05, 300.0)
    camera = Camera(eye=eye, target=target, up=(0, 1, 0), fov=rng.uniform(15, 90), near=near,
                    far=far)  # fmt: skip
    lights = []
    for _ in range(int(rng.integers(1, 5))):
        shadow = {"shadows": bool(rng.random() < 0.7), "shadow_softness": rng.uniform(0, 4)}
        if rng.random() < 0.5:
            lights.append(Light.directional(rng.normal(size=3), rng.uniform(0.1, 2), **shadow))
        else:
            lights.append(Light.point(rng.normal(scale=4, size=3), rng.uniform(0.1, 2), **shadow))
    if rng.random() < 0.3:  # only point lights: Eq. 2's n is their summed intensity
        lights = [Light.point(rng.normal(scale=4, size=3)) for _ in range(3)]
    size = (int(rng.integers(16, 1024)), int(rng.integers(16, 1024)))
    return FrameContext(camera, bounds, tuple(lights), float(rng.uniform(-5, 40)), size)


def js_context(ctx: FrameContext) -> dict:
    """The context as look.js's frameContext gives it (matrices row-major)."""
    cam = ctx.camera
    w, h = ctx.size
    return {
        "eye": list(cam.eye),
        "forward": list(cam.forward),
        "near": cam.near,
        "far": cam.far,
        "fov": cam.fov,
        "aspect": w / h,
        "view": cam.view_matrix().tolist(),
        "proj": cam.projection_matrix(w / h).tolist(),
        "bounds": ctx.bounds.tolist(),
        "lights": [
            {
                "kind": li.kind,
                "vector": list(li.vector),
                "intensity": li.intensity,
                "shadows": li.shadows,
                "shadow_softness": li.shadow_softness,
            }
            for li in ctx.lights
        ],  # fmt: skip
        "time": ctx.time,
        "size": list(ctx.size),
    }


def rule_args(rng: np.random.Generator, name: str, ctx: FrameContext) -> dict:
    """Arguments as a look gives them: some parameters fixed, the others automatic."""
    depths = ((np.array([[ctx.bounds[i, 0], ctx.bounds[j, 1], ctx.bounds[k, 2]]
               for i in (0, 1) for j in (0, 1) for k in (0, 1)]) - ctx.camera.eye)
              @ np.asarray(ctx.camera.forward))  # fmt: skip
    if name == "depth_range":
        pick = rng.integers(0, 4)
        z0 = float(depths.min()) * 0.9
        return [{}, {"z_min": z0}, {"z_max": float(depths.max()) * 1.1}, {"z_min": z0, "r": 3.5}][
            pick
        ]
    if name == "focus_range":
        return [{}, {"r": 2.0}, {"focus": float(depths.mean())}, {"z_min": 0.05}][
            int(rng.integers(0, 4))
        ]
    if name == "pattern_scale":
        space = ["uv", "object", "screen"][int(rng.integers(0, 3))]
        scale = None if rng.random() < 0.6 else float(rng.uniform(1, 600))
        return {"space": space, "scale": scale, "tam_size": (256, 128 * int(rng.integers(1, 3)))}
    if name == "tone_frames":
        return {"frames": int(rng.integers(1, 30))}
    if name == "shadows":  # the slots of the lights that cast shadows, as the plan gives them
        sizes = (64, 512, 2048, 8192)
        return {"slots": [[i, int(rng.choice(sizes))] for i, li in enumerate(ctx.lights)
                          if li.shadows]}  # fmt: skip
    return {}


def _full_args(name: str, args: dict) -> dict:
    """Python's keyword defaults spelled out (look.json writes every argument)."""
    defaults = {"depth_range": {"z_min": None, "z_max": None, "r": None},
                "focus_range": {"focus": None, "z_min": None, "r": 4.0}}  # fmt: skip
    return {**defaults.get(name, {}), **args}


def run_node(script: str, payload) -> object:
    done = subprocess.run(
        [NODE, "--input-type=module", "-e", script],
        input=json.dumps(payload),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout)


_EVAL = f"""
import {{ RULES, RuleError }} from {json.dumps(LOOK_JS.as_uri())};
import {{ readFileSync }} from "node:fs";
const cases = JSON.parse(readFileSync(0, "utf8"));
const out = cases.map((c) => {{
  try {{
    return {{ value: RULES[c.rule](c.ctx, c.args) }};
  }} catch (e) {{
    if (e instanceof RuleError) return {{ error: e.where, message: e.message }};
    throw e;
  }}
}});
process.stdout.write(JSON.stringify({{ names: Object.keys(RULES), out }}));
"""


def _close(a, b) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and np.allclose(a, b, rtol=1e-9, atol=1e-12)


@needs_node
def test_js_rules_give_pythons_values_on_random_contexts():
    rng = np.random.default_rng(16)
    cases, want = [], []
    for _ in range(150):
        ctx = random_context(rng)
        for name in EXPORTED:
            args = _full_args(name, rule_args(rng, name, ctx))
            try:
                want.append(("value", RULES[name](ctx, **args)))
            except RuleError as exc:
                want.append(("error", exc.where, str(exc)))
            cases.append({"rule": name, "ctx": js_context(ctx), "args": args})
    got = run_node(_EVAL, cases)
    assert set(EXPORTED) <= set(got["names"]), "look.js lacks rules"
    errors = 0
    for case, w, g in zip(cases, want, got["out"], strict=True):
        if w[0] == "error":
            errors += 1
            assert g.get("error") == w[1] and g["message"] == w[2], (case["rule"], w, g)
            continue
        assert "value" in g, (case["rule"], g)
        assert set(g["value"]) == set(w[1]), case["rule"]
        for name, value in w[1].items():
            assert _close(g["value"][name], value), (case["rule"], name, g["value"][name], value)
    assert errors < len(cases) / 4  # mostly valid contexts, a few refused by both


@needs_node
def test_js_and_python_refuse_an_empty_automatic_depth_range_alike():
    ctx = random_context(np.random.default_rng(1))
    behind = ctx.replace(bounds=ctx.bounds + 1e3 * (np.asarray(ctx.camera.eye) - ctx.bounds[0]))
    with pytest.raises(RuleError) as info:
        RULES["depth_range"](behind, z_min=None, z_max=None, r=None)
    got = run_node(_EVAL, [{"rule": "depth_range", "ctx": js_context(behind), "args": {}}])
    assert got["out"][0] == {"error": info.value.where, "message": str(info.value)}


_CLIP = f"""
import {{ clipPlanes }} from {json.dumps(LOOK_JS.as_uri())};
import {{ readFileSync }} from "node:fs";
const cases = JSON.parse(readFileSync(0, "utf8"));
process.stdout.write(JSON.stringify(cases.map((c) => clipPlanes(c.eye, c.target, c.bounds))));
"""


@needs_node
def test_js_clip_planes_are_tonekits():
    rng = np.random.default_rng(3)
    cases = []
    for _ in range(50):
        ctx = random_context(rng)
        cases.append({"eye": list(ctx.camera.eye), "target": list(ctx.camera.target),
                      "bounds": ctx.bounds.tolist()})  # fmt: skip
    got = run_node(_CLIP, cases)
    for c, g in zip(cases, got, strict=True):
        assert _close(g, clip_planes(c["eye"], c["target"], np.array(c["bounds"])))


def _three_module() -> Path | None:
    from tonekit import three_cache

    try:
        root = three_cache.three_dir(install=False)
    except three_cache.ThreeError:
        return None
    path = Path(root) / "build" / "three.module.js"
    return path if path.is_file() else None


_THREE_CAMERA = """
import * as THREE from __THREE__;
import { frameContext } from __LOOK__;
import { readFileSync } from "node:fs";
const cases = JSON.parse(readFileSync(0, "utf8"));
process.stdout.write(JSON.stringify(cases.map((c) => {
  const cam = new THREE.PerspectiveCamera(c.fov, c.size[0] / c.size[1], c.near, c.far);
  cam.position.fromArray(c.eye);
  cam.up.fromArray(c.up);
  cam.lookAt(new THREE.Vector3().fromArray(c.target));
  return frameContext(THREE, cam, c.bounds, [], 0, c.size);
})));
"""


@needs_node
def test_js_frame_context_of_a_three_camera_is_tonekits_camera():
    """look.js reads the camera rule's inputs from three.js's camera: the same matrices,
    eye and look-at vector as tonekit's Camera."""
    three = _three_module()
    if three is None:
        pytest.skip("three.js is not in tonekit's cache (tonekit export --target threejs once)")
    rng = np.random.default_rng(5)
    ctxs = [random_context(rng) for _ in range(30)]
    cases = [{"eye": list(c.camera.eye), "target": list(c.camera.target), "up": [0, 1, 0],
              "fov": c.camera.fov, "near": c.camera.near, "far": c.camera.far,
              "size": list(c.size), "bounds": c.bounds.tolist()} for c in ctxs]  # fmt: skip
    script = _THREE_CAMERA.replace("__THREE__", json.dumps(three.as_uri())).replace(
        "__LOOK__", json.dumps(LOOK_JS.as_uri())
    )
    got = run_node(script, cases)
    for ctx, g in zip(ctxs, got, strict=True):
        want = js_context(ctx)
        for key in ("eye", "forward", "near", "far", "fov"):
            np.testing.assert_allclose(g[key], want[key], rtol=1e-6, atol=1e-9)
        # three.js keeps its matrices in float32: equal to float32 precision
        np.testing.assert_allclose(g["view"], want["view"], rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(g["proj"], want["proj"], rtol=1e-5, atol=1e-5)


def test_every_exported_rule_has_a_blender_implementation_or_a_refusal():
    """The Blender script names, for each exported rule, how it implements it: run when
    the script runs (tonekit's own Python, copied in), node formulas, Blender's own camera,
    or a refusal that the export makes by name."""
    from tonekit.export.blender import TARGET, script_text

    namespace = runpy.run_path(_write_script(script_text()), run_name="tonekit_xtoon")
    impl = namespace["RULE_IMPLEMENTATIONS"]
    assert set(EXPORTED) <= set(impl), set(EXPORTED) - set(impl)
    for name, how in impl.items():
        kind, _, why = how.partition(":")
        assert kind in ("run", "nodes", "native", "refused"), (name, how)
        if kind == "refused":  # a look that needs the rule is refused by the export
            field = why.split()[0]
            assert field in TARGET.refuse, (name, how)
        if kind == "run":  # the copied Python rule is tonekit's own
            assert namespace["RULES"][name].fn.__code__.co_code == RULES[name].fn.__code__.co_code


def _write_script(text: str) -> str:
    import tempfile

    path = Path(tempfile.mkdtemp()) / "tonekit_xtoon.py"
    path.write_text(text)
    return str(path)


def test_rule_table_outputs_are_declared_uniforms():
    from tonekit.renderer.uniforms import UNIFORMS

    for name, rule in RULES.items():
        assert rule.doc, name
        for u in rule.sets:
            assert u in UNIFORMS or u in ("u_ray_x", "u_ray_y"), (name, u)
        assert math.isfinite(len(rule.args))


_BLENDER_CONTEXTS = """
import json, runpy, sys
import bpy
import numpy as np
from mathutils import Matrix

folder, cases = sys.argv[sys.argv.index("--") + 1 :]
x = runpy.run_path(folder + "/tonekit_xtoon.py", run_name="tonekit_xtoon")
look = x["read_look"](__import__("pathlib").Path(folder))
out = []
for case in json.loads(cases):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    objects = x["import_model"](folder + "/model.glb")
    m = Matrix(case["matrix"])
    for obj in objects:
        if obj.parent is None:
            obj.matrix_world = m @ obj.matrix_world
    bpy.context.view_layer.update()
    bounds = x["selected_bounds"](objects)
    context = x["run_context"](look, bounds=bounds, lights=case["lights"], time=case["time"])
    inputs = {name: list(v) if hasattr(v, "__len__") else v
              for name, _kind, v in x["look_inputs"](look, context)}
    out.append({"bounds": bounds.tolist(), "inputs": inputs})
print("RESULT" + json.dumps(out))
"""


def _blender_python() -> Path | None:
    import os

    python = os.environ.get("TONEKIT_BLENDER_PYTHON") or str(ROOT / ".venv-blender/bin/python")
    return Path(python) if Path(python).is_file() else None


@pytest.mark.blender
@pytest.mark.slow
def test_blender_run_rules_give_pythons_values_on_random_contexts(tmp_path):
    """The rules the Blender script evaluates when it runs (shape bounds, lights, the
    animated texture's frames), on the exported model moved, turned and scaled in Blender at
    random, with random lights and times: the group's inputs are tonekit's values for the
    same frame (bounds from the meshes' vertices, turned into Blender's axes)."""
    python = _blender_python()
    if python is None:
        pytest.skip("no bpy: .venv-blender or TONEKIT_BLENDER_PYTHON")
    from tonekit.renderer.plan import FrameContext as Ctx

    from tonekit.export import export_look

    out = export_look(tmp_path / "look", target="blender", preset="dissolve", size=(32, 32),
                      model="builtin:spot",
                      changes={"look.x_source": "lambert_sum", "look.shape": "ellipsoid",
                               "look.shape_amount": 0.5})  # fmt: skip
    look = json.loads((out / "look.json").read_text())
    ns = runpy.run_path(_write_script((out / "tonekit_xtoon.py").read_text()),
                        run_name="tonekit_xtoon")  # fmt: skip
    to_b, from_b = ns["to_blender"], ns["from_blender"]
    rng = np.random.default_rng(11)
    cases = []
    for _ in range(6):
        angle = rng.uniform(0, 2 * np.pi)
        c, s = np.cos(angle), np.sin(angle)
        k = rng.uniform(0.3, 3.0)
        m = np.array([[c * k, -s * k, 0, rng.uniform(-3, 3)], [s * k, c * k, 0, rng.uniform(-3, 3)],
                      [0, 0, k, rng.uniform(-3, 3)], [0, 0, 0, 1]])  # fmt: skip
        d = rng.normal(size=3)
        lights = [
            {"kind": "point", "vector": list(rng.normal(scale=3, size=3)), "intensity": 0.7},
            {"kind": "directional", "vector": list(d / np.linalg.norm(d)), "intensity": 1.2},
        ]  # as scene.json holds them: directions of unit length
        cases.append({"matrix": m.tolist(), "lights": lights, "time": float(rng.uniform(0, 30))})
    script = tmp_path / "contexts.py"
    script.write_text(_BLENDER_CONTEXTS)
    done = subprocess.run([str(python), str(script), "--", str(out), json.dumps(cases)],
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    got = json.loads(done.stdout.split("RESULT", 1)[1].splitlines()[0])
    from tonekit.export.gltf import accessor_array, read_glb

    doc, blob = read_glb((out / "model.glb").read_bytes())
    verts = np.concatenate([accessor_array(doc, blob, mesh["primitives"][0]["attributes"]
                            ["POSITION"]) for mesh in doc["meshes"]])  # fmt: skip
    for case, g in zip(cases, got, strict=True):
        m = np.array(case["matrix"])
        world = np.array([from_b(m[:3, :3] @ to_b(v) + m[:3, 3]) for v in verts])
        bounds = np.stack([world.min(0), world.max(0)])
        np.testing.assert_allclose(g["bounds"], bounds, rtol=1e-5, atol=1e-5)
        lights = tuple(Light(li["kind"], li["vector"], li["intensity"]) for li in case["lights"])
        ctx = Ctx(None, bounds, lights, case["time"], (32, 32))
        shape = RULES["shape_bounds"](ctx)
        lit = RULES["lights"](ctx)
        frames = RULES["tone_frames"](ctx, frames=look["tone"]["frames"])
        inp = g["inputs"]
        np.testing.assert_allclose(inp["Shape Center"], to_b(shape["u_shape_center"]), rtol=1e-5,
                                   atol=1e-5)  # fmt: skip
        a = shape["u_shape_inv_axes2"]
        np.testing.assert_allclose(inp["Shape Inv Axes2"], [a[0], a[2], a[1]], rtol=1e-4)
        for i, li in enumerate(lit["u_lights"]):
            np.testing.assert_allclose(inp[f"Light {i}"], to_b(li), rtol=1e-6, atol=1e-6)
            assert inp[f"Light {i} W"] == li[3]
            assert inp[f"Light {i} Weight"] == pytest.approx(lit["u_light_weights"][i])
        np.testing.assert_allclose([inp["Frame A"], inp["Frame B"], inp["Frame Mix"]],
                                   frames["u_tone_frames"], rtol=1e-6, atol=1e-6)  # fmt: skip
