"""``tonekit shade``'s ``shadow`` channel: another renderer's shadow (or visibility) pass
multiplies the key light's term of x, as tonekit's own shadow maps do."""

from __future__ import annotations

import json
import math
import subprocess
import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli

pytestmark = pytest.mark.gl

SCENE = """
[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "classic_toon"
translate = [0.0, 1.1, 0.0]
scale = 0.5

[[objects]]
name = "ground"
model = "builtin:plane"
preset = "classic_toon"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 2.0

[camera]
eye = [2.5, 3.0, 3.5]
target = [0.0, 0.5, 0.0]

[[lights]]
direction = [-0.6, 1.0, 0.2]
shadows = true

[render]
size = [96, 72]
samples = 1
shadow_map_size = 512
"""


def _renders(tmp_path):
    from tonekit.renderer import Renderer

    from tonekit.scenes import SceneFile

    loaded = SceneFile.from_text(textwrap.dedent(SCENE)).load()
    with Renderer(size=loaded.size) as r:
        return loaded, loaded.render(r, aovs=True)


def test_the_shadow_pass_multiplies_the_key_lights_term_as_the_shadow_map_does(tmp_path):
    from tonekit.renderer import GBuffer, Look, Renderer

    loaded, frame = _renders(tmp_path)
    on = frame.aovs["coverage"] > 0
    assert (frame.aovs["shadow"][on] < 0.5).sum() > 50  # the ball's shadow is in view
    look = loaded.drawables[0].look.replace(samples=1)
    passes = GBuffer.from_aovs(frame.aovs, loaded.camera)
    assert passes.shadow is not None
    unshadowed = GBuffer(normal=passes.normal, depth=passes.depth, coverage=passes.coverage)
    lights = loaded.lights(0)
    tone = loaded.drawables[0].tone
    with Renderer(size=loaded.size) as r:
        kw = dict(camera=loaded.camera, lights=lights, look=look, bounds=loaded.bounds)
        shaded = r.shade(passes, tone, **kw)
        plain = r.shade(unshadowed, tone, **kw)
    # x of the passes with the shadow pass = x of the scene render (the same x, v products)
    np.testing.assert_allclose(shaded.aovs["x"][on], frame.aovs["x"][on], atol=2e-4)
    np.testing.assert_allclose(
        shaded.aovs["x"][on], (plain.aovs["x"] * frame.aovs["shadow"])[on], atol=2e-4
    )
    np.testing.assert_array_equal(shaded.aovs["D"], plain.aovs["D"])  # D unchanged
    assert isinstance(look, Look)


