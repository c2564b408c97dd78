"""The rules of a render plan: uniform values computed from a frame's context.

A rule is a function of the frame context (the camera, the bounds of the object it is
evaluated for, the lights, the time, the frame size) and of fixed arguments (what the look
gave explicitly: a parameter the look set stays fixed, an automatic one is computed here at
every frame). It returns uniform values by name. :data:`RULES` lists every rule once; the
render plan (:mod:`renderer.plan`) names a rule and its arguments where a uniform is not a
fixed value, the renderer evaluates it per frame, and the exports write the same names and
arguments into ``look.json`` so that each target runs the same rule:

- Python: this module, for tonekit's renderer and ``shade``; the Blender export copies it
  into its script (it imports NumPy and the standard library only) and runs the rules it
  evaluates when the script runs (``tonekit_xtoon.py``'s ``RULE_IMPLEMENTATIONS``).
- JavaScript: ``RULES`` in ``tonekit/export/templates/look.js``, evaluated at every frame
  with three.js's camera and the meshes' bounding boxes.
- Blender nodes: the rules that must follow the camera (depth and focus ranges) are node
  formulas in the "tonekit X-Toon" group.

``tests/renderer/test_plan_rules.py`` enumerates :data:`RULES` and checks every target
implements each one and gives Python's values on random contexts.

The context is any object with the attributes of :class:`renderer.plan.FrameContext`
(``camera`` with ``eye``, ``forward``, ``near``, ``fov`` and, for the ``camera`` rule,
``view_matrix()`` / ``projection_matrix(aspect)``; ``bounds`` (2, 3); ``lights`` with
``kind``, ``vector``, ``intensity``; ``time``; ``size``).

Examples
--------
>>> from types import SimpleNamespace as NS
>>> cam = NS(eye=(0.0, 0.0, 5.0), forward=(0.0, 0.0, -1.0), near=0.1, fov=40.0)
>>> ctx = NS(camera=cam, bounds=np.array([[-1.0, -1, -1], [1, 1, 1]]))
>>> depth_params(ctx)
{'z_min': 4.0, 'z_max': 6.0, 'r': 1.5}
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np


class RuleError(ValueError):
    """A rule cannot be evaluated for this context: ``where`` names the look parameter."""

    def __init__(self, where: str, reason: str):
        super().__init__(f"{where}: {reason}")
        self.where, self.reason = where, reason


# ----------------------------------------------------------------------------- helpers
def bounds_corners(bounds) -> np.ndarray:
    """The 8 corners (8, 3) of a (2, 3) min/max box."""
    b = np.asarray(bounds, dtype=np.float64)
    return np.array([[b[i, 0], b[j, 1], b[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def bounds_depths(camera, bounds) -> np.ndarray:
    """View depths (along the look-at vector) of the 8 corners of ``bounds``."""
    return (bounds_corners(bounds) - np.asarray(camera.eye)) @ np.asarray(camera.forward)


def bounds_radius(bounds) -> float:
    """Half the diagonal of ``bounds``."""
    b = np.asarray(bounds, dtype=np.float64)
    return float(np.linalg.norm(b[1] - b[0])) / 2


def light_vec4(light) -> tuple[float, float, float, float]:
    """xyz + w: w = 0 direction, w = 1 position, so ``l = normalize(xyz - w * P)``."""
    return (*(float(c) for c in light.vector), 1.0 if light.kind == "point" else 0.0)


# ------------------------------------------------------------------ detail source params
def depth_params(ctx, *, z_min=None, z_max=None, r=None) -> dict[str, float]:
    """The depth source's (z_min, z_max, r): automatic ones from the bounds' corner depths
    (z_min at least the near plane), the given ones kept."""
    depths = (
        None
        if z_min is not None and (r is not None or z_max is not None)
        else (bounds_depths(ctx.camera, ctx.bounds))
    )
    if z_min is None:
        z_min = max(float(depths.min()), ctx.camera.near)
    if r is None:
        z_max = z_max if z_max is not None else float(depths.max())
        if z_max <= z_min * (1 + 1e-6):
            raise RuleError(
                "params.z_max",
                f"z_max ({z_max:g}) must be > z_min ({z_min:g}); set params z_min and "
                "z_max (the automatic range from the model bounds is empty)",
            )
        r = z_max / z_min
    return {"z_min": z_min, "z_max": z_min * r, "r": r}


def depth_uniforms(p: Mapping) -> dict[str, float]:
    """The depth source's uniforms from its resolved params."""
    return {"u_z_min": p["z_min"], "u_log_r": math.log(p["r"])}


def focus_check(p: Mapping) -> None:
    """The near side of the focus formula needs z_c - r z_min > 0."""
    zc, zmin, r = p.get("focus"), p.get("z_min"), p.get("r", 4.0)
    if zc is not None and zmin is not None and zc - r * zmin <= 0.0:
        raise RuleError(
            "params.focus",
            f"need focus - r * z_min > 0 (near side of the focus formula), got "
            f"focus={zc:g}, z_min={zmin:g}, r={r:g}",
        )


