"""Cameras of render passes: OpenEXR's standard attributes, and the camera JSON.

OpenEXR defines ``worldToCamera`` and ``worldToNDC`` (Imath ``M44f``, row vectors:
``p' = p M``). Its camera space is left-handed: x right, y up, **z the viewing
direction**; NDC has (0, 0) at the upper-left and (1, 1) at the lower-right corner of
the display window, y down, after the divide by w. tonekit writes both into its AOV
EXRs (and ``tonekit:near`` / ``tonekit:far``), so ``render --aov`` then ``shade`` needs
no camera flags.

The camera JSON (the Blender fixture's form): ``eye``, ``target``, ``up``,
``fov_y_deg``, ``width``, ``height``, optional ``near``, ``far``, ``camera_to_world``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from tonekit.renderer.camera import Camera
from tonekit.renderer.errors import RendererError

from .maps import PassesError


def _world_to_camera(camera) -> np.ndarray:
    """(4, 4) OpenEXR worldToCamera (row vectors, z = viewing direction)."""
    s, u, f = (np.asarray(v, np.float64) for v in camera.basis())
    eye = np.asarray(camera.eye, np.float64)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = s, u, f  # columns: p' = p M gives (p.s, p.u, p.f)
    m[3, :3] = [-eye @ s, -eye @ u, -eye @ f]
    return m


def _camera_to_ndc(fov_deg: float, aspect: float) -> np.ndarray:
    t = math.tan(math.radians(fov_deg) / 2.0)
    p = np.zeros((4, 4))
    p[0, 0] = 0.5 / (t * aspect)  # x_ndc = 0.5 + 0.5 x / (z t aspect)
    p[1, 1] = -0.5 / t  # y_ndc = 0.5 - 0.5 y / (z t): y down
    p[2, :] = [0.5, 0.5, 1.0, 1.0]  # w = z (the divide), and z kept
    return p


def camera_to_attributes(camera, size: tuple[int, int], bounds=None) -> dict[str, object]:
    """The EXR attributes that describe ``camera`` for an image of ``size = (w, h)``, and
    the model's world ``bounds`` ((2, 3) min/max: the automatic depth and focus ranges
    of the render, so that shading the file again picks the same ones)."""
    w, h = size
    w2c = _world_to_camera(camera)
    w2ndc = w2c @ _camera_to_ndc(camera.fov, w / h)
    out = {
        "worldToCamera": w2c.astype(np.float32),
        "worldToNDC": w2ndc.astype(np.float32),
        "tonekit:near": float(camera.near),
        "tonekit:far": float(camera.far),
    }
    if bounds is not None:
        out["tonekit:bounds"] = np.asarray(bounds, np.float64).reshape(6)
    return out


def bounds_from_attributes(attributes: dict) -> np.ndarray | None:
    """The (2, 3) model bounds a tonekit AOV EXR records, or None."""
    value = attributes.get("tonekit:bounds")
    if value is None:
        return None
    arr = np.asarray(value, np.float64).reshape(-1)
    if arr.size != 6 or not np.isfinite(arr).all():
        raise PassesError(f"tonekit:bounds: expected 6 finite numbers, got {value!r}")
    return arr.reshape(2, 3)


def camera_from_attributes(attributes: dict, size: tuple[int, int]):
    """The :class:`tonekit.renderer.Camera` in a file's attributes, or None when it has none."""
    if "worldToCamera" not in attributes or "worldToNDC" not in attributes:
        return None
    try:
        w2c = np.asarray(attributes["worldToCamera"], np.float64).reshape(4, 4)
        w2ndc = np.asarray(attributes["worldToNDC"], np.float64).reshape(4, 4)
    except ValueError:
        raise PassesError("worldToCamera / worldToNDC: expected 4x4 matrices") from None
    rot = w2c[:3, :3]  # columns: s, u, f
    u, f = rot[:, 1], rot[:, 2]
    eye = -np.linalg.solve(rot.T, w2c[3, :3])

    # tan(fov / 2) from where a point one unit up at unit depth lands in NDC
    def ndc(p):
        q = np.append(p, 1.0) @ w2ndc
        return q[:2] / q[3]

    dy = ndc(eye + f)[1] - ndc(eye + f + u)[1]
    if not np.isfinite(dy) or dy <= 0:
        raise PassesError("worldToNDC: not a perspective projection tonekit can read")
    fov = math.degrees(2.0 * math.atan(0.5 / dy))
    near = float(attributes.get("tonekit:near", 0.01))
    far = float(attributes.get("tonekit:far", 1000.0))
    return Camera(eye=tuple(eye), target=tuple(eye + f), up=tuple(u), fov=fov, near=near, far=far)


def camera_from_json(path) -> tuple[object, tuple[int, int]]:
    """(:class:`tonekit.renderer.Camera`, (width, height)) from a camera JSON file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PassesError(f"--camera: cannot read {str(path)!r}: {exc}") from None
    if not isinstance(data, dict):
        raise PassesError(f"--camera: {str(path)!r}: expected a JSON object")
    missing = [k for k in ("eye", "target", "up", "fov_y_deg", "width", "height") if k not in data]
    if missing:
        raise PassesError(f"--camera: {str(path)!r} lacks {', '.join(missing)}")
    try:
        camera = Camera(
            eye=tuple(data["eye"]),
            target=tuple(data["target"]),
            up=tuple(data["up"]),
            fov=float(data["fov_y_deg"]),
            near=float(data.get("near", 0.01)),
            far=float(data.get("far", 1000.0)),
        )
        size = (int(data["width"]), int(data["height"]))
    except (TypeError, ValueError, RendererError) as exc:
        raise PassesError(f"--camera: {str(path)!r}: {exc}") from None
    return camera, size
