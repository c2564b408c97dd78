"""tonekit_passes.py: render the passes ``tonekit shade`` reads from a Blender scene.

Run it on a .blend, with Blender or with Blender as a Python module (``pip install bpy``):

    blender -b shot.blend --python tonekit_passes.py -- 'passes/shot.####.exr'
    python tonekit_passes.py shot.blend 'passes/shot.####.exr'
    python -c "$(tonekit blender-passes-script)" shot.blend 'passes/shot.####.exr'

then ``tonekit shade 'passes/shot.####.exr' -o 'toon/shot.####.png'`` (no camera flag).

For every frame of the scene (``--frames FIRST-LAST`` to pick some) it renders, with
Cycles on the transparent film, one multilayer EXR holding the passes tonekit reads
(Normal, Depth, Position, UV, Diffuse Color; Combined alpha is the coverage), and writes
beside it ``NAME.####.camera.json``: the scene camera at that frame (an animated camera
moves from file to file) in tonekit's camera JSON, its vertical field of view computed
from the lens, the sensor and the sensor fit (AUTO fits the larger side of the image).
``tonekit shade`` finds that file next to each frame.

Options: ``--frames FIRST-LAST``, ``--samples N`` (Cycles samples, default 16),
``--engine KEEP`` (keep the scene's render engine instead of Cycles).

This file is tonekit's (``tonekit blender-passes-script`` prints it; a Blender export
folder holds a copy). It needs nothing but Blender: it does not import tonekit.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys

#: The view-layer passes tonekit's ``blender`` channel map reads.
PASSES = ("normal", "z", "position", "uv", "diffuse_color")
_PATTERN = re.compile(r"#+")


class PassesScriptError(Exception):
    """Something in the scene or the command line this script cannot render from."""


def parse_args(argv: list[str]) -> dict:
    """``[BLEND] OUT_PATTERN [--frames A-B] [--samples N] [--engine KEEP]`` (after ``--``
    when run by Blender itself)."""
    args = argv[argv.index("--") + 1 :] if "--" in argv else argv[1:]
    opts = {"blend": None, "out": None, "frames": None, "samples": 16, "engine": "CYCLES"}
    rest = []
    i = 0
    while i < len(args):
        a = args[i]
        if a in ("--frames", "--samples", "--engine"):
            if i + 1 >= len(args):
                raise PassesScriptError(f"{a}: expected a value")
            value = args[i + 1]
            if a == "--frames":
                m = re.fullmatch(r"(-?\d+)(?:-(-?\d+))?", value)
                if m is None:
                    raise PassesScriptError(f"--frames: expected FIRST-LAST, got {value!r}")
                first = int(m.group(1))
                last = int(m.group(2)) if m.group(2) is not None else first
                if last < first:
                    raise PassesScriptError(f"--frames: expected FIRST <= LAST, got {value!r}")
                opts["frames"] = (first, last)
            elif a == "--samples":
                if not value.isdigit() or int(value) < 1:
                    raise PassesScriptError(f"--samples: expected an integer >= 1, got {value!r}")
                opts["samples"] = int(value)
            else:
                opts["engine"] = value.upper()
            i += 2
            continue
        rest.append(a)
        i += 1
    if rest and rest[0].lower().endswith(".blend"):
        opts["blend"] = rest.pop(0)
    if len(rest) != 1:
        raise PassesScriptError(
            "usage: tonekit_passes.py [SCENE.blend] OUT.####.exr [--frames A-B] [--samples N]"
        )
    out = rest[0]
    if not out.lower().endswith(".exr"):
        raise PassesScriptError(f"OUT: expected a .exr path or pattern, got {out!r}")
    opts["out"] = out
    return opts


def frame_path(pattern: str, frame: int) -> str:
    """``passes/shot.####.exr`` at frame 7 -> ``passes/shot.0007.exr`` (no ``#``: as is)."""
    return _PATTERN.sub(lambda m: f"{frame:0{len(m.group(0))}d}", pattern, count=1)


def camera_json_path(exr_path: str) -> str:
    """The camera file beside a frame: ``shot.0007.exr`` -> ``shot.0007.camera.json``."""
    return exr_path[: -len(".exr")] + ".camera.json"


def vertical_fov_deg(*, lens: float, sensor_width: float, sensor_height: float,
                     sensor_fit: str, width: int, height: int) -> float:  # fmt: skip
    """The vertical field of view (degrees) Blender renders with, for an image of
    ``width x height`` pixels (square pixels).

    Blender's sensor fit: ``HORIZONTAL`` puts ``sensor_width`` across the image,
    ``VERTICAL`` puts ``sensor_height`` up it, and ``AUTO`` puts ``sensor_width`` along
    the larger side of the image.

    >>> round(vertical_fov_deg(lens=50, sensor_width=36, sensor_height=24,
    ...                        sensor_fit="AUTO", width=1920, height=1080), 3)
    22.895
    >>> round(vertical_fov_deg(lens=50, sensor_width=36, sensor_height=24,
    ...                        sensor_fit="AUTO", width=1080, height=1920), 3)
    39.598
    """
    if lens <= 0 or width <= 0 or height <= 0:
        raise PassesScriptError(f"camera: lens {lens} mm, image {width}x{height}")
    if sensor_fit == "VERTICAL":
        return math.degrees(2.0 * math.atan(sensor_height / (2.0 * lens)))
    if sensor_fit == "HORIZONTAL" or (sensor_fit == "AUTO" and width >= height):
        half_h = math.atan(sensor_width / (2.0 * lens))
        return math.degrees(2.0 * math.atan(math.tan(half_h) * height / width))
    if sensor_fit == "AUTO":  # portrait: the sensor width goes up the image
        return math.degrees(2.0 * math.atan(sensor_width / (2.0 * lens)))
    raise PassesScriptError(f"camera: unknown sensor fit {sensor_fit!r}")