def focus_params(ctx, *, focus=None, z_min=None, r=4.0) -> dict[str, float]:
    """The focus source's (focus, z_min, r): the focus distance from the eye to the bounds
    centre, the half width focus / 20, when automatic."""
    if focus is None:
        focus = float(
            np.linalg.norm(np.asarray(ctx.bounds).mean(axis=0) - np.asarray(ctx.camera.eye))
        )
    if z_min is None:
        z_min = focus / 20.0
    p = {"focus": focus, "z_min": z_min, "r": r}
    focus_check(p)
    return p


def focus_uniforms(p: Mapping) -> dict[str, tuple[float, float, float, float]]:
    """The focus source's uniform from its resolved params."""
    zc, zm, r = p["focus"], p["z_min"], p["r"]
    lo, hi = zc - zm, zc + zm
    return {"u_focus": (lo, hi, math.log((zc + r * zm) / hi), math.log((zc - r * zm) / lo))}


# ---------------------------------------------------------------------------- the rules
def camera_rule(ctx) -> dict[str, object]:
    """The camera's matrices and vectors (OpenGL clip space, aspect = width / height)."""
    w, h = ctx.size
    view = ctx.camera.view_matrix()
    return {
        "u_view_proj": ctx.camera.projection_matrix(w / h) @ view,
        "u_view": view,
        "u_eye": np.asarray(ctx.camera.eye),
        "u_forward": np.asarray(ctx.camera.forward),
    }


def camera_rays_rule(ctx) -> dict[str, np.ndarray]:
    """The deferred pass's ray basis: P = eye + depth (f + ndc.x ray_x + ndc.y ray_y)."""
    s, u, _ = ctx.camera.basis()
    t = math.tan(math.radians(ctx.camera.fov) / 2.0)
    return {"u_ray_x": s * t * (ctx.size[0] / ctx.size[1]), "u_ray_y": u * t}


def light_sums(lights) -> tuple[np.ndarray, float]:
    """(S, n) for Dir = normalize(S - n P): the O(1) form of X^2-Toon Eq. 2.

    Point lights: S = sum_i w_i L_i, n = sum_i w_i (w = intensity; all 1 gives Eq. 2
    exactly). A directional light is the limit of a point light receding to infinity
    along its direction: its term outweighs every finite one, so when any directional
    light is present S = sum_j w_j d_j over the directional lights and n = 0
    (Dir = their summed direction, the point lights drop out).
    """
    vecs = np.array([li.vector for li in lights], dtype=np.float64)
    w = np.array([li.intensity for li in lights], dtype=np.float64)
    directional = np.array([li.kind == "directional" for li in lights])
    if directional.any():
        return (vecs[directional] * w[directional, None]).sum(axis=0), 0.0
    return (vecs * w[:, None]).sum(axis=0), float(w.sum())


def lights_rule(ctx) -> dict[str, object]:
    """Every light uniform: the key light (the first), the list, Eq. 2's sums."""
    lights = list(ctx.lights)
    s, n = light_sums(lights)
    return {
        "u_key_light": light_vec4(lights[0]),
        "u_light_count": len(lights),
        "u_lights": np.array([light_vec4(li) for li in lights]),
        "u_light_weights": np.array([li.intensity for li in lights]),
        "u_ld_sum": s,
        "u_ld_count": n,
    }


def depth_range_rule(ctx, **args) -> dict[str, float]:
    """The depth source's uniforms, automatic parameters from the camera and the bounds."""
    return depth_uniforms(depth_params(ctx, **args))


def focus_range_rule(ctx, **args) -> dict[str, tuple]:
    """The focus source's uniform, automatic parameters from the camera and the bounds."""
    return focus_uniforms(focus_params(ctx, **args))


def oit_depth_rule(ctx) -> dict[str, tuple[float, float]]:
    """Layered alpha's (z_near, 1 / (z_far - z_near)) over the bounds' corner depths."""
    depths = bounds_depths(ctx.camera, ctx.bounds)
    z0, z1 = float(depths.min()), float(depths.max())
    return {"u_oit_depth": (z0, 1.0 / max(z1 - z0, 1e-9))}


def shape_bounds_rule(ctx) -> dict[str, np.ndarray]:
    """The shape abstraction's centre and ellipsoid axes, from the bounds."""
    bounds = np.asarray(ctx.bounds, dtype=np.float64)
    centre = bounds.mean(axis=0)
    half = np.maximum((bounds[1] - bounds[0]) / 2.0, 1e-6 * max(np.ptp(bounds), 1e-12))
    return {"u_shape_center": centre, "u_shape_inv_axes2": 1.0 / half**2}


