"""The rules of a render plan: uniform values computed from a frame's context.

A rule is a function of the frame context (the camera, the bounds of the object it is
evaluated for, the lights, the time, the frame size) and of fixed arguments (what the look
gave explicitly: a parameter the look set stays fixed, an automatic one is computed here at
every frame). It returns uniform values by name. :data:`RULES` lists every rule once; the
render plan (:mod:`tonekit.renderer.plan`) names a rule and its arguments where a uniform is not a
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

The context is any object with the attributes of :class:`tonekit.renderer.plan.FrameContext`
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


# ------------------------------------------------------------------------ shadow maps
#: Views of a shadow-casting light: a directional light's one orthographic map, a point
#: light's six cube faces (+x, -x, +y, -y, +z, -z from the light), tiled 3 x 2 in one map.
SHADOW_VIEWS = {"directional": 1, "point": 6}
#: The cube faces' look-at axis and up vector, in the order of :data:`SHADOW_VIEWS`.
CUBE_FACES = (
    ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
)
#: Normal offset of the receiving point, in shadow-map texels (times sin of the angle to the
#: light). The filter's comparisons are made against the receiver's tangent plane (see
#: ``shaders/shadows.glsl``), which is what keeps a flat receiver free of acne at every angle;
#: this small offset covers curved, faceted receivers (the map holds the flat triangles, the
#: shading the interpolated normal) and stays under a texel, so the shadow stays attached.
SHADOW_OFFSET_TEXELS = 0.75
#: Depth comparison bias: a quarter of a texel's worth of depth (quantisation alone).
SHADOW_DEPTH_BIAS_TEXELS = 0.25


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def look_at(eye, forward, up) -> np.ndarray:
    """(4, 4) world -> view matrix of an eye looking along ``forward`` (down -z)."""
    f = _unit(forward)
    s = _unit(np.cross(f, up))
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ np.asarray(eye, dtype=np.float64)
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """(4, 4) OpenGL orthographic projection (view depth near..far -> NDC z -1..1)."""
    m = np.eye(4)
    m[0, 0], m[0, 3] = 2.0 / (right - left), -(right + left) / (right - left)
    m[1, 1], m[1, 3] = 2.0 / (top - bottom), -(top + bottom) / (top - bottom)
    m[2, 2], m[2, 3] = -2.0 / (far - near), -(far + near) / (far - near)
    return m


def perspective(tan_half: float, near: float, far: float) -> np.ndarray:
    """(4, 4) OpenGL perspective projection, square, tan(fov / 2) = ``tan_half``."""
    m = np.zeros((4, 4))
    m[0, 0] = m[1, 1] = 1.0 / tan_half
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def _filter_reach(softness: float) -> float:
    """Texels the percentage-closer filter compares beyond the point: half its step (a 2 x 2
    grid of comparisons) and the bilinear footprint."""
    return 0.5 * float(softness) + 1.0


def directional_shadow(light, bounds, *, size: int):
    """A directional light's shadow view: an orthographic box fitted to ``bounds`` (the
    casters') as seen from the light (its 8 corners in the light's axes, widened so that the
    filter never reads outside the map), and the slot's (texel size, normal offset, depth
    bias, filter step)."""
    f = -np.asarray(light.vector, dtype=np.float64)  # from the light toward the scene
    up = (0.0, 1.0, 0.0) if abs(f[1]) < 0.99 else (1.0, 0.0, 0.0)
    centre = np.asarray(bounds, dtype=np.float64).mean(axis=0)
    view = look_at(centre, f, up)
    corners = bounds_corners(bounds) - centre
    x, y, depth = corners @ view[0, :3], corners @ view[1, :3], corners @ f
    extent = max(float(np.ptp(x)), float(np.ptp(y)), bounds_radius(bounds) * 1e-3, 1e-9)
    # widen by the filter's reach + 2 texels on each side: ext' = ext / (1 - 2 k / size)
    k = _filter_reach(light.shadow_softness) + 2.0
    half = 0.5 * extent / (1.0 - 2.0 * k / size)
    cx, cy = (x.max() + x.min()) / 2, (y.max() + y.min()) / 2
    pad = 0.01 * max(float(np.ptp(depth)), extent) + 1e-6
    near, far = float(depth.min()) - pad, float(depth.max()) + pad
    proj = orthographic(cx - half, cx + half, cy - half, cy + half, near, far)
    texel = 2.0 * half / size
    bias = SHADOW_DEPTH_BIAS_TEXELS * texel / (far - near)  # window depth is linear here
    params = (texel, SHADOW_OFFSET_TEXELS, bias, float(light.shadow_softness))
    return [proj @ view], params


def cube_guard(softness: float) -> int:
    """Texels each cube face's tile reaches past its 90 degrees, so that the filter's
    comparisons near a face's edge read that face's own depths."""
    return int(math.ceil(_filter_reach(softness))) + 1


def point_shadow(light, bounds, *, size: int):
    """A point light's six cube-face views (perspective, 90 degrees plus a guard band of
    :func:`cube_guard` texels, near and far planes holding ``bounds``), each rendered into a
    tile of ``size`` texels of the map, and the slot's (texel size per unit of distance along
    the face's axis, normal offset, depth bias, filter step)."""
    pos = np.asarray(light.vector, dtype=np.float64)
    b = np.asarray(bounds, dtype=np.float64)
    radius = max(bounds_radius(b), 1e-9)
    nearest = float(np.linalg.norm(pos - np.clip(pos, b[0], b[1])))  # 0 inside the box
    farthest = float(np.linalg.norm(bounds_corners(b) - pos, axis=1).max())
    near = max(0.5 * nearest, 1e-2 * radius)
    far = max(farthest * 1.01, near * 1.01 + 1e-6)
    g = cube_guard(light.shadow_softness)
    tan_half = size / (size - 2.0 * g)
    proj = perspective(tan_half, near, far)
    views = [proj @ look_at(pos, axis, up) for axis, up in CUBE_FACES]
    texel = 2.0 * tan_half / size  # world size of a texel at unit distance along the axis
    mid = max(float(np.linalg.norm(b.mean(axis=0) - pos)), near)
    # window depth per unit of distance at the scene's middle distance: f n / ((f - n) d^2)
    slope = far * near / ((far - near) * mid * mid)
    bias = SHADOW_DEPTH_BIAS_TEXELS * texel * mid * slope
    params = (texel, SHADOW_OFFSET_TEXELS, bias, float(light.shadow_softness))
    return views, params


