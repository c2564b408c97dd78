"""Turning the lights of a preset into renderer lights for one frame.

Light vectors may be given in world space; in camera space (axes right, up,
toward the viewer: a key light stays "upper left of the viewer" whatever the
camera; a point light is placed relative to the eye); in model space (point
lights: world axes, in units of the model's bounding radius around its centre,
so the same preset lights any model); or in view space (point lights: camera
axes, in bounding radii around the model's centre: "left of the model as seen",
whatever the model and the camera). A light animation rotates the vectors about an axis given
in the same space, before they are turned into world space.
"""

from __future__ import annotations

import math

import numpy as np

from tonekit.renderer.camera import Light

from ._errors import PresetError


def rotation(axis, degrees: float) -> np.ndarray:
    """(3, 3) rotation matrix about ``axis`` by ``degrees`` (right-hand rule)."""
    a = np.asarray(axis, dtype=np.float64)
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise PresetError("animation.lights.axis: must not be the zero vector")
    x, y, z = a / n
    t = math.radians(degrees)
    c, s, cc = math.cos(t), math.sin(t), 1.0 - math.cos(t)
    return np.array(
        [
            [c + x * x * cc, x * y * cc - z * s, x * z * cc + y * s],
            [y * x * cc + z * s, c + y * y * cc, y * z * cc - x * s],
            [z * x * cc - y * s, z * y * cc + x * s, c + z * z * cc],
        ]
    )


def light_angle(animation: dict, frame: int) -> float:
    """Rotation in degrees of the moving lights at ``frame`` (0 when there is no motion)."""
    motion = animation.get("lights")
    if motion is None:
        return 0.0
    frames = animation["frames"]
    return motion["start"] + motion["degrees"] * frame / frames


def world_lights(specs, *, animation: dict, frame: int, camera=None, bounds=None, where=""):
    """Renderer :class:`~tonekit.renderer.Light` objects for ``frame``."""

    motion = animation.get("lights")
    rot = rotation(motion["axis"], light_angle(animation, frame)) if motion else None
    out = []
    for i, spec in enumerate(specs):
        moving = rot is not None and (motion["which"] == "all" or i == 0)
        kind = spec["kind"]
        vec = np.asarray(spec["direction"] if kind == "directional" else spec["position"], float)
        if moving:
            vec = rot @ vec
        space = spec["space"]
        if space in ("camera", "view"):
            if camera is None:
                raise PresetError(f"{where}lights[{i}]: space {space!r} needs a camera")
            s, u, f = camera.basis()
            # camera axes: x right, y up, z toward the viewer (eye space, -z = forward)
            vec = vec[0] * s + vec[1] * u - vec[2] * f
        if kind == "point" and space in ("model", "view"):
            if bounds is None:
                raise PresetError(f"{where}lights[{i}]: space {space!r} needs the model bounds")
            b = np.asarray(bounds, dtype=np.float64)
            centre = b.mean(axis=0)
            radius = max(float(np.linalg.norm(b[1] - b[0])) / 2.0, 1e-6)
            vec = centre + vec * radius
        elif kind == "point" and space == "camera":
            vec = np.asarray(camera.eye) + vec
        ctor = Light.directional if kind == "directional" else Light.point
        out.append(ctor(tuple(float(c) for c in vec), intensity=spec["intensity"]))
    return out