def test_shade_reads_a_scenes_shadow_aov_through_the_tonekit_map(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(textwrap.dedent(SCENE))
    aov = tmp_path / "passes.exr"
    res = CliRunner().invoke(cli, ["render", str(scene), "-o", str(tmp_path / "r.png"),
                                   "--aov", str(aov)])  # fmt: skip
    assert res.exit_code == 0, res.output
    out = {}
    for name, path in (("with", aov), ("without", tmp_path / "no_shadow.exr")):
        if name == "without":  # the same passes, the shadow channel left out
            channels = {k: v for k, v in io.read_channels(aov).items() if k != "shadow"}
            io.write_channels(path, channels, attributes=io.read_layers(aov)[1])
        res = CliRunner().invoke(cli, ["shade", str(path), "-o", str(tmp_path / f"{name}.png"),
                                       "--preset", "classic_toon", "--aov",
                                       str(tmp_path / f"{name}.exr")])  # fmt: skip
        assert res.exit_code == 0, res.output
        out[name] = io.read_channels(tmp_path / f"{name}.exr")
    shadow = io.read_channels(aov)["shadow"]
    on = out["with"]["coverage"] > 0
    assert (shadow[on] < 0.02).sum() > 50
    x_with, x_without = out["with"]["x"], out["without"]["x"]
    np.testing.assert_allclose(x_with[on], (x_without * shadow)[on], atol=2e-4)
    ground = io.read_channels(aov)["object"] == 1
    assert x_without[ground & (shadow < 0.02)].min() > 0.3  # lit ground, but in the shadow


_EEVEE = """
import bpy, math, sys
out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
sc = bpy.context.scene
sc.render.engine = "BLENDER_EEVEE"
sc.eevee.taa_render_samples = 1
sc.render.resolution_x, sc.render.resolution_y = 64, 48
sc.render.film_transparent = True
bpy.ops.mesh.primitive_plane_add(size=8)
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0, 0, 1.4))
light = bpy.data.lights.new("sun", "SUN")
light.energy = 3.0
light.angle = 0.0
sun = bpy.data.objects.new("sun", light)
sc.collection.objects.link(sun)
sun.rotation_euler = (math.radians(35), 0.0, math.radians(30))
cam = bpy.data.cameras.new("cam")
co = bpy.data.objects.new("cam", cam)
sc.collection.objects.link(co)
co.location = (0.0, -5.0, 6.0)
co.rotation_euler = (math.radians(40), 0.0, 0.0)
sc.camera = co
vl = sc.view_layers[0]
for p in ("use_pass_z", "use_pass_normal", "use_pass_shadow"):
    setattr(vl, p, True)
s = sc.render.image_settings
s.media_type = "MULTI_LAYER_IMAGE"
s.file_format = "OPEN_EXR_MULTILAYER"
s.color_depth = "32"
sc.render.filepath = out
bpy.ops.render.render(write_still=True)
from mathutils import Vector
m = co.matrix_world.to_3x3()
w, h = sc.render.resolution_x, sc.render.resolution_y
fov_y = 2 * math.degrees(math.atan(math.tan(cam.angle / 2) * h / w))  # angle: the wider side
eye = list(co.location)
camera = {"eye": eye, "target": [eye[i] + (m @ Vector((0, 0, -1)))[i] for i in range(3)],
          "up": list(m @ Vector((0, 1, 0))), "fov_y_deg": fov_y, "width": w, "height": h}
sun_dir = sun.matrix_world.to_3x3() @ Vector((0.0, 0.0, 1.0))  # toward the light
print("RESULT" + __import__("json").dumps({"camera": camera, "sun": list(sun_dir)}))
"""


def _blender_python() -> Path | None:
    import os

    root = Path(__file__).resolve().parents[2]
    python = os.environ.get("TONEKIT_BLENDER_PYTHON") or str(root / ".venv-blender/bin/python")
    return Path(python) if Path(python).is_file() else None


@pytest.mark.blender
@pytest.mark.slow
def test_blenders_eevee_shadow_pass_is_the_blender_maps_shadow(tmp_path):
    """Blender 5: EEVEE writes a Shadow pass (Cycles does not: it has the Shadow Catcher
    pass, for shadow-catcher objects only). The blender channel map reads it as the key
    light's visibility, and x drops to 0 in the sphere's shadow on the plane."""
    python = _blender_python()
    if python is None:
        pytest.skip("no bpy: .venv-blender or TONEKIT_BLENDER_PYTHON")
    script = tmp_path / "eevee.py"
    script.write_text(_EEVEE)
    exr = tmp_path / "passes.exr"
    done = subprocess.run([str(python), str(script), "--", str(exr)], capture_output=True,
                          text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    got = json.loads(done.stdout.split("RESULT", 1)[1].splitlines()[0])
    sun = got["sun"]
    from tonekit.passes import read_passes

    passes = read_passes(exr, passes="blender")
    assert "shadow" in passes.arrays, passes.describe()
    shadow = passes.arrays["shadow"]
    assert shadow.min() < 0.1 and shadow.max() > 0.9
    camera_json = tmp_path / "camera.json"  # Blender's world (z up) and camera, as they are
    camera_json.write_text(json.dumps(got["camera"]))
    light = "dir:" + ",".join(f"{c:.6f}" for c in sun)
    res = CliRunner().invoke(cli, ["shade", str(exr), "--passes", "blender", "--camera",
                                   str(camera_json), "--light", light, "--preset",
                                   "classic_toon", "-o", str(tmp_path / "s.png"), "--aov",
                                   str(tmp_path / "s.exr")])  # fmt: skip
    assert res.exit_code == 0, res.output
    x = io.read_channels(tmp_path / "s.exr")["x"]
    flat = passes.arrays["normal"][..., 2] > 0.99  # the plane (Blender z up)
    blocked, lit = flat & (shadow < 0.05), flat & (shadow > 0.95)
    assert blocked.sum() > 20 and lit.sum() > 200
    assert x[blocked].max() < 0.06  # x = max(n . l, 0) v with v from EEVEE's Shadow pass
    nl = sun[2] / math.sqrt(sum(c * c for c in sun))
    np.testing.assert_allclose(x[lit], nl, atol=0.06)
