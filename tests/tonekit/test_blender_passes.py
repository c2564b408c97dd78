"""From Blender to ``tonekit shade`` without hand work: ``tonekit_passes.py``.

Fast tests (no Blender): the script's own arithmetic (the vertical field of view of every
sensor fit, the camera record), its command line, ``tonekit blender-passes-script``, the
copy in the Blender export, and ``shade`` finding the camera file beside a frame. The
``blender`` test runs the README's two commands on a .blend with an orbiting camera made
with ``bpy`` and checks the frames against references computed from the passes.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli
from tonekit.passes import BLENDER_SCRIPT, camera_from_json
from tonekit.passes import tonekit_passes as script

ROOT = Path(__file__).resolve().parents[2]
CUBE = Path(__file__).parent / "data" / "blender_cube"
V = "ViewLayer."


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


# ----------------------------------------------------------------------- the script alone
def _vfov(fit, w, h, lens=50.0, sw=36.0, sh=24.0):
    return script.vertical_fov_deg(lens=lens, sensor_width=sw, sensor_height=sh,
                                   sensor_fit=fit, width=w, height=h)  # fmt: skip


def test_vertical_field_of_view_of_every_sensor_fit():
    half = math.atan(18.0 / 50.0)  # half the angle the 36 mm sensor width spans
    # AUTO puts the sensor width along the larger side of the image
    assert _vfov("AUTO", 1920, 1080) == pytest.approx(
        math.degrees(2 * math.atan(math.tan(half) * 1080 / 1920))
    )
    assert _vfov("AUTO", 1080, 1920) == pytest.approx(math.degrees(2 * half))
    assert _vfov("AUTO", 512, 512) == pytest.approx(math.degrees(2 * half))
    assert _vfov("HORIZONTAL", 1080, 1920) == pytest.approx(
        math.degrees(2 * math.atan(math.tan(half) * 1920 / 1080))
    )
    assert _vfov("VERTICAL", 1920, 1080) == pytest.approx(math.degrees(2 * math.atan(12 / 50)))
    with pytest.raises(script.PassesScriptError):
        _vfov("SIDEWAYS", 10, 10)


def test_camera_record_is_tonekits_camera_json():
    # Blender's camera looks down its local -Z with +Y up; rows of camera_to_world
    m = [[1, 0, 0, 1.0], [0, 0, -1, -5.0], [0, 1, 0, 2.0], [0, 0, 0, 1]]  # looking along +Y
    rec = script.camera_record(m, fov_y_deg=30.0, width=64, height=32, near=0.1, far=100.0,
                               frame=3, renderer="Blender")  # fmt: skip
    assert rec["eye"] == [1.0, -5.0, 2.0] and rec["target"] == [1.0, -4.0, 2.0]
    assert rec["up"] == [0.0, 0.0, 1.0] and rec["frame"] == 3
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"rec-{os.getpid()}.camera.json"
    path.write_text(json.dumps(rec))
    try:
        camera, size = camera_from_json(path)
    finally:
        path.unlink()
    assert size == (64, 32) and camera.fov == pytest.approx(30.0)


def test_command_line():
    opts = script.parse_args(["blender", "-b", "x.blend", "--python", "s.py", "--",
                              "p.####.exr", "--frames", "2-5", "--samples", "4"])  # fmt: skip
    assert (opts["blend"], opts["out"], opts["frames"], opts["samples"]) == (
        None, "p.####.exr", (2, 5), 4)  # fmt: skip
    opts = script.parse_args(["-c", "shot.blend", "out/p.####.exr"])  # python -c "$(...)"
    assert opts["blend"] == "shot.blend" and opts["frames"] is None
    assert script.frame_path("out/p.####.exr", 7) == "out/p.0007.exr"
    assert script.camera_json_path("out/p.0007.exr") == "out/p.0007.camera.json"
    for bad in (["-c"], ["-c", "x.png"], ["-c", "a.exr", "--frames", "5-2"]):
        with pytest.raises(script.PassesScriptError):
            script.parse_args(bad)


def test_the_script_needs_nothing_but_blender():
    import ast

    tree = ast.parse(BLENDER_SCRIPT.read_text())
    imports = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
               for a in n.names}  # fmt: skip
    imports |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert imports == {"__future__", "json", "math", "os", "re", "sys", "bpy"}, imports


def test_cli_prints_the_script_and_the_blender_export_holds_it(tmp_path):
    res = run("blender-passes-script")
    assert res.exit_code == 0
    assert res.output.startswith("# tonekit_passes.py from tonekit ")
    assert res.output.split("\n", 1)[1] == BLENDER_SCRIPT.read_text()
    compile(res.output, "tonekit_passes.py", "exec")
    res = run("export", "builtin:sphere", "--target", "blender", "-o", tmp_path / "b",
              "--size", "16x16", "-q")  # fmt: skip
    assert res.exit_code == 0, res.output
    assert (tmp_path / "b" / "tonekit_passes.py").read_text() == run("blender-passes-script").output


@pytest.mark.gl
def test_shade_finds_the_camera_beside_each_frame(tmp_path):
    shot = tmp_path / "shot"
    shot.mkdir()
    for k in (1, 2):
        shutil.copy(CUBE / "cube_passes.exr", shot / f"c.{k:04d}.exr")
        shutil.copy(CUBE / "cube_passes.camera.json", shot / f"c.{k:04d}.camera.json")
    res = run("shade", shot / "c.####.exr", "-o", tmp_path / "f.####.png")  # no camera flag
    assert res.exit_code == 0, res.output
    res = run("shade", CUBE / "cube_passes.exr", "--camera", CUBE / "cube_passes.camera.json",
              "-o", tmp_path / "g.png")  # fmt: skip
    assert res.exit_code == 0, res.output
    assert (tmp_path / "f.0001.png").read_bytes() == (tmp_path / "g.png").read_bytes()
    (shot / "c.0002.camera.json").write_text(json.dumps(
        {**json.loads((shot / "c.0001.camera.json").read_text()), "width": 64}))  # fmt: skip
    res = run("shade", shot / "c.0002.exr", "-o", tmp_path / "h.png")
    assert res.exit_code == 1 and "c.0002.camera.json" in res.output and "64x96" in res.output


# ------------------------------------------------------------------------ in Blender
def _blender_python() -> str:
    python = os.environ.get("TONEKIT_BLENDER_PYTHON") or str(ROOT / ".venv-blender/bin/python")
    if not Path(python).is_file():
        pytest.skip("no Blender: pip install bpy into .venv-blender, or set "
                    "TONEKIT_BLENDER_PYTHON")  # fmt: skip
    return python


def readme_blender_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```bash blender[ \t]*\n(.*?)^```", text, flags=re.M | re.S)
    assert len(blocks) == 1
    return [line for line in blocks[0].splitlines() if line.strip() and not line.startswith("#")]


def test_the_readme_path_is_two_commands():
    commands = readme_blender_commands()
    assert len(commands) == 2
    assert "tonekit blender-passes-script" in commands[0] and "shot.blend" in commands[0]
    assert commands[1].startswith("tonekit shade ") and "--camera" not in commands[1]


@pytest.mark.blender
@pytest.mark.gl
@pytest.mark.slow
def test_readme_commands_on_a_blend_with_an_orbiting_camera(tmp_path):
    """Make shot.blend (Blender's cube, a camera orbiting it over 3 frames) with bpy, run the
    README's two commands as written, then check every frame: the camera file reproduces
    the passes' geometry (each Position is eye + Depth along the pixel's ray, so the field of
    view of the AUTO fit and the aspect are right), and x is the Lambert of the normal."""
    python = _blender_python()
    subprocess.run([python, str(CUBE / "make_shot.py"), "--", str(tmp_path / "shot.blend"),
                    "96", "64", "3"], check=True, capture_output=True, timeout=300)  # fmt: skip
    env = dict(os.environ)
    env["PATH"] = f"{Path(python).parent}:{ROOT / '.venv' / 'bin'}:{env['PATH']}"
    for command in readme_blender_commands():
        done = subprocess.run(["bash", "-c", command], cwd=tmp_path, env=env, text=True,
                              capture_output=True, timeout=600)  # fmt: skip
        assert done.returncode == 0, f"{command}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    from tonekit.renderer.gbuffer import camera_rays

    eyes = []
    for k in (1, 2, 3):
        exr = tmp_path / "passes" / f"shot.{k:04d}.exr"
        camera, size = camera_from_json(exr.with_name(f"shot.{k:04d}.camera.json"))
        assert size == (96, 64)
        eyes.append(camera.eye)
        ch, _ = io.read_layers(exr)
        full = ch[V + "Combined.A"] >= 1.0
        assert full.sum() > 500
        p = np.stack([ch[V + f"Position.{c}"] for c in "XYZ"], -1)
        rebuilt = np.asarray(camera.eye) + camera_rays(camera, size) * ch[V + "Depth.Z"][..., None]
        assert np.abs(rebuilt - p)[full].max() < 1e-3  # the camera JSON is the render's camera
        toon = io.read_image(tmp_path / f"toon.{k:04d}.png")
        assert toon.shape[:2] == (64, 96) and toon[..., 3][full].min() > 0.99
    assert len({tuple(np.round(e, 3)) for e in eyes}) == 3  # the camera moved every frame
    # x of a frame is the Lambert of its normal pass and the light, with the frame's camera
    res = run("shade", tmp_path / "passes" / "shot.0002.exr", "-o", tmp_path / "x.png",
              "--aov", tmp_path / "x.exr", "--light", "dir:0.3,-0.5,0.8")  # fmt: skip
    assert res.exit_code == 0, res.output
    ch, _ = io.read_layers(tmp_path / "passes" / "shot.0002.exr")
    n = np.stack([ch[V + f"Normal.{c}"] for c in "XYZ"], -1).astype(np.float64)
    length = np.linalg.norm(n, axis=-1)
    one = (ch[V + "Combined.A"] >= 1.0) & (length > 0.999)
    light = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    ref = np.clip((n / np.maximum(length, 1e-9)[..., None]) @ light, 0, 1)
    np.testing.assert_allclose(io.read_channels(tmp_path / "x.exr")["x"][one], ref[one], atol=1e-4)
