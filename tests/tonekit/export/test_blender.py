"""The Blender target: ``tonekit_xtoon.py`` and the look it builds.

Fast tests (no Blender): the files written, the refusals by field name, and the script's
pure helpers (axis turn, texel centres, camera matrix, group inputs), run from the
template without ``bpy``. Tests marked ``blender`` run the exported script in Blender
(the ``bpy`` module of ``.venv-blender``, or ``TONEKIT_BLENDER_PYTHON``, or a ``blender``
binary in ``TONEKIT_BLENDER``): import ``model.glb``, set ``scene.json``'s camera, render
with Cycles and compare with tonekit's own render of the same scene.
"""

from __future__ import annotations

import json
import os
import runpy
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

sys.path.insert(0, str(Path(__file__).parent))

from export_helpers import (  # noqa: E402
    LOOKS,
    difference,
    record,
    reference,
    scene_for,
    seen,
    side_by_side,
)

from tonekit.export import MANIFEST, ExportError, export_look, export_scene  # noqa: E402
from tonekit.export.blender import PASSES_SCRIPT, SCRIPT, TEMPLATE  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
ARTIFACTS = ROOT / "out" / "test-artifacts" / "export"
#: The issue's bound for Blender: mean |difference| over interior covered pixels, in 1/255.
MEAN_MAX = 4.0
#: The same at pixel centres (no antialiasing of the tone bands on either side): a
#: formula check, measured at most 0.2/255 with Blender 5.0.1.
SWEEP_MEAN_MAX = 1.0
#: Interior: covered pixels more than 2 px inside the silhouette.
ERODE_PX = 2
SIZE = (256, 256)
SAMPLES = 16
#: The looks rendered in Blender: the issue's three; texture blending (the object's base
#: colour wired into the group); two point lights' Eq. 2 direction; an animated texture
#: between two frames with alpha 'front' over a transparent film.
BLENDER_LOOKS = (
    "classic_toon",
    "depth_lod",
    "orientation_ghost",
    "texture_blend",
    "light_direction",
    "dissolve_animated",
)


@pytest.fixture(scope="module")
def xtoon(tmp_path_factory):
    """The script's functions, run as exported (tonekit's rules copied in) as plain Python
    (no ``bpy``)."""
    from tonekit.export.blender import script_text

    path = tmp_path_factory.mktemp("script") / SCRIPT
    path.write_text(script_text())
    return runpy.run_path(str(path), run_name="tonekit_xtoon")


def _export(tmp_path, name="look", **kwargs) -> Path:
    kwargs.setdefault("size", (32, 32))
    return export_look(tmp_path / name, target="blender", **kwargs)


# ------------------------------------------------------------------------ fast tests
def test_files_written(tmp_path):
    out = _export(tmp_path, preset="classic_toon")
    names = {p.name for p in out.iterdir()}
    assert names == {"look.json", "scene.json", "tone.png", "model.glb", "README.md", SCRIPT,
                     PASSES_SCRIPT, MANIFEST}  # fmt: skip
    text = (out / SCRIPT).read_text()
    compile(text, SCRIPT, "exec")  # valid Python for Blender's interpreter
    assert "@" + "TONEKIT_VERSION@" not in text and "@" + "PRESET@" not in text
    assert "classic_toon" in text.splitlines()[0]
    readme = (out / "README.md").read_text()
    assert "$" not in readme.replace("$$", "")  # every template field filled in
    assert "tonekit_xtoon.py" in readme and "32x32" in readme
    for field in ("per_vertex", "naive", "layered", "pattern_space", "outline"):
        assert field in readme, field


REFUSED = [
    ("classic_toon", {"look.per_vertex": True}, "look.per_vertex"),
    ("half_transparent", {"look.alpha": "naive"}, "look.alpha"),
    ("half_transparent", {"look.alpha": "layered"}, "look.alpha"),
    ("hatching_tam", {}, "look.pattern_space"),
    ("classic_toon", {"look.outline": True}, "look.outline"),
    ("classic_toon", {"look.background": [1.0, 1.0, 1.0, 0.5]}, "look.background"),
]