def pattern_scale_rule(ctx, *, space: str, scale=None, tam_size) -> dict[str, tuple]:
    """Art-map tiles per pattern unit (uv unit, object unit, pixel) for the look's
    pattern_scale, or its automatic value (see the Look table)."""
    tam_w, tam_h = (float(v) for v in tam_size)
    if scale is None:
        if space == "uv":
            scale = tam_w  # one tile per uv unit
        elif space == "object":  # a texel a pixel at the model's centre
            cam = ctx.camera
            centre = np.asarray(ctx.bounds).mean(axis=0)
            dist = float(np.dot(centre - np.asarray(cam.eye), cam.forward))
            scale = ctx.size[1] / (2.0 * max(dist, 1e-9) * math.tan(math.radians(cam.fov) / 2.0))
        else:
            scale = 1.0
    return {"u_pattern_scale": (scale / tam_w, scale / tam_h)}  # square texels


def tone_frames_rule(ctx, *, frames: int) -> dict[str, tuple]:
    """An animated tone texture's (frame floor(t) mod F, the next mod F, fract(t))."""
    f0 = math.floor(ctx.time)
    return {"u_tone_frames": (f0 % frames, (f0 + 1) % frames, ctx.time - f0)}


def clip_planes(eye, target, bounds) -> tuple[float, float]:
    """tonekit's automatic clip planes for a camera at ``eye`` looking at ``target``: the
    whole of ``bounds`` between them, with room (``tonekit render --eye`` without
    ``--near`` / ``--far``; a ``scene.json`` camera without ``near`` / ``far``)."""
    radius = bounds_radius(bounds)
    dist = float(np.linalg.norm(np.subtract(eye, target)))
    return max(dist - 2 * radius, dist * 1e-3, 1e-4), dist + 2 * radius + 1.0


class Rule:
    """One rule: what it reads of the context, the uniforms it sets, its arguments.

    ``exported``: whether an exported plan may hold it (``camera_rays`` belongs to the
    deferred ``shade`` pass, which no export runs). ``automatic(args)``: whether a call
    with these arguments computes anything from the frame (default: always).
    (A plain class, not a dataclass: the Blender export runs this module's text inside
    its script, where a dataclass's module lookup may find no module.)
    """

    __slots__ = ("name", "doc", "fn", "reads", "sets", "args", "exported", "automatic")

    def __init__(self, name, doc, fn, reads, sets, args=(), *, exported=True, automatic=None):
        self.name, self.doc, self.fn = name, doc, fn
        self.reads, self.sets, self.args = frozenset(reads), tuple(sets), tuple(args)
        self.exported, self.automatic = exported, automatic

    def __repr__(self) -> str:
        return f"Rule({self.name!r}, sets={self.sets}, args={self.args})"

    def is_automatic(self, args: Mapping) -> bool:
        """Whether a call with ``args`` computes anything from the frame (else its values
        are fixed: the plan holds them as values)."""
        return True if self.automatic is None else self.automatic(args)

    def __call__(self, ctx, **args) -> dict:
        unknown = set(args) - set(self.args)
        if unknown:
            raise TypeError(f"rule {self.name!r} takes {self.args}, got {sorted(unknown)}")
        return self.fn(ctx, **args)


def _rule(name, fn, reads, sets, args=(), **kw) -> Rule:
    return Rule(name, (fn.__doc__ or "").split("\n")[0], fn, reads, sets, args, **kw)


def _depth_automatic(a: Mapping) -> bool:
    return a["z_min"] is None or (a["r"] is None and a["z_max"] is None)


def _focus_automatic(a: Mapping) -> bool:
    return a["focus"] is None or a["z_min"] is None


_LIGHT_UNIFORMS = (
    "u_key_light",
    "u_light_count",
    "u_lights",
    "u_light_weights",
    "u_ld_sum",
    "u_ld_count",
)
#: Every rule, by name.
RULES: dict[str, Rule] = {
    r.name: r
    for r in (
        _rule("camera", camera_rule, {"camera", "size"},
              ("u_view_proj", "u_view", "u_eye", "u_forward")),
        _rule("camera_rays", camera_rays_rule, {"camera", "size"}, ("u_ray_x", "u_ray_y"),
              exported=False),
        _rule("lights", lights_rule, {"lights"}, _LIGHT_UNIFORMS),
        _rule("depth_range", depth_range_rule, {"camera", "bounds"}, ("u_z_min", "u_log_r"),
              ("z_min", "z_max", "r"), automatic=_depth_automatic),
        _rule("focus_range", focus_range_rule, {"camera", "bounds"}, ("u_focus",),
              ("focus", "z_min", "r"), automatic=_focus_automatic),
        _rule("oit_depth", oit_depth_rule, {"camera", "bounds"}, ("u_oit_depth",)),
        _rule("shape_bounds", shape_bounds_rule, {"bounds"},
              ("u_shape_center", "u_shape_inv_axes2")),
        _rule("pattern_scale", pattern_scale_rule, {"camera", "bounds", "size"},
              ("u_pattern_scale",), ("space", "scale", "tam_size")),
        _rule("tone_frames", tone_frames_rule, {"time"}, ("u_tone_frames",), ("frames",)),
    )
}  # fmt: skip
