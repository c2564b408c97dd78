"""The render plan: a frame's passes as data (after Filament's FrameGraph).

A :class:`Plan` lists the render targets of a frame and its passes in order. A
:class:`Pass` names the targets it draws into and its render state (clear colour and depth,
depth test and writes, colour writes, blending, culling); it holds :class:`Draw` items,
each a program (shader files and define set), the textures it samples (a target an earlier
pass wrote, or an input such as the tone texture) and its uniforms. A uniform is a fixed
:class:`Value`, a :class:`FromRule` (an output of a :class:`RuleCall`, evaluated for every
frame from the :class:`FrameContext`: camera, bounds, lights, time; see
:mod:`tonekit.renderer.rules`), or a :class:`PerMesh` value (the mesh's own material or matrix).

:func:`render_plan` builds the plan of :meth:`tonekit.renderer.Renderer.render` from a look and
the tone texture's shape, :func:`shade_plan` the plan of :meth:`tonekit.renderer.Renderer.shade`;
the renderer runs them (``Renderer._run``). The exports write a plan into ``look.json``
(:meth:`Plan.to_data`) and each target runs it: ``look.js``, the GLSL README's recipe and
the Blender script.

Extending it: a pass that writes a target and a later pass that samples it (a shadow map)
is two :class:`Pass` entries and a :class:`Target`; several objects with their own looks
are several :class:`Draw` items in a pass, each with its own program, textures and rule
calls (``RuleCall.object`` names the object whose bounds the rule reads).

Examples
--------
>>> from tonekit.renderer import Look
>>> plan = render_plan(Look(detail_source="depth", alpha="front"), ToneShape(), aovs=True)
>>> [p.name for p in plan.passes]
['aov', 'depth', 'color', 'output']
>>> plan.rules["depth_range"].args
{'z_min': None, 'z_max': None, 'r': None}
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from . import rules as _rules
from ._validate import LookError
from .gpu import srgb_to_linear
from .look import FIELD, _outline_from, look_defines
from .programs import UniformSpec, define_set
from .sources import BY_DEFINE, X_SOURCE
from .uniforms import OUTPUT_UNIFORMS, UNIFORMS, ToneShape

__all__ = [
    "BLEND_OIT",
    "BLEND_OVER",
    "Draw",
    "FrameContext",
    "FromRule",
    "Pass",
    "PerMesh",
    "Plan",
    "RuleCall",
    "State",
    "Target",
    "ToneShape",
    "Value",
    "evaluate_rules",
    "premultiplied_background",
    "render_plan",
    "shade_plan",
]

#: Bumped when the meaning of a field of :meth:`Plan.to_data` changes.
PLAN_FORMAT = 1

#: Blend factors (source rgb, destination rgb, source alpha, destination alpha):
#: premultiplied "over", and weighted blended OIT (rgb and the weight add up, alpha
#: multiplies the destination by 1 - a: the revealage).
BLEND_OVER = ("one", "one_minus_src_alpha", "one", "one_minus_src_alpha")
BLEND_OIT = ("one", "one", "zero", "one_minus_src_alpha")


# -------------------------------------------------------------------------- the context
@dataclass(frozen=True)
class FrameContext:
    """What the rules of a frame read: the camera, the bounds ((2, 3) world min/max) of the
    object a rule is evaluated for, the lights (the first is the key light), the time (in
    tone-texture frames) and the frame size (width, height)."""

    camera: object
    bounds: np.ndarray
    lights: tuple
    time: float = 0.0
    size: tuple[int, int] = (512, 512)

    def replace(self, **changes) -> FrameContext:
        return dataclasses.replace(self, **changes)


# ----------------------------------------------------------------------- uniform sources
@dataclass(frozen=True)
class Value:
    """A uniform fixed for the plan (by the look, the tone texture or the target)."""

    value: object


@dataclass(frozen=True)
class FromRule:
    """A uniform set by rule call ``call`` of the plan (its output ``output``; with ``index``,
    that element of the output: one shadow view of ``u_shadow_matrices``)."""

    call: str
    output: str
    index: int | None = None


@dataclass(frozen=True)
class PerMesh:
    """A uniform each mesh has its own value of: ``base_color`` (its material colour,
    linear rgb and alpha), ``model_matrix`` / ``normal_matrix`` (exports: the mesh's
    transform; tonekit draws world-space vertices), ``object_index`` (a scene: the index of
    the object the mesh belongs to, the AOV ``object``)."""

    what: str


@dataclass(frozen=True)
class RuleCall:
    """Rule ``rule`` of :data:`tonekit.renderer.rules.RULES` with fixed ``args`` (the look's
    explicit parameters; None = automatic), evaluated with the bounds of ``object``."""

    rule: str
    args: Mapping = field(default_factory=dict)
    object: str = "model"

    def evaluate(self, ctx: FrameContext) -> dict:
        return _rules.RULES[self.rule](ctx, **self.args)


# ------------------------------------------------------------------------ targets, passes
@dataclass(frozen=True)
class Target:
    """A render target: ``color`` (``components`` of ``dtype``), ``depth``, or ``shadow``
    (a depth texture sampled with depth comparison: a shadow map), with ``samples``
    (1 = single-sample). A multisampled target is resolved to a single-sample texture when
    a later pass samples it: once per frame, and only targets sampled. ``size`` (width,
    height): None is the frame's. ``clear``: the colour a pass that clears its targets
    clears this one with (None: the pass's clear colour)."""

    kind: str = "color"
    components: int = 4
    dtype: str = "f4"
    samples: int = 1
    meaning: str = field(default="", compare=False)
    size: tuple[int, int] | None = None
    clear: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class State:
    """A pass's render state. ``clear_color`` clears every colour target of the pass (its
    colour targets even when ``color_write`` is off), ``clear_depth`` its depth target;
    ``depth_test`` is ``"less"``, ``"lequal"`` or None (off); ``blend`` the four factors
    (:data:`BLEND_OVER`, :data:`BLEND_OIT`) or None; ``cull`` ``"back"``/``"front"``/None;
    ``viewport`` (x, y, width, height) in the targets' texels, None = all of them (a point
    light's cube face draws into its tile of the shadow map)."""

    clear_color: tuple | None = None
    clear_depth: float | None = None
    depth_test: str | None = None
    depth_write: bool = False
    color_write: bool = True
    blend: tuple[str, str, str, str] | None = None
    cull: str | None = None
    viewport: tuple[int, int, int, int] | None = None


@dataclass(frozen=True)
class Draw:
    """One program drawn in a pass: over the meshes of ``geometry`` (an object name) or
    one full-screen triangle (``"fullscreen"``). ``textures``: sampler uniform -> the
    target or input it samples; ``uniforms``: every other uniform the program reads."""

    program: str
    vertex: str
    fragment: str
    defines: Mapping[str, object]
    uniforms: Mapping[str, Value | FromRule | PerMesh]
    textures: Mapping[str, str] = field(default_factory=dict)
    geometry: str = "model"

    @property
    def fullscreen(self) -> bool:
        return self.geometry == "fullscreen"


@dataclass(frozen=True)
class Pass:
    """Draws into ``targets`` (colour, in attachment order) and ``depth`` with ``state``."""

    name: str
    targets: tuple[str, ...]
    depth: str | None
    state: State
    draws: tuple[Draw, ...]

    def samples(self) -> set[str]:
        """Every target or input this pass samples."""
        return {res for d in self.draws for res in d.textures.values()}


@dataclass(frozen=True)
class Plan:
    """A frame: ``targets``, ``inputs`` (resource -> what it is), ``rules`` (call id ->
    :class:`RuleCall`), ``passes`` in order, the ``output`` target (straight sRGB) and
    ``aovs`` (AOV name -> (target, first channel, channel count) of what a read-back
    returns); ``background`` is the look's background, premultiplied linear RGBA."""

    targets: Mapping[str, Target]
    inputs: Mapping[str, str]
    rules: Mapping[str, RuleCall]
    passes: tuple[Pass, ...]
    output: str
    aovs: Mapping[str, tuple[str, int, int]]
    background: tuple[float, float, float, float]

    def sampled(self) -> set[str]:
        """Targets some pass samples (a multisampled one is resolved for it)."""
        return {res for p in self.passes for res in p.samples() if res in self.targets}

    def programs(self) -> dict[str, Draw]:
        """The first draw of each program name (the exports write one file per program)."""
        out: dict[str, Draw] = {}
        for p in self.passes:
            for d in p.draws:
                out.setdefault(d.program, d)
        return out

    def to_data(self) -> dict:
        """The plan as plain data (``look.json``'s ``plan``; documented in
        ``docs/plan.md``)."""
        return {
            "format": PLAN_FORMAT,
            "targets": {k: _optional_data(t, ("size", "clear")) for k, t in self.targets.items()},
            "inputs": dict(self.inputs),
            "rules": {
                k: {"rule": c.rule, "args": _data(dict(c.args)), "object": c.object}
                for k, c in self.rules.items()
            },
            "passes": [_pass_data(p) for p in self.passes],
            "output": self.output,
            "aovs": {k: list(v) for k, v in self.aovs.items()},
            "background": _data(self.background),
        }


def _data(value):
    """JSON-friendly: arrays and tuples as lists of floats, ints and None kept."""
    if isinstance(value, np.ndarray):
        return _data(value.tolist())
    if isinstance(value, Mapping):
        return {k: _data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_data(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer, int)) and not isinstance(value, bool):
        return int(value)
    return value


def _optional_data(obj, optional: tuple[str, ...]) -> dict:
    """A dataclass as plain data, its ``optional`` fields left out while they are None (so
    that a plan without them writes what it always wrote)."""
    out = _data(dataclasses.asdict(obj))
    return {k: v for k, v in out.items() if not (k in optional and v is None)}


def _uniform_data(name: str, src) -> dict:
    u = UNIFORMS.get(name) or OUTPUT_UNIFORMS.get(name)
    out = {"type": u.glsl if u is not None else ""}
    if isinstance(src, Value):
        out["value"] = _data(src.value)
    elif isinstance(src, FromRule):
        out.update(rule=src.call, output=src.output)
        if src.index is not None:
            out["index"] = src.index
    else:
        out["per_mesh"] = src.what
    return out


def _pass_data(p: Pass) -> dict:
    return {
        "name": p.name,
        "targets": list(p.targets),
        "depth": p.depth,
        "state": _optional_data(p.state, ("viewport",)),
        "draws": [
            {
                "program": d.program,
                "geometry": d.geometry,
                "defines": {k: (None if v is None else _data(v)) for k, v in d.defines.items()},
                "textures": dict(d.textures),
                "uniforms": {k: _uniform_data(k, v) for k, v in sorted(d.uniforms.items())},
            }
            for d in p.draws
        ],
    }


# ----------------------------------------------------------------- uniform contracts
def _flag_set(dset) -> set[str]:
    return {k for k, _ in dset}


_PATTERN_FLAGS = frozenset({"PATTERN_UV", "PATTERN_OBJECT", "PATTERN_SCREEN"})


def _tone_uniforms(flags: set[str]) -> set[str]:
    """The tone texture's uniforms: an art map's shape and scale, or an animation's frames."""
    if flags & _PATTERN_FLAGS:
        return {"u_tone", "u_tam_shape", "u_pattern_scale"}
    if "ANIMATED" not in flags:
        return {"u_tone"}
    if "XT_TONE_STRAIGHT" in flags:  # exports: the frames stacked in one image
        return {"u_tone", "u_tone_frames", "u_tone_frame_count"}
    return {"u_tone", "u_tone_frames"}


def _source_uniforms(flags: set[str]) -> set[str]:
    """The uniforms of every source (x, D, shape) a define set selects, from their tables."""
    return {u for flag in flags if flag in BY_DEFINE for u in BY_DEFINE[flag].uniforms}


#: x sources that read every light (the others read the key light alone).
_ALL_LIGHT_SOURCES = frozenset({"X_SOURCE_LAMBERT_SUM", "X_SOURCE_LIGHT_DIRECTION_NORMAL"})
#: Most shadow-casting lights of a frame (the shaders' u_shadow_map0..3).
MAX_SHADOW_SLOTS = 4


def shadow_uniforms(dset) -> tuple[set[str], set[str]]:
    """(required, optional) shadow uniforms of a mesh program's define set: the slots of the
    lights its x source reads (and the key light's, for the AOV ``shadow``) are sampled, the
    other slots' maps are declared but unused."""
    values = dict(dset)
    if "XT_SHADOWS" not in values:
        return set(), set()
    slots = int(values["XT_SHADOWS"])
    flags = set(values)
    every = bool(flags & _ALL_LIGHT_SOURCES)
    used = {k for k in range(slots) if every or int(values[f"XT_SHADOW_LIGHT{k}"]) == 0}
    req = {"u_shadow_matrices", "u_shadow_params", "u_shadow_lights"}
    req |= {f"u_shadow_map{k}" for k in used}
    if "X_SOURCE_LIGHT_DIRECTION_NORMAL" in flags:
        req.add("u_shadow_intensity")
    return req, {f"u_shadow_map{k}" for k in range(slots)} - req


def xtoon_uniforms(dset) -> UniformSpec:
    """Uniforms the uber-program requires for a define set: each pass's own, plus those of
    every source the set selects (read from the source tables, like the GLSL's #ifdefs)."""
    d = _flag_set(dset)
    req = {"u_view_proj"}
    optional = {"u_eye", "u_forward"}
    if "PASS_DEPTH" in d:
        if "XT_MODEL_MATRIX" in d:  # exports: the normal matrix is declared but unused
            return UniformSpec(frozenset(req | {"u_model"}), frozenset({"u_normal_matrix"}))
        return UniformSpec(frozenset(req), frozenset())
    req |= _tone_uniforms(d)
    req |= _source_uniforms(d)
    shadow_req, shadow_opt = shadow_uniforms(dset)
    req |= shadow_req
    optional |= shadow_opt
    if "XT_MODEL_MATRIX" in d:  # exports
        req |= {"u_model", "u_normal_matrix"}
    if "USE_BLEND" in d:
        req |= {"u_base_texture", "u_base_color"}
    if "PASS_AOV" in d:
        req |= {"u_view", "u_eye", "u_forward"}
        if "AOV_SCENE" in d:
            req.add("u_object")
    if "PASS_OIT" in d:
        req |= {"u_oit_depth", "u_eye", "u_forward"}
    return UniformSpec(frozenset(req), frozenset(optional - req))


def gbuffer_uniforms(dset) -> UniformSpec:
    """Uniforms of the deferred pass: the passes, and those of the sources it selects."""
    d = _flag_set(dset)
    req = {"u_gb_normal", "u_gb_coverage", "u_view", "u_background"} | _tone_uniforms(d)
    if "GB_DEPTH" in d:
        req |= {"u_gb_depth", "u_ray_x", "u_ray_y", "u_eye", "u_forward"}
    elif "GB_POSITION" in d:
        req.add("u_gb_position")
    if "GB_UV" in d:
        req.add("u_gb_uv")
    req |= _source_uniforms(d)
    if "USE_BLEND" in d:
        req.add("u_gb_diffuse")
    if "GB_SHADOW" in d:
        req.add("u_gb_shadow")
    return UniformSpec(frozenset(req), frozenset({"u_eye", "u_forward"} - req))


def composite_uniforms(dset) -> UniformSpec:
    """Uniforms of the output pass: its inputs, the OIT resolve's, the outline's."""
    d = _flag_set(dset)
    req = {"u_color"}
    if "COMPOSITE_OIT" in d:
        req |= {"u_oit_weight", "u_under" if "COMPOSITE_OIT_UNDER" in d else "u_background"}
    if "USE_OUTLINE" in d:
        req |= {
            "u_aov_a",
            "u_aov_b",
            "u_outline_radius",
            "u_outline_r2",
            "u_outline_color",
            "u_depth_threshold",
            "u_normal_cos",
        }
        if "OUTLINE_OBJECTS" in d:
            req.add("u_aov_d")
    return UniformSpec(frozenset(req))


#: Fragment shader -> the uniform contract of its programs.
SPECS: dict[str, Callable] = {
    "xtoon.frag.glsl": xtoon_uniforms,
    "gbuffer.frag.glsl": gbuffer_uniforms,
    "composite.frag.glsl": composite_uniforms,
}
#: Uniforms that are samplers: bound to a texture (``Draw.textures``), not set by value.
SAMPLERS = frozenset(
    name
    for table in (UNIFORMS, OUTPUT_UNIFORMS)
    for name, u in table.items()
    if u.glsl == "sampler"
) | {
    "u_gb_normal",
    "u_gb_coverage",
    "u_gb_depth",
    "u_gb_position",
    "u_gb_uv",
    "u_gb_diffuse",
    "u_gb_shadow",
}


# --------------------------------------------------------------------- values of a look
def premultiplied_background(background) -> tuple[float, float, float, float]:
    """The background (sRGB straight RGBA) as the colour targets are cleared with it:
    premultiplied linear RGBA."""
    bg = np.asarray(background, dtype=np.float64)
    return (*(srgb_to_linear(bg[:3]) * bg[3]), bg[3])


def outline_uniforms(outline) -> dict[str, object]:
    """The outline's uniforms (see :data:`tonekit.renderer.uniforms.OUTPUT_UNIFORMS`)."""
    return {
        "u_outline_radius": int(math.ceil(outline.width)),
        "u_outline_r2": outline.width**2 + 1e-3,
        "u_outline_color": srgb_to_linear(np.asarray(outline.color, dtype=np.float64)),
        "u_depth_threshold": outline.depth_threshold,
        "u_normal_cos": math.cos(math.radians(outline.normal_threshold)),
    }


def composite_defines(look) -> dict[str, None]:
    """The output pass's defines: weighted blended OIT's resolve, the outline."""
    d: dict[str, None] = {}
    if look.alpha == "layered":
        d["COMPOSITE_OIT"] = None
    if look.outline is not None:
        d["USE_OUTLINE"] = None
    return d


def color_pass_defines(look) -> dict[str, None]:
    """The colour pass's own defines: blended alpha modes write the tone's alpha, the
    opaque one alpha 1; layered writes the weighted blended OIT targets."""
    if look.alpha == "layered":
        return {"PASS_OIT": None}
    blended = look.alpha in ("naive", "front")
    return {"PASS_COLOR": None, **({"USE_ALPHA": None} if blended else {})}


#: What the exported programs need that tonekit's own do not: meshes with a model matrix,
#: vertex data in glTF's conventions, the tone image as engines load a PNG.
EXPORT_DEFINES = {"XT_MODEL_MATRIX": None, "XT_GLTF_INPUTS": None, "XT_TONE_STRAIGHT": None}

#: Uniform -> the rule that sets it (each rule's outputs, from the rule table).
_RULE_OF = {u: name for name, r in _rules.RULES.items() for u in r.sets}
#: Per-mesh uniforms.
_PER_MESH = {
    "u_base_color": "base_color",
    "u_model": "model_matrix",
    "u_normal_matrix": "normal_matrix",
    "u_object": "object_index",
}
#: Sampler -> the input it samples (mesh programs; the tone input is the part's own).
_MESH_TEXTURES = {"u_tone": "tone", "u_base_texture": "material.base_texture"}


# ------------------------------------------------------------------- what a plan draws
@dataclass(frozen=True)
class FrameSettings:
    """What a frame has once, whatever it draws: the ``background`` (sRGB, straight RGBA),
    the colour target's MSAA ``samples``, the ``outline`` (an :class:`~tonekit.renderer.Outline`,
    None for none; a scene's also follows the edges between objects) and the texels of a
    shadow map's side (``shadow_map_size``; a point light's six faces take a 3 x 2 map of
    tiles half that side; None: :func:`auto_shadow_map_size` of the frame). A look's own
    background, samples and outline are a one-object frame's (:meth:`of_look`); a scene's
    objects keep the frame's."""

    background: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    samples: int = 4
    outline: object = None
    shadow_map_size: int | None = None

    def __post_init__(self):
        s = object.__setattr__
        s(self, "background", FIELD["background"].check(self.background, where="background"))
        s(self, "samples", FIELD["samples"].check(self.samples, where="samples"))
        s(self, "outline", _outline_from(self.outline))
        size = self.shadow_map_size
        if size is None:
            return
        if (
            isinstance(size, bool)
            or not isinstance(size, int | np.integer)
            or not (MIN_SHADOW_MAP <= size <= MAX_SHADOW_MAP)
        ):
            raise LookError(
                "shadow_map_size",
                f"expected an integer in [{MIN_SHADOW_MAP}, {MAX_SHADOW_MAP}], got {size!r}",
            )
        s(self, "shadow_map_size", int(size))

    @classmethod
    def of_look(cls, look, *, shadow_map_size: int | None = None) -> FrameSettings:
        """A one-object frame: the look's background, samples and outline."""
        return cls(look.background, look.samples, look.outline, shadow_map_size)

    def shadow_map_side(self, size: tuple[int, int]) -> int:
        """The shadow map side of a frame of ``size`` (width, height): the one asked for, or
        :func:`auto_shadow_map_size`."""
        return self.shadow_map_size or auto_shadow_map_size(size)


#: Shadow map sides a frame may ask for, in texels.
MIN_SHADOW_MAP, MAX_SHADOW_MAP = 64, 8192


def auto_shadow_map_size(size: tuple[int, int]) -> int:
    """A shadow map side for a frame of ``size``: twice its larger side, in [256, 4096] (a
    scene framed by the camera gets about two texels a pixel across it; a larger map costs
    its pass and gains nothing the frame can show).

    >>> auto_shadow_map_size((512, 384)), auto_shadow_map_size((4000, 3000))
    (1024, 4096)
    """
    return int(min(4096, max(256, 2 * max(int(size[0]), int(size[1])))))


@dataclass(frozen=True)
class PlanPart:
    """Meshes a plan draws with one look: ``name`` is the draws' geometry (the meshes the
    executor is given under that name, one object's or a batch of objects sharing the
    look), ``tone`` the shape of its tone texture, ``receives_shadows`` whether its x takes
    the shadow maps' visibility."""

    name: str
    look: object
    tone: ToneShape = ToneShape()
    receives_shadows: bool = True


@dataclass(frozen=True)
class ShadowSlot:
    """A shadow-casting light of a frame: its index among the lights, its kind and the texels
    of one of its views' sides (a directional light's map; a point light's tile of six)."""

    light: int
    kind: str
    size: int

    @property
    def views(self) -> int:
        return _rules.SHADOW_VIEWS[self.kind]

    @property
    def target_size(self) -> tuple[int, int]:
        """The map's (width, height): a point light's faces tiled 3 x 2."""
        return (3 * self.size, 2 * self.size) if self.kind == "point" else (self.size,) * 2


def shadow_slots(lights, shadow_map_size: int = 1024) -> tuple[ShadowSlot, ...]:
    """The shadow slots of a frame's lights: one per light with ``shadows`` (at most
    :data:`MAX_SHADOW_SLOTS`), a point light's tiles half ``shadow_map_size``."""
    slots = tuple(
        ShadowSlot(i, li.kind, shadow_map_size // 2 if li.kind == "point" else shadow_map_size)
        for i, li in enumerate(lights)
        if getattr(li, "shadows", False)
    )
    if len(slots) > MAX_SHADOW_SLOTS:
        raise LookError(
            "lights",
            f"{len(slots)} lights cast shadows; a frame takes at most {MAX_SHADOW_SLOTS}",
        )
    return slots


def shadow_defines(slots: tuple[ShadowSlot, ...]) -> dict[str, object]:
    """The defines that describe a frame's shadow slots to the mesh programs."""
    d: dict[str, object] = {"XT_SHADOWS": len(slots)}
    first = 0
    for k, slot in enumerate(slots):
        d[f"XT_SHADOW_LIGHT{k}"] = slot.light
        d[f"XT_SHADOW_VIEWS{k}"] = slot.views
        d[f"XT_SHADOW_FIRST{k}"] = first
        first += slot.views
    d["XT_SHADOW_VIEW_COUNT"] = first
    return d


def _reads_slots(look, slots: tuple[ShadowSlot, ...]) -> bool:
    """Whether a program of ``look`` samples any slot: its x source's lights' (every light
    for the summing sources, else the key light, which the AOV ``shadow`` reads too)."""
    every = X_SOURCE[look.x_source].define in _ALL_LIGHT_SOURCES
    return any(every or s.light == 0 for s in slots)


class _Calls:
    """The rule calls of a plan, by id: a call made again with the same rule, arguments and
    object is the same call; another call of a rule already called gets the part's name."""

    def __init__(self):
        self.calls: dict[str, RuleCall] = {}

    def add(self, call: RuleCall, part: str) -> str:
        for key, known in self.calls.items():
            if known == call:
                return key
        key = call.rule if call.rule not in self.calls else f"{call.rule}.{part}"
        n = 2
        while key in self.calls:
            key, n = f"{call.rule}.{part}.{n}", n + 1
        self.calls[key] = call
        return key


class _Builder:
    """Writes the draws of one part of a plan, collecting their rule calls in ``calls``.

    ``frame_object`` is the object whose bounds the frame's rules read (the depth and focus
    ranges, the OIT depth, the pattern scale: ``model`` for one object, ``scene`` for a
    scene), ``own_object`` the one the part's shape abstraction reads (its own)."""

    def __init__(
        self,
        look,
        tone: ToneShape,
        calls: _Calls | None = None,
        *,
        part: str = "model",
        tone_input: str = "tone",
        frame_object: str = "model",
        own_object: str = "model",
    ):
        self.look, self.tone = look, tone
        self.calls = calls if calls is not None else _Calls()
        self.part, self.tone_input = part, tone_input
        self.frame_object, self.own_object = frame_object, own_object
        self.ids: dict[str, str] = {}
        self.params = dict(look.accepted_params)
        self.params.update(look.params)
        self.fixed = self._fixed_values()

    def _call(self, rule: str, args: Mapping) -> str:
        obj = self.own_object if rule == "shape_bounds" else self.frame_object
        self.ids[rule] = self.calls.add(RuleCall(rule, args, obj), self.part)
        return self.ids[rule]

    def _fixed_values(self) -> dict[str, object]:
        """Uniforms the look and the tone texture fix; the automatic source parameters
        (depth and focus ranges) become rule calls instead."""
        look, tone, out = self.look, self.tone, {}
        for src in look.sources:
            if src.rule:
                args = {a: self.params[a] for a in _rules.RULES[src.rule].args}
                if _rules.RULES[src.rule].is_automatic(args):
                    self._call(src.rule, args)
                    continue
                out.update(_rules.RULES[src.rule](None, **args))  # nothing automatic
            else:
                out.update(src.values(self.params))
        out["u_shape_amount"] = look.shape_amount
        out["u_tone_frame_count"] = float(tone.frames)
        if tone.tam is not None:
            out["u_tam_shape"] = (float(tone.tam[0]), float(tone.tam[1]))
        out["u_model"], out["u_normal_matrix"] = np.eye(4), np.eye(3)
        return out

    def call_for(self, rule: str) -> str:
        """The id of the plan's call of ``rule`` (made with its arguments on first use)."""
        if rule not in self.ids:
            args: dict[str, object] = {}
            if rule == "pattern_scale":
                args = {
                    "space": self.look.pattern_space,
                    "scale": self.look.pattern_scale,
                    "tam_size": tuple(self.tone.tam_size),
                }
            elif rule == "tone_frames":
                args = {"frames": self.tone.frames}
            self._call(rule, args)
        return self.ids[rule]

    def uniforms(self, names, *, per_mesh: bool) -> dict[str, Value | FromRule | PerMesh]:
        out: dict[str, Value | FromRule | PerMesh] = {}
        for name in sorted(names):
            if name in SAMPLERS:
                continue
            if per_mesh and name in _PER_MESH:
                out[name] = PerMesh(_PER_MESH[name])
            elif name in self.fixed:
                out[name] = Value(self.fixed[name])
            elif name in _RULE_OF:
                rule = _RULE_OF[name]
                out[name] = FromRule(self.call_for(rule), name)
            else:
                raise AssertionError(f"no value or rule for uniform {name}")
        return out

    def mesh_draw(
        self, program: str, defines: dict, *, export: bool, textures: Mapping | None = None
    ) -> Draw:
        if export:
            defines = {**defines, **EXPORT_DEFINES}
        spec = xtoon_uniforms(_dset(defines))
        names = spec.required | spec.optional
        sampled = {s: r for s, r in _MESH_TEXTURES.items() if s in names}
        if "u_tone" in sampled:
            sampled["u_tone"] = self.tone_input
        sampled.update({s: r for s, r in (textures or {}).items() if s in names})
        return Draw(
            program,
            "xtoon.vert.glsl",
            "xtoon.frag.glsl",
            defines,
            self.uniforms(names, per_mesh=True),
            sampled,
            geometry=self.part,
        )


def _dset(defines: Mapping) -> frozenset:
    return define_set(defines)


#: The AOVs a read-back returns: name -> (target, first channel, channel count).
AOV_LAYOUT = {
    "alpha": ("aov_a", 2, 1),
    "x": ("aov_a", 0, 1),
    "D": ("aov_a", 1, 1),
    "depth": ("aov_b", 3, 1),
    "normal": ("aov_b", 0, 3),
    "coverage": ("aov_a", 3, 1),
    "uv": ("aov_c", 0, 2),
}
#: The AOVs a scene adds (and a frame with cast shadows): the object's index (-1 where there
#: is none) and the key light's visibility (1 lit, 0 blocked).
SCENE_AOV_LAYOUT = {"object": ("aov_d", 0, 1), "shadow": ("aov_d", 1, 1)}
_AOV_TARGETS = {
    "aov_a": Target(meaning="x, D, alpha, coverage of the nearest surface"),
    "aov_b": Target(meaning="view-space shading normal, depth along the view axis"),
    "aov_c": Target(components=2, meaning="texture coordinates u, v"),
}
_SCENE_AOV_TARGET = Target(
    components=2,
    meaning="the nearest surface's object index (-1 where none) and key light visibility",
    clear=(-1.0, 0.0, 0.0, 0.0),
)
_OUTPUT = Target(meaning="the frame: straight-alpha sRGB")
#: The single-sample targets of every plan (the renderer makes them up front).
STANDARD_TARGETS = {**_AOV_TARGETS, "aov_depth": Target("depth"), "output": _OUTPUT}
#: Geometry names a scene plan gives meaning to: not a part's name.
RESERVED_GEOMETRY = frozenset({"fullscreen", "casters", "scene"})


def _output_draw(
    frame: FrameSettings,
    layered: bool,
    color: str,
    background,
    *,
    oit: tuple[str, str] = ("color", "oit_weight"),
    under: str | None = None,
    objects: bool = False,
) -> Draw:
    """The output pass: the OIT resolve (over the background, or over ``under``: the other
    passes' colour), the outline (``objects``: also between objects), un-premultiply, sRGB."""
    defines: dict[str, None] = {}
    textures = {"u_color": oit[0] if layered else color}
    uniforms: dict[str, Value | FromRule | PerMesh] = {}
    if layered:
        defines["COMPOSITE_OIT"] = None
        textures["u_oit_weight"] = oit[1]
        if under is not None:
            defines["COMPOSITE_OIT_UNDER"] = None
            textures["u_under"] = under
        else:
            uniforms["u_background"] = Value(background)
    if frame.outline is not None:
        defines["USE_OUTLINE"] = None
        textures.update(u_aov_a="aov_a", u_aov_b="aov_b")
        uniforms.update({k: Value(v) for k, v in outline_uniforms(frame.outline).items()})
        if objects:
            defines["OUTLINE_OBJECTS"] = None
            textures["u_aov_d"] = "aov_d"
    return Draw(
        "output",
        "fullscreen.vert.glsl",
        "composite.frag.glsl",
        defines,
        uniforms,
        textures,
        geometry="fullscreen",
    )


def render_plan(
    look,
    tone: ToneShape | None = None,
    *,
    aovs: bool = True,
    export: bool = False,
    shadows: tuple[ShadowSlot, ...] = (),
) -> Plan:
    """The plan of :meth:`tonekit.renderer.Renderer.render` for ``look`` and a tone texture of
    shape ``tone`` (its frames, or an art map's levels, rows and size): one object,
    ``model``, with the look's background, samples and outline.

    ``aovs``: the AOV pass is drawn (it also is for an outline, which is found in it);
    ``export``: the mesh programs take the export switches (:data:`EXPORT_DEFINES`) and
    their per-mesh model matrices, as the exported shaders do; ``shadows``: the shadow
    slots of the lights (:func:`shadow_slots`), each a shadow pass before the others, and
    the AOVs ``object`` and ``shadow``.

    Passes: ``aov`` (single-sample, exact per pixel: x, D, alpha, coverage, normal, depth,
    uv of the nearest surface), then the colour pass into a multisampled target of
    premultiplied linear colour: ``opaque`` (no blending), ``naive`` (alpha blending, depth
    test and writes, in draw order: X^2-Toon Fig. 11's artefact), ``front`` (a ``depth``
    pre-pass, then blending only at the stored depth), ``layered`` (weighted blended OIT:
    accumulation and revealage); then ``output``: OIT resolve, outline from the AOVs,
    un-premultiply, sRGB.
    """
    part = PlanPart("model", look, tone or ToneShape())
    frame = FrameSettings.of_look(look)
    return _frame_plan(
        (part,),
        frame,
        aovs=aovs,
        export=export,
        shadows=shadows,
        scene_aovs=bool(shadows),
        one_object=True,
    )


def _color_state(mode: str, clear: dict) -> State:
    """The colour pass of an alpha mode (``front``: after its depth pre-pass)."""
    if mode == "front":
        return State(depth_test="lequal", depth_write=False, blend=BLEND_OVER)
    if mode == "naive":
        return State(**clear, depth_test="less", depth_write=True, blend=BLEND_OVER)
    return State(**clear, depth_test="less", depth_write=True)


def scene_plan(
    parts,
    frame: FrameSettings,
    *,
    aovs: bool = True,
    export: bool = False,
    shadows: tuple[ShadowSlot, ...] = (),
) -> Plan:
    """The plan of a frame of several parts (:class:`PlanPart`: meshes with one look each,
    in draw order) in one depth buffer: :meth:`tonekit.renderer.Renderer.render_scene`'s.

    Every part has its own programs, tone texture input (``tone.<name>``; ``tone`` for a
    single part) and rule calls. The frame's rules (camera, lights, depth and focus ranges,
    OIT depth, pattern scale) read the bounds of the object ``scene`` (the whole scene), a
    part's shape abstraction its own (the object named as the part); programs are named
    ``<pass program>.<part>`` (``look.ground``).

    Passes: a shadow pass per slot of ``shadows`` (a point light's: one per cube face, into
    its tile), depth only, of every part that casts shadows (geometry ``casters``); the
    ``aov`` pass of every part (with ``scene_aovs``, the AOVs ``object`` and ``shadow``
    too); then the colour passes by alpha mode. When every part has one mode, the passes
    are :func:`render_plan`'s for it, each part a draw. Mixed modes draw the opaque parts
    (``color``), the ``front`` parts (a ``depth`` pre-pass into the same depth buffer,
    then ``color_front``), the ``naive`` ones (``color_naive``) and last the ``layered`` ones
    (``color_layered``: OIT, depth-tested against the others, resolved over their colour in
    the output pass). Then ``output``: OIT resolve, outline (between objects too), sRGB.
    The AOVs add ``object`` and ``shadow``.
    """
    return _frame_plan(
        parts, frame, aovs=aovs, export=export, shadows=shadows, scene_aovs=True, one_object=False
    )


def _frame_plan(
    parts,
    frame: FrameSettings,
    *,
    aovs: bool,
    export: bool,
    shadows,
    scene_aovs: bool,
    one_object: bool,
) -> Plan:
    """:func:`scene_plan`, or with ``one_object`` :func:`render_plan`'s one part ``model``
    (its programs named by pass alone, its tone input ``tone``, its rules on ``model``)."""
    parts = tuple(parts)
    if not parts:
        raise LookError("objects", "a frame needs at least one part to draw")
    names = [p.name for p in parts]
    if len(set(names)) != len(names) or set(names) & RESERVED_GEOMETRY:
        raise LookError(
            "objects", f"part names must be unique and not {sorted(RESERVED_GEOMETRY)}, got {names}"
        )
    single = one_object
    if single and len(parts) != 1:
        raise LookError("objects", "a one-object plan draws one part")
    frame_object = "model" if single else "scene"
    calls = _Calls()
    builders = [
        _Builder(
            p.look,
            p.tone,
            calls,
            part=p.name,
            tone_input="tone" if single else f"tone.{p.name}",
            frame_object=frame_object,
            own_object=frame_object if single else p.name,
        )
        for p in parts
    ]
    bg = premultiplied_background(frame.background)
    ms = frame.samples
    targets: dict[str, Target] = {}
    passes: list[Pass] = []
    with_aovs = aovs or frame.outline is not None
    receive: dict[str, dict] = {}  # part -> its shadow defines and map textures
    if shadows:
        if len(shadows) > MAX_SHADOW_SLOTS:
            raise LookError("lights", f"a frame takes at most {MAX_SHADOW_SLOTS} shadow slots")
        key, shadow_passes = _shadow_passes(shadows, targets, calls, export=export)
        passes += shadow_passes
        for b in builders:  # the receivers read the same call's views
            b.ids["shadows"] = key
        sdefs = shadow_defines(shadows)
        maps = {f"u_shadow_map{k}": f"shadow{k}" for k in range(len(shadows))}
        for p in parts:
            if p.receives_shadows:
                receive[p.name] = {"defines": sdefs, "textures": maps}

    def prog(base: str, b: _Builder) -> str:
        return base if single else f"{base}.{b.part}"

    def draw(b: _Builder, program: str, pass_defines: dict) -> Draw:
        part = next(p for p in parts if p.name == b.part)
        animated = b.tone.frames > 1 and b.tone.tam is None
        if "PASS_DEPTH" in pass_defines:  # the depth pre-pass: positions only
            return b.mesh_draw(program, dict(pass_defines), export=export)
        defines = {**look_defines(b.look, animated=animated), **pass_defines}
        shadow = receive.get(b.part)
        textures = None
        if shadow is not None and _reads_slots(part.look, shadows):
            defines.update(shadow["defines"])
            textures = shadow["textures"]
        return b.mesh_draw(program, defines, export=export, textures=textures)

    if with_aovs:
        targets.update(_AOV_TARGETS)
        outs = ("aov_a", "aov_b", "aov_c")
        aov_defines = {"PASS_AOV": None}
        if scene_aovs:
            targets["aov_d"] = _SCENE_AOV_TARGET
            outs += ("aov_d",)
            aov_defines["AOV_SCENE"] = None
        targets["aov_depth"] = STANDARD_TARGETS["aov_depth"]
        passes.append(
            Pass(
                "aov",
                outs,
                "aov_depth",
                State((0.0, 0.0, 0.0, 0.0), 1.0, "less", True),
                tuple(draw(b, prog("aov", b), aov_defines) for b in builders),
            )
        )
    modes = {p.look.alpha for p in parts}

    targets["color"] = Target(samples=ms, meaning="premultiplied linear colour")
    clear = {"clear_color": bg, "clear_depth": 1.0}
    under = None
    if len(modes) == 1:
        (mode,) = modes
        if mode == "layered":
            targets["oit_weight"] = Target(samples=ms, meaning="OIT weight: r = sum of w a")
            # accumulation 0, revealage 1; the weight target's r = 0
            passes.append(
                Pass(
                    "color",
                    ("color", "oit_weight"),
                    None,
                    State((0.0, 0.0, 0.0, 1.0), blend=BLEND_OIT),
                    tuple(draw(b, prog("look", b), color_pass_defines(b.look)) for b in builders),
                )
            )
        else:
            targets["depth"] = Target("depth", samples=ms)
            if mode == "front":
                # Depth pre-pass: only the nearest surface survives the LEQUAL test below.
                state = State(**clear, depth_test="less", depth_write=True, color_write=False)
                passes.append(
                    Pass(
                        "depth",
                        ("color",),
                        "depth",
                        state,
                        tuple(draw(b, prog("depth", b), {"PASS_DEPTH": None}) for b in builders),
                    )
                )
            passes.append(
                Pass(
                    "color",
                    ("color",),
                    "depth",
                    _color_state(mode, clear),
                    tuple(draw(b, prog("look", b), color_pass_defines(b.look)) for b in builders),
                )
            )
        layered = mode == "layered"
        oit = ("color", "oit_weight")
    else:
        targets["depth"] = Target("depth", samples=ms)
        by_mode = {m: [b for b in builders if b.look.alpha == m] for m in ALPHA_ORDER}
        passes.append(
            Pass(
                "color",
                ("color",),
                "depth",
                _color_state("opaque", clear),
                tuple(
                    draw(b, prog("look", b), color_pass_defines(b.look)) for b in by_mode["opaque"]
                ),
            )
        )
        if by_mode["front"]:
            state = State(depth_test="less", depth_write=True, color_write=False)
            passes.append(
                Pass(
                    "depth",
                    ("color",),
                    "depth",
                    state,
                    tuple(
                        draw(b, prog("depth", b), {"PASS_DEPTH": None}) for b in by_mode["front"]
                    ),
                )
            )
            passes.append(
                Pass(
                    "color_front",
                    ("color",),
                    "depth",
                    _color_state("front", {}),
                    tuple(
                        draw(b, prog("look", b), color_pass_defines(b.look))
                        for b in by_mode["front"]
                    ),
                )
            )
        if by_mode["naive"]:
            passes.append(
                Pass(
                    "color_naive",
                    ("color",),
                    "depth",
                    _color_state("naive", {}),
                    tuple(
                        draw(b, prog("look", b), color_pass_defines(b.look))
                        for b in by_mode["naive"]
                    ),
                )
            )
        layered = bool(by_mode["layered"])
        oit = ("oit_accum", "oit_weight")
        if layered:
            targets["oit_accum"] = Target(
                samples=ms, meaning="OIT accumulation: sum of w a c, revealage"
            )
            targets["oit_weight"] = Target(samples=ms, meaning="OIT weight: r = sum of w a")
            clear_oit = State((0.0, 0.0, 0.0, 1.0), depth_test="less", blend=BLEND_OIT)
            passes.append(
                Pass(
                    "color_layered",
                    oit,
                    "depth",
                    clear_oit,
                    tuple(
                        draw(b, prog("look", b), color_pass_defines(b.look))
                        for b in by_mode["layered"]
                    ),
                )
            )
            under = "color"
    targets["output"] = _OUTPUT
    out = _output_draw(
        frame, layered, "color", bg, oit=oit, under=under, objects=scene_aovs and not single
    )
    passes.append(Pass("output", ("output",), None, State(), (out,)))
    layout = dict(AOV_LAYOUT) if aovs else {}
    if aovs and scene_aovs:
        layout.update(SCENE_AOV_LAYOUT)
    return _plan(calls, targets, passes, aovs=layout, background=bg)


#: Colour passes of a scene with mixed alpha modes, in drawing order.
ALPHA_ORDER = ("opaque", "front", "naive", "layered")


def _shadow_passes(slots, targets, calls: _Calls, *, export: bool) -> tuple[str, list[Pass]]:
    """A depth-only pass per shadow view (a point light's six cube faces into their tiles of
    its map, the first clearing it), drawing every part that casts shadows (``casters``),
    from the view the ``shadows`` rule fits to the scene."""
    key = calls.add(
        RuleCall("shadows", {"slots": tuple((s.light, s.size) for s in slots)}, "casters"),
        "shadows",
    )
    defines = {"PASS_DEPTH": None, **(EXPORT_DEFINES if export else {})}
    uniforms: dict[str, Value | FromRule | PerMesh] = {}
    if export:
        uniforms.update(u_model=PerMesh("model_matrix"), u_normal_matrix=PerMesh("normal_matrix"))
    out: list[Pass] = []
    first = 0
    for k, slot in enumerate(slots):
        name = f"shadow{k}"
        targets[name] = Target(
            "shadow",
            components=1,
            size=slot.target_size,
            meaning=f"light {slot.light}'s shadow map ({slot.kind}"
            + (", six faces tiled 3 x 2)" if slot.views == 6 else ")"),
        )
        for f in range(slot.views):
            view = (f % 3 * slot.size, f // 3 * slot.size, slot.size, slot.size)
            state = State(
                clear_depth=1.0 if f == 0 else None,
                depth_test="less",
                depth_write=True,
                viewport=view if slot.views > 1 else None,
            )
            u = {**uniforms, "u_view_proj": FromRule(key, "u_shadow_matrices", first + f)}
            d = Draw(
                "shadow", "xtoon.vert.glsl", "xtoon.frag.glsl", defines, u, {}, geometry="casters"
            )
            out.append(Pass(name if slot.views == 1 else f"{name}_{f}", (), name, state, (d,)))
        first += slot.views
    return key, out


def _plan(calls: _Calls, targets, passes, *, aovs: Mapping, background) -> Plan:
    inputs = {}
    for p in passes:
        for d in p.draws:
            for res in d.textures.values():
                if res not in targets:
                    inputs[res] = _input_meaning(res)
    return Plan(
        targets=targets,
        inputs=inputs,
        rules=dict(calls.calls),
        passes=tuple(passes),
        output="output",
        aovs=dict(aovs),
        background=background,
    )


def _input_meaning(res: str) -> str:
    if res.startswith("tone."):
        return f"{_INPUTS['tone']} of part {res[5:]!r}"
    return _INPUTS[res]


#: What each input resource is.
_INPUTS = {
    "tone": "the tone texture (or tonal art map)",
    "material.base_texture": "each mesh's base-colour texture (1x1 white if none)",
    "gbuffer.normal": "G-buffer pass: world normal",
    "gbuffer.coverage": "G-buffer pass: coverage",
    "gbuffer.depth": "G-buffer pass: planar depth (silhouettes filled)",
    "gbuffer.position": "G-buffer pass: world position",
    "gbuffer.uv": "G-buffer pass: texture coordinates",
    "gbuffer.diffuse": "G-buffer pass: linear diffuse colour",
    "gbuffer.shadow": "G-buffer pass: the key light's visibility (1 lit, 0 blocked)",
}


def shade_plan(
    look,
    tone: ToneShape | None = None,
    *,
    aovs: bool = True,
    passes: frozenset[str] = frozenset({"normal", "coverage", "depth"}),
) -> Plan:
    """The plan of :meth:`tonekit.renderer.Renderer.shade`: a full-screen pass over G-buffer
    ``passes`` (the names of those given: ``depth`` or ``position``, ``uv``, ``diffuse``,
    ``shadow``: the key light's visibility, which multiplies its term of x)
    writing the colour and the AOVs in the mesh pass's layout; without an outline it writes
    the final frame itself, else the output pass draws the lines from its AOVs."""
    tone = tone or ToneShape()
    b = _Builder(look, tone)
    animated = tone.frames > 1 and tone.tam is None
    defines = {**look_defines(look, animated=animated)}
    if look.alpha == "front":
        defines["USE_ALPHA"] = None
    textures = {
        "u_tone": "tone",
        "u_gb_normal": "gbuffer.normal",
        "u_gb_coverage": "gbuffer.coverage",
    }
    if "depth" in passes:  # the shader rebuilds P = eye + depth * ray
        defines["GB_DEPTH"] = None
        textures["u_gb_depth"] = "gbuffer.depth"
    elif "position" in passes:
        defines["GB_POSITION"] = None
        textures["u_gb_position"] = "gbuffer.position"
    direct = look.outline is None  # no outline: the pass writes the final colour itself
    if direct:
        defines["GB_DIRECT"] = None
    if "uv" in passes and (aovs or not direct or look.pattern_space == "uv"):
        defines["GB_UV"] = None
        textures["u_gb_uv"] = "gbuffer.uv"
    if look.blend:
        textures["u_gb_diffuse"] = "gbuffer.diffuse"
    if "shadow" in passes:  # another renderer's shadow: the key light's visibility
        defines["GB_SHADOW"] = None
        textures["u_gb_shadow"] = "gbuffer.shadow"
    bg = premultiplied_background(look.background)
    spec = gbuffer_uniforms(_dset(defines))
    uniforms = b.uniforms((spec.required | spec.optional) - {"u_background"}, per_mesh=False)
    uniforms["u_background"] = Value(bg)
    draw = Draw(
        "gbuffer",
        "fullscreen.vert.glsl",
        "gbuffer.frag.glsl",
        defines,
        uniforms,
        textures,
        geometry="fullscreen",
    )
    first = "output" if direct else "shaded"
    targets: dict[str, Target] = {"output": _OUTPUT}
    if not direct:
        targets["shaded"] = Target(meaning="premultiplied linear colour over the background")
    with_aovs = aovs or not direct
    if with_aovs:
        targets.update(_AOV_TARGETS)
    outs = (first, "aov_a", "aov_b", "aov_c") if with_aovs else (first,)
    steps = [Pass("gbuffer", outs, None, State(), (draw,))]
    if not direct:
        out = _output_draw(FrameSettings.of_look(look), look.alpha == "layered", "shaded", bg)
        steps.append(Pass("output", ("output",), None, State(), (out,)))
    return _plan(b.calls, targets, steps, aovs=dict(AOV_LAYOUT) if aovs else {}, background=bg)


# ----------------------------------------------------------------------------- running
def evaluate_rules(plan: Plan, ctx: FrameContext, objects: Mapping | None = None) -> dict:
    """Every rule call of ``plan`` evaluated for ``ctx``: call id -> {uniform: value}.
    ``objects``: object name -> bounds, for calls on another object than ``ctx``'s."""
    out = {}
    for key, call in plan.rules.items():
        c = (
            ctx
            if objects is None or call.object not in objects
            else ctx.replace(bounds=objects[call.object])
        )
        out[key] = call.evaluate(c)
    return out


def uniform_values(draw: Draw, results: Mapping) -> dict[str, object]:
    """A draw's uniform values (but the per-mesh ones) from evaluated rules."""
    out = {}
    for name, src in draw.uniforms.items():
        if isinstance(src, Value):
            out[name] = src.value
        elif isinstance(src, FromRule):
            value = results[src.call][src.output]
            out[name] = value if src.index is None else value[src.index]
    return out