@pytest.mark.parametrize(
    ("preset", "changes", "key"), REFUSED, ids=[r[2] + str(i) for i, r in enumerate(REFUSED)]
)
def test_refused_by_name(tmp_path, preset, changes, key):
    with pytest.raises(ExportError) as info:
        _export(tmp_path, preset=preset, changes=changes)
    assert info.value.key == key
    assert "blender" in str(info.value)
    assert not (tmp_path / "look").exists()  # nothing written, not even a part
    assert not list(tmp_path.iterdir())


SOURCES = (
    [
        {"look.x_source": x}
        for x in (
            "lambert",
            "lambert_sum",
            "half_lambert",
            "light_direction_key",
            "light_direction_normal",
        )
    ]
    + [
        {"look.detail_source": d, "look.params": p}
        for d, p in (
            ("depth", {}),
            ("focus", {}),
            ("orientation", {"r": 2.0}),
            ("highlight", {"s": 16.0}),
            ("highlight", {"s": 8.0, "highlight_model": "blinn"}),
            ("angle", {}),
            ("light_direction", {"r": 1.0}),
        )
    ]
    + [
        {"look.shape": s, "look.shape_amount": 0.5, "look.shape_detail": True}
        for s in ("sphere", "ellipsoid", "smooth")
    ]
    + [{"look.alpha": "front", "look.background": [1.0, 1.0, 1.0, 0.0]}, {"look.blend": True}]
)


@pytest.mark.parametrize("changes", SOURCES, ids=lambda c: "-".join(map(str, c.values()))[:40])
def test_sources_with_node_formulas_export(tmp_path, xtoon, changes):
    # angle_fade has no detail parameters of its own, so each detail source keeps its own.
    out = _export(tmp_path, preset="angle_fade", model="builtin:sphere", changes=changes)
    look = json.loads((out / "look.json").read_text())
    names = [name for name, _kind, _value in xtoon["look_inputs"](look)]
    assert len(names) == len(set(names))
    for field, define in (("x_source", "X_SOURCE_"), ("detail_source", "D_SOURCE_")):
        assert define + xtoon["source"](look, field).upper() in look["defines"]
    shape = xtoon["source"](look, "shape")
    assert shape is None or "SHAPE_" + shape.upper() in look["defines"]


def test_script_doctests():
    import doctest
    import types

    from tonekit.export.blender import script_text

    module = types.ModuleType("tonekit_xtoon")
    sys.modules["tonekit_xtoon"] = module  # as Blender runs a script: a module
    try:
        exec(compile(script_text(), str(TEMPLATE), "exec"), module.__dict__)
        result = doctest.testmod(module)
    finally:
        del sys.modules["tonekit_xtoon"]
    assert result.attempted >= 8 and result.failed == 0


