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
def xtoon():
    """The script's functions, run from the template as plain Python (no ``bpy``)."""
    return runpy.run_path(str(TEMPLATE), run_name="tonekit_xtoon")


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

    module = types.ModuleType("tonekit_xtoon")
    exec(compile(TEMPLATE.read_text(), str(TEMPLATE), "exec"), module.__dict__)
    result = doctest.testmod(module)
    assert result.attempted >= 6 and result.failed == 0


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
    out = _export(tmp_path, preset="xtoon_lod")
    look = json.loads((out / "look.json").read_text())
    inputs = {name: value for name, _kind, value in xtoon["look_inputs"](look)}
    u = {k: v["value"] for k, v in look["uniforms"].items()}
    assert inputs["z_min"] == u["u_z_min"] and inputs["log r"] == u["u_log_r"]
    assert inputs["Key Light"] == xtoon["to_blender"](u["u_key_light"])
    assert inputs["Key Light W"] == u["u_key_light"][3]
    assert "c" not in inputs and "Base Color" not in inputs  # only what the look reads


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
    "z_min": node.inputs["z_min"].default_value,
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
    look = json.loads((out / "look.json").read_text())
    assert result["z_min"] == pytest.approx(look["uniforms"]["u_z_min"]["value"], rel=1e-6)