def camera_record(matrix_world, *, fov_y_deg: float, width: int, height: int, near: float,
                  far: float, frame: int, renderer: str) -> dict:  # fmt: skip
    """tonekit's camera JSON from Blender's camera-to-world matrix (4 x 4 rows; the camera
    looks down its local -Z with +Y up)."""
    m = [[float(matrix_world[r][c]) for c in range(4)] for r in range(4)]
    eye = [m[0][3], m[1][3], m[2][3]]
    forward = [-m[0][2], -m[1][2], -m[2][2]]
    up = [m[0][1], m[1][1], m[2][1]]
    norm = math.sqrt(sum(v * v for v in forward)) or 1.0
    forward = [v / norm for v in forward]
    norm = math.sqrt(sum(v * v for v in up)) or 1.0
    up = [v / norm for v in up]
    return {
        "renderer": renderer,
        "frame": frame,
        "world_up": [0, 0, 1],
        "eye": eye,
        "target": [e + f for e, f in zip(eye, forward, strict=True)],
        "up": up,
        "fov_y_deg": fov_y_deg,
        "width": width,
        "height": height,
        "near": near,
        "far": far,
        "camera_to_world": m,
    }


def _check_camera(cam, scene) -> None:
    data = cam.data
    if data.type != "PERSP":
        raise PassesScriptError(f"camera {cam.name!r}: {data.type} cameras are not supported "
                                "(tonekit's camera is a perspective one)")  # fmt: skip
    if abs(data.shift_x) > 1e-9 or abs(data.shift_y) > 1e-9:
        raise PassesScriptError(f"camera {cam.name!r}: lens shift is not supported (set "
                                "Shift X and Y to 0)")  # fmt: skip
    r = scene.render
    if abs(r.pixel_aspect_x - r.pixel_aspect_y) > 1e-9:
        raise PassesScriptError("render: non-square pixels are not supported")


def set_up(scene, view_layer, *, samples: int, engine: str) -> None:
    """Enable the passes and the multilayer EXR output tonekit reads."""
    if engine == "CYCLES":
        scene.render.engine = "CYCLES"
        scene.cycles.samples = samples
        scene.cycles.use_denoising = False
    scene.render.film_transparent = True  # Combined.A: the coverage
    for name in PASSES:
        setattr(view_layer, "use_pass_" + name, True)
    s = scene.render.image_settings
    if hasattr(s, "media_type"):  # Blender 5: pick the multilayer kind before the format
        s.media_type = "MULTI_LAYER_IMAGE"
    s.file_format = "OPEN_EXR_MULTILAYER"
    s.color_depth = "32"
    s.exr_codec = "ZIP"
    scene.render.use_file_extension = False  # the path is written as given


def main(argv=None) -> int:
    import bpy

    opts = parse_args(sys.argv if argv is None else argv)
    if opts["blend"] is not None:
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(opts["blend"]))
    scene = bpy.context.scene
    cam = scene.camera
    if cam is None:
        raise PassesScriptError("the scene has no camera (Scene > Camera)")
    _check_camera(cam, scene)
    set_up(scene, bpy.context.view_layer, samples=opts["samples"], engine=opts["engine"])
    first, last = opts["frames"] or (scene.frame_start, scene.frame_end)
    pct = scene.render.resolution_percentage / 100.0
    width = max(1, round(scene.render.resolution_x * pct))
    height = max(1, round(scene.render.resolution_y * pct))
    folder = os.path.dirname(os.path.abspath(opts["out"]))
    os.makedirs(folder, exist_ok=True)
    renderer = f"Blender {bpy.app.version_string} {scene.render.engine}"
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        data = cam.data
        fov = vertical_fov_deg(lens=data.lens, sensor_width=data.sensor_width,
                               sensor_height=data.sensor_height, sensor_fit=data.sensor_fit,
                               width=width, height=height)  # fmt: skip
        record = camera_record(cam.matrix_world, fov_y_deg=fov, width=width, height=height,
                               near=data.clip_start, far=data.clip_end, frame=frame,
                               renderer=renderer)  # fmt: skip
        path = os.path.abspath(frame_path(opts["out"], frame))
        scene.render.filepath = path
        bpy.ops.render.render(write_still=True)
        with open(camera_json_path(path), "w", encoding="utf-8") as f:
            json.dump(record, f, indent=1)
        print(f"tonekit_passes: wrote {path} and its camera", flush=True)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except PassesScriptError as exc:
        print(f"tonekit_passes: error: {exc}", file=sys.stderr)
        sys.exit(1)