def test_to_blender_is_the_gltf_importers_turn(xtoon):
    # glTF y up -> Blender z up: x stays, y becomes z, z becomes -y (a rotation, det +1).
    m = np.array([xtoon["to_blender"](e) for e in np.eye(3)]).T
    assert np.allclose(m, [[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    assert np.isclose(np.linalg.det(m), 1.0)


@pytest.mark.parametrize(("width", "height", "frames"), [(256, 16, 1), (7, 5, 3), (2, 2, 24)])
def test_tone_layout_hits_texel_centres(xtoon, width, height, frames):
    lay = xtoon["tone_layout"](width, height, frames)
    total = height * frames
    for k in range(frames):
        for r in range(height):
            v = r * lay["v_step"] + lay["v_offset"] + k * lay["v_frame"]
            # tone.png row k*height + r from the top is Blender's row total-1-(...) from the
            # bottom; its centre is half a texel above that row's lower edge.
            assert v * total == pytest.approx(total - 1 - (k * height + r) + 0.5)
    for c in range(width):
        assert (c * lay["u_step"] + lay["u_offset"]) * width == pytest.approx(c + 0.5)


def test_camera_matrix_looks_at_the_target(xtoon):
    eye, target, up = (1.0, 2.0, 3.0), (0.0, 0.5, -1.0), (0.0, 1.0, 0.0)
    m = np.array(xtoon["camera_matrix"](eye, target, up))
    rot = m[:3, :3]
    assert np.allclose(rot.T @ rot, np.eye(3)) and np.isclose(np.linalg.det(rot), 1.0)
    turn = np.array([xtoon["to_blender"](e) for e in np.eye(3)]).T
    forward = turn @ (np.subtract(target, eye) / np.linalg.norm(np.subtract(target, eye)))
    assert np.allclose(m[:3, 3], turn @ eye)
    assert np.allclose(-rot[:, 2], forward)  # a Blender camera looks down its local -Z
    assert np.dot(rot[:, 1], turn @ up) > 0  # and its local +Y is up
    with pytest.raises(ValueError, match="parallel"):
        xtoon["camera_matrix"](eye, (1.0, 5.0, 3.0), up)


def test_look_inputs_are_look_json_values(tmp_path, xtoon):
    """Fixed parameters are look.json's values; an automatic depth range is computed by
    the group's nodes from the bounds and the camera, so its inputs are those."""
    fixed = _export(tmp_path, "fixed", preset="xtoon_lod",
                    changes={"look.params": {"z_min": 2.0, "r": 3.0}})  # fmt: skip
    look = json.loads((fixed / "look.json").read_text())
    inputs = {name: value for name, _kind, value in xtoon["look_inputs"](look)}
    u = {k: v["value"] for k, v in look["uniforms"].items()}
    assert inputs["z_min"] == u["u_z_min"] == 2.0 and inputs["log r"] == u["u_log_r"]
    assert inputs["Key Light"] == xtoon["to_blender"](u["u_key_light"])
    assert inputs["Key Light W"] == u["u_key_light"][3]
    assert "c" not in inputs and "Base Color" not in inputs  # only what the look reads
    auto = json.loads((_export(tmp_path, "auto", preset="xtoon_lod") / "look.json").read_text())
    inputs = {name: value for name, _kind, value in xtoon["look_inputs"](auto)}
    assert "z_min" not in inputs and "log r" not in inputs
    lo, hi = xtoon["blender_bounds"](auto["context"]["bounds"])
    assert inputs["Bounds Min"] == lo and inputs["Bounds Max"] == hi
    assert inputs["Near"] == auto["context"]["camera"]["near"]


def test_a_positional_blend_is_refused_with_the_open_hint(xtoon):
    for argv in (
        ["tonekit_xtoon.py", "scene.blend"],
        ["blender", "-b", "--python", SCRIPT, "--", "--render", "a.png", "x.blend"],
    ):
        with pytest.raises(SystemExit, match=r"--open .*\.blend") as info:
            xtoon["parse_args"](argv)
        assert "would be ignored" in str(info.value)
    args = xtoon["parse_args"](["tonekit_xtoon.py", "--open", "scene.blend", "--render", "o.png"])
    assert args.open == Path("scene.blend") and args.render == Path("o.png")
    # Blender's own command line opened the file before the script: not ours to refuse
    assert xtoon["parse_args"](["blender", "scene.blend", "--python", SCRIPT]).open is None


def test_cli_reads_only_after_the_double_dash(xtoon):
    parse = xtoon["parse_args"]
    blender_own = ["blender", "-b", "--python", SCRIPT]
    assert parse(blender_own).render is None  # Blender's own options are not ours
    args = parse([*blender_own, "--", "--render", "a.png", "--samples", "4"])
    assert (args.render, args.samples, args.engine) == (Path("a.png"), 4, "cycles")


# ------------------------------------------------------------------- Blender tests
def _blender() -> list[str] | None:
    """How to run a Python file in Blender: ``[..., file, "--", args]`` follows."""
    binary = os.environ.get("TONEKIT_BLENDER")
    if binary:
        return [binary, "-b", "--factory-startup", "--python"]
    python = os.environ.get("TONEKIT_BLENDER_PYTHON") or str(ROOT / ".venv-blender/bin/python")
    return [python] if Path(python).is_file() else None


def _run_blender(script: Path, *args: str, timeout: float = 600) -> str:
    command = _blender()
    if command is None:
        pytest.skip(
            "no Blender: pip install bpy into .venv-blender (python3.11 -m venv .venv-blender "
            "&& .venv-blender/bin/pip install bpy 'numpy<2'), or set TONEKIT_BLENDER_PYTHON "
            "or TONEKIT_BLENDER (a blender binary)"
        )
    done = subprocess.run(
        [*command, str(script), "--", *args], capture_output=True, text=True, timeout=timeout
    )
    assert done.returncode == 0, f"Blender failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def _interior(coverage: np.ndarray) -> np.ndarray:
    return ndimage.binary_erosion(coverage, structure=np.ones((3, 3), bool), iterations=ERODE_PX)


@pytest.mark.blender
@pytest.mark.gl
@pytest.mark.slow
@pytest.mark.parametrize("name", BLENDER_LOOKS)
def test_cycles_render_matches_tonekit(tmp_path, name):
    from tonekit import io

    scene = scene_for(name, size=SIZE)
    out = export_scene(scene, tmp_path / name, target="blender")
    png = tmp_path / "blender.png"
    start = time.perf_counter()
    _run_blender(
        out / SCRIPT,
        "--import",
        str(out / "model.glb"),
        "--camera",
        str(out / "scene.json"),
        "--render",
        str(png),
        "--samples",
        str(SAMPLES),
    )
    seconds = time.perf_counter() - start
    ref, coverage = reference(scene)
    image = io.read_image(png)
    assert image.shape == ref.shape
    stats = difference(image, ref, _interior(coverage))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    side_by_side(
        ARTIFACTS / f"blender-{name}.png",
        ref,
        image,
        np.clip(np.abs(seen(image) - seen(ref)) * 8.0, 0.0, 1.0),
    )
    record(
        ARTIFACTS / "blender.json",
        name,
        {**stats, "blender_seconds": round(seconds, 2), "preset": LOOKS[name][0]},
    )
    assert stats["mean"] <= MEAN_MAX, stats


#: Point lights of unequal intensity: the key light's position, Eq. 2's S and n, the sum.
TWO_POINT_LIGHTS = {
    "lights": [
        {"kind": "point", "position": [-2.5, 1.0, 2.0], "space": "view", "intensity": 1.0},
        {"kind": "point", "position": [1.5, 2.5, 1.0], "space": "view", "intensity": 0.5},
    ]
}
_SWEEP = """
import runpy, sys

for folder in sys.argv[sys.argv.index("--") + 1 :]:
    main = runpy.run_path(folder + "/tonekit_xtoon.py", run_name="tonekit_xtoon")["main"]
    main(["tonekit_xtoon.py", "--", "--import", folder + "/model.glb", "--camera",
          folder + "/scene.json", "--render", folder + "/blender.png", "--samples", "4",
          "--pixel-filter", "gaussian", "--filter-width", "0.01"])
"""


@pytest.mark.blender
@pytest.mark.gl
@pytest.mark.slow
def test_every_node_formula_renders_as_tonekit(tmp_path):
    """Every x and D source, shape, alpha front and blending, on a sphere, one Blender run.

    Samples at the pixel centres (a tiny Gaussian filter), as tonekit shades a pixel, so
    the bound holds on a small image where band edges are many of the pixels.
    """
    from tonekit.renderer import Renderer

    from tonekit import io
    from tonekit.presets import load_preset
    from tonekit.scene import load_scene, render_scene

    scenes = {}
    for i, changes in enumerate(SOURCES):
        chosen = load_preset("angle_fade").override({**TWO_POINT_LIGHTS, **changes})
        scenes[i] = load_scene(chosen, model="builtin:sphere", size=(96, 96))
        export_scene(scenes[i], tmp_path / str(i), target="blender")
    sweep = tmp_path / "sweep.py"
    sweep.write_text(_SWEEP)
    _run_blender(sweep, *(str(tmp_path / str(i)) for i in scenes))
    worst = {}
    with Renderer(size=(96, 96)) as r:
        for i, scene in scenes.items():
            f = render_scene(r, scene, aovs=True)
            image = io.read_image(tmp_path / str(i) / "blender.png")
            stats = difference(image, f.color, _interior(f.aovs["coverage"] > 0.5))
            worst["-".join(map(str, SOURCES[i].values()))] = round(stats["mean"], 3)
    record(ARTIFACTS / "blender.json", "sweep", worst)
    assert max(worst.values()) <= SWEEP_MEAN_MAX, worst


_SELECTED = """
import json, runpy, sys
import bpy

folder = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=folder + "/model.glb")
imported = [o.name for o in bpy.context.selected_objects]
bpy.ops.object.camera_add(location=(0, -8, 1))
bpy.context.scene.camera = bpy.context.active_object
bpy.ops.mesh.primitive_cube_add()  # selected now, the model not: only the cube gets it
cube = bpy.context.active_object
bpy.data.objects[imported[0]].select_set(False)
sys.argv = [folder + "/tonekit_xtoon.py"]  # as `blender --python`: no options
for _ in range(2):  # running it twice updates, does not stack copies
    runpy.run_path(folder + "/tonekit_xtoon.py", run_name="__main__")
group = bpy.data.node_groups["tonekit X-Toon"]
node = next(n for n in cube.active_material.node_tree.nodes if n.bl_idname == "ShaderNodeGroup")
out = next(n for n in cube.active_material.node_tree.nodes
           if n.bl_idname == "ShaderNodeOutputMaterial")
print("RESULT" + json.dumps({
    "cube": cube.active_material.name,
    "model": [m.name for m in bpy.data.objects[imported[0]].data.materials],
    "materials": sorted(m.name for m in bpy.data.materials),
    "group_outputs": [s.name for s in group.interface.items_tree if s.in_out == "OUTPUT"],
    "surface_from": out.inputs["Surface"].links[0].from_node.name == node.name,
    "bounds": [list(node.inputs["Bounds Min"].default_value),
               list(node.inputs["Bounds Max"].default_value)],
    "drivers": [d.data_path for d in cube.active_material.node_tree.animation_data.drivers],
    "near": node.inputs["Near"].default_value,
}))
"""


@pytest.mark.blender
@pytest.mark.slow
def test_script_gives_the_selected_objects_the_look(tmp_path):
    out = _export(tmp_path, preset="xtoon_lod")
    snippet = tmp_path / "selected.py"
    snippet.write_text(_SELECTED)
    stdout = _run_blender(snippet, str(out))
    result = json.loads(stdout.split("RESULT", 1)[1].splitlines()[0])
    assert result["cube"] == "tonekit (tonekit X-Toon)"  # the cube had no material
    assert all("tonekit X-Toon" not in m for m in result["model"])  # not selected: untouched
    assert result["materials"].count("tonekit (tonekit X-Toon)") == 1
    assert result["group_outputs"] == ["Shader", "Color", "Alpha", "x", "D"]
    assert result["surface_from"]
    # The automatic depth range reads the selected cube's bounds (Blender's default cube:
    # 2 units wide at the origin), not the exported model's; its near plane is driven.
    np.testing.assert_allclose(result["bounds"], [[-1, -1, -1], [1, 1, 1]], atol=1e-6)
    assert any(path.endswith("default_value") and "inputs" in path for path in result["drivers"])
    assert result["near"] == pytest.approx(0.1)  # the camera's clip start, Blender's default


def _moved_camera(scene, factor: float, *, turn_deg: float = 0.0):
    """The scene's camera ``factor`` times farther from its target (the model's centre),
    turned by ``turn_deg`` about the up axis, with tonekit's automatic clip planes."""
    from tonekit.presets._lights import rotation
    from tonekit.scene import frame_camera

    cam = scene.camera
    offset = rotation(cam.up, turn_deg) @ (np.asarray(cam.eye) - np.asarray(cam.target))
    eye = np.asarray(cam.target) + factor * offset
    return frame_camera(scene.bounds, scene.size, eye=tuple(eye), target=cam.target,
                        up=cam.up, fov=cam.fov)  # fmt: skip


_MAKE_BLEND = """
import json, runpy, sys
import bpy

folder, blend, camera = sys.argv[sys.argv.index("--") + 1 :]
x = runpy.run_path(folder + "/tonekit_xtoon.py", run_name="tonekit_xtoon")
x["import_model"](folder + "/model.glb")   # an empty scene holding the model, selected
x["set_camera"](json.loads(camera))
bpy.ops.wm.save_as_mainfile(filepath=blend)
"""


@pytest.mark.blender
@pytest.mark.gl
@pytest.mark.slow
def test_open_blend_with_its_camera_farther_matches_tonekit_there(tmp_path):
    """The script run with --open on a .blend whose camera sits 1.8 times farther than the
    export's: the depth range follows that camera (the group's node formulas), so Cycles
    draws what tonekit renders there."""
    import dataclasses

    from tonekit import io

    scene = scene_for("depth_lod", size=SIZE)
    out = export_scene(scene, tmp_path / "look", target="blender")
    moved = _moved_camera(scene, 1.8)
    cam = {"eye": list(moved.eye), "target": list(moved.target), "up": list(moved.up),
           "fov": moved.fov, "near": moved.near, "far": moved.far}  # fmt: skip
    camera = {"size": list(SIZE), "camera": cam}
    maker = tmp_path / "make_blend.py"
    maker.write_text(_MAKE_BLEND)
    blend = tmp_path / "moved.blend"
    _run_blender(maker, str(out), str(blend), json.dumps(camera))
    png = tmp_path / "blender.png"
    _run_blender(out / SCRIPT, "--open", str(blend), "--render", str(png), "--samples",
                 str(SAMPLES))  # fmt: skip
    ref, coverage = reference(dataclasses.replace(scene, camera=moved))
    image = io.read_image(png)
    stats = difference(image, ref, _interior(coverage))
    side_by_side(ARTIFACTS / "blender-open-moved.png", ref, image,
                 np.clip(np.abs(seen(image) - seen(ref)) * 8.0, 0.0, 1.0))  # fmt: skip
    # The control: tonekit there with the export's depth range frozen (what the script
    # gave before the plan) is another image.
    p = scene.settings.look.replace(
        params={
            "z_min": json.loads((out / "look.json").read_text())["params"]["z_min"],
            "z_max": json.loads((out / "look.json").read_text())["params"]["z_max"],
        }
    )
    frozen_scene = dataclasses.replace(
        scene, camera=moved, settings=dataclasses.replace(scene.settings, look=p)
    )
    frozen = difference(image, reference(frozen_scene)[0], _interior(coverage))
    record(ARTIFACTS / "blender.json", "open_moved_1.8x", {**stats, "frozen_mean": frozen["mean"]})
    assert stats["mean"] <= MEAN_MAX, stats
    assert frozen["mean"] > 2 * stats["mean"], (frozen, stats)


_AOV_SWEEP = """
import json, runpy, sys
import bpy

args = sys.argv[sys.argv.index("--") + 1 :]
for folder in args:
    x = runpy.run_path(folder + "/tonekit_xtoon.py", run_name="tonekit_xtoon")
    x["main"](["tonekit_xtoon.py", "--import", folder + "/model.glb", "--camera",
               folder + "/moved.json"])
    layer = bpy.context.view_layer
    for name in ("tk_x", "tk_D"):
        aov = layer.aovs.add()
        aov.name, aov.type = name, "VALUE"
    for mat in bpy.data.materials:
        tree = mat.node_tree
        group = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeGroup"), None)
        if group is None:
            continue
        for name, out in (("tk_x", "x"), ("tk_D", "D")):
            node = tree.nodes.new("ShaderNodeOutputAOV")
            node.aov_name = name
            tree.links.new(group.outputs[out], node.inputs["Value"])
    x["set_render"]("cycles", 4, "gaussian", 0.01)  # samples at the pixel centres
    im = bpy.context.scene.render.image_settings
    im.media_type = "MULTI_LAYER_IMAGE"
    im.file_format, im.color_depth = "OPEN_EXR_MULTILAYER", "32"
    bpy.context.scene.render.filepath = folder + "/aov.exr"
    bpy.ops.render.render(write_still=True)
"""


@pytest.mark.blender
@pytest.mark.gl
@pytest.mark.slow
def test_blender_x_and_D_of_every_source_are_tonekits_aovs(tmp_path):
    """Every x and every D source of the source tables: the group's x and D outputs, as
    Cycles AOVs at pixel centres, against tonekit's x and D AOVs, seen by a camera other
    than the export's (so the rules the nodes compute follow it)."""
    from tonekit.renderer import Renderer
    from tonekit.renderer.sources import DETAIL_SOURCE_TABLE, X_SOURCE_TABLE

    from tonekit.io.layers import read_layers
    from tonekit.presets import load_preset
    from tonekit.scene import load_scene, render_scene

    size = (64, 64)
    cases = {f"x-{s.name}": {"look.x_source": s.name} for s in X_SOURCE_TABLE}
    cases |= {f"D-{s.name}": {"look.detail_source": s.name} for s in DETAIL_SOURCE_TABLE}
    # the other branches of the rules the nodes compute: some parameters fixed
    fixed = {
        "depth": ({"z_min": 3.0}, {"z_max": 9.0}, {"z_min": 3.0, "r": 2.5}),
        "focus": ({"focus": 5.0}, {"z_min": 0.4}, {"focus": 5.0, "z_min": 0.3}),
    }
    for source, variants in fixed.items():
        for params in variants:  # (Blender 5 reads braces in a render path: plain names)
            name = f"D-{source}-" + "-".join(f"{k}{v:g}" for k, v in params.items())
            cases[name] = {"look.detail_source": source, "look.params": params}
    scenes = {}
    for name, changes in cases.items():
        # opaque: Cycles adds up the AOVs of every transparent layer a ray passes
        chosen = load_preset("angle_fade").override(
            {**TWO_POINT_LIGHTS, **changes, "look.alpha": "opaque"}
        )
        scene = load_scene(chosen, model="builtin:spot", size=size)
        folder = export_scene(scene, tmp_path / name, target="blender")
        moved = _moved_camera(scene, 1.35, turn_deg=25.0)
        cam = {
            "eye": list(moved.eye),
            "target": list(moved.target),
            "up": list(moved.up),
            "fov": moved.fov,
        }  # no near / far: the script fits them by tonekit's rule
        data = {"size": list(size), "camera": cam, "lights": json.loads(
            (folder / "scene.json").read_text())["lights"], "time": scene.time}  # fmt: skip
        (folder / "moved.json").write_text(json.dumps(data))
        scenes[name] = (folder, scene, moved)
    sweep = tmp_path / "aov_sweep.py"
    sweep.write_text(_AOV_SWEEP)
    _run_blender(sweep, *(str(f) for f, _, _ in scenes.values()))
    worst = {}
    import dataclasses

    with Renderer(size=size) as r:
        for name, (folder, scene, moved) in scenes.items():
            f = render_scene(r, dataclasses.replace(scene, camera=moved), aovs=True)
            channels, _ = read_layers(folder / "aov.exr")
            mask = _interior(f.aovs["coverage"] > 0.5)
            err = {}
            for aov in ("x", "D"):
                key = next(k for k in channels if k.split(".")[-2:-1] == [f"tk_{aov}"]
                           or k.endswith(f"tk_{aov}.X") or k.endswith(f"tk_{aov}.V"))  # fmt: skip
                got = channels[key]
                diff = np.abs(got - f.aovs[aov])[mask]
                err[aov] = (float(diff.mean()), float(np.percentile(diff, 99)))
            worst[name] = err
    record(ARTIFACTS / "blender.json", "x_D_aovs", worst)
    for name, err in worst.items():
        for aov, (mean, p99) in err.items():
            assert mean <= 5e-4 and p99 <= 5e-3, (name, aov, mean, p99)


# ----------------------------------------------------------------------------- scenes
#: Spot (depth LOD), a back-lit ball and a cel ground, each moved and turned: what the
#: Blender target draws of a scene (no shadows, no art map: it refuses both).
BLENDER_SCENE = """
[camera]
eye = [-1.5, 2.4, -4.5]
target = [0.0, 0.35, 0.0]
[[objects]]
name = "spot"
model = "builtin:spot"
preset = "xtoon_lod"
translate = [-0.4, 0.737, 0.2]
rotate_deg = [0.0, 20.0, 0.0]
[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "xtoon_backlight"
translate = [0.9, 0.45, -0.4]
scale = 0.45
[[objects]]
name = "ground"
model = "builtin:plane"
preset = "classic_toon"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 3.0
[[lights]]
direction = [0.9, 1.1, -0.5]
[render]
size = [256, 256]
"""


def test_a_scenes_shadows_are_refused_by_name_saying_why(tmp_path):
    from export_helpers import loaded_scene

    with pytest.raises(ExportError) as info:
        export_scene(loaded_scene("point_front", size=(32, 24)), tmp_path / "b", target="blender")
    assert info.value.key == "lights[0].shadows"
    assert "visibility" in info.value.reason and "Shader to RGB" in info.value.reason
    assert not (tmp_path / "b").exists()


def test_a_scenes_looks_are_refused_by_their_key(tmp_path):
    from tonekit.scenes import SceneFile

    scene = SceneFile.from_text("""
[[objects]]
name = "ball"
model = "builtin:sphere"
[[objects]]
name = "ring"
model = "builtin:torus"
preset = "hologram"
[objects.look]
alpha = "layered"
""").load(size=(32, 24))
    with pytest.raises(ExportError) as info:
        export_scene(scene, tmp_path / "b", target="blender")
    assert info.value.key == "objects[1].look.alpha"


def test_a_scene_export_has_a_look_per_part(tmp_path, xtoon):
    from tonekit.scenes import SceneFile

    loaded = SceneFile.from_text(BLENDER_SCENE).load(size=(32, 32))
    out = export_scene(loaded, tmp_path / "b", target="blender")
    look = json.loads((out / "look.json").read_text())
    looks = xtoon["part_looks"](look)
    assert set(looks) == {"spot", "ball", "ground"} == set(look["parts"])
    for name, part_look in looks.items():
        assert xtoon["group_name"](part_look) == f"tonekit X-Toon {name}"
        assert (out / part_look["tone"].get("file", part_look["tone"].get("data"))).is_file()
        inputs = dict((n, v) for n, _, v in xtoon["look_inputs"](part_look))
        assert inputs  # the group's inputs: the part's own values
    # the shape's bounds rule reads the part's own bounds, the depth range the scene's
    ctx = xtoon["run_context"](looks["spot"])
    np.testing.assert_allclose(ctx.objects["spot"], look["parts"]["spot"]["bounds"])
    np.testing.assert_allclose(ctx.bounds, look["context"]["bounds"])


@pytest.mark.blender
@pytest.mark.gl
@pytest.mark.slow
def test_a_scene_in_cycles_has_each_objects_look_and_matches_tonekit(tmp_path):
    """Spot (depth LOD) and a cel ground, each with its own material and node group, moved
    and turned by their glTF nodes: Cycles against tonekit render (shadows off: refused)."""
    from tonekit import io
    from tonekit.scenes import SceneFile

    loaded = SceneFile.from_text(BLENDER_SCENE).load()
    out = export_scene(loaded, tmp_path / "scene", target="blender")
    png = tmp_path / "blender.png"
    log = _run_blender(out / SCRIPT, "--import", str(out / "model.glb"), "--camera",
                       str(out / "scene.json"), "--render", str(png), "--samples",
                       str(SAMPLES))  # fmt: skip
    assert "3 node groups" in log and "3 material(s)" in log, log[-2000:]
    from export_helpers import scene_reference

    ref, coverage = scene_reference(loaded)
    image = io.read_image(png)
    stats = difference(image, ref, _interior(coverage))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    side_by_side(ARTIFACTS / "blender-scene.png", ref, image,
                 np.clip(np.abs(seen(image) - seen(ref)) * 8.0, 0.0, 1.0))  # fmt: skip
    record(ARTIFACTS / "blender.json", "scene_spot_ball_ground", stats)
    assert stats["mean"] <= MEAN_MAX, stats