def shadows_rule(ctx, *, slots) -> dict[str, np.ndarray]:
    """Shadow maps: every shadow-casting light's views and filter settings, from the lights
    and the bounds of what casts shadows (the plan's object ``casters``: a shadow falls only
    within the casters' footprint, and a receiver beyond the views' far plane lies behind
    every caster).

    ``slots``: ``(light index, map size)`` per shadow-casting light (the light's
    ``shadow_softness`` is its filter step). Sets ``u_shadow_matrices`` (every slot's views
    in order: world -> the map's clip space), ``u_shadow_params`` (per slot: texel size,
    normal offset in texels, depth bias, filter step), ``u_shadow_lights`` (per slot: the
    light as ``u_key_light``) and ``u_shadow_intensity`` (per slot: its intensity).
    """
    lights = list(ctx.lights)
    matrices, params, vecs, weights = [], [], [], []
    for index, size in slots:
        light = lights[int(index)]
        if light.kind == "directional":
            views, prm = directional_shadow(light, ctx.bounds, size=int(size))
        else:
            views, prm = point_shadow(light, ctx.bounds, size=int(size))
        matrices += views
        params.append(prm)
        vecs.append(light_vec4(light))
        weights.append(float(light.intensity))
    return {
        "u_shadow_matrices": np.array(matrices),
        "u_shadow_params": np.array(params),
        "u_shadow_lights": np.array(vecs),
        "u_shadow_intensity": np.array(weights),
    }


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
_SHADOW_UNIFORMS = (
    "u_shadow_matrices",
    "u_shadow_params",
    "u_shadow_lights",
    "u_shadow_intensity",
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
        _rule("shadows", shadows_rule, {"lights", "bounds"}, _SHADOW_UNIFORMS, ("slots",)),
    )
}  # fmt: skip
