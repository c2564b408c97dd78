"""The render plan: a frame's passes as data (after Filament's FrameGraph).

A :class:`Plan` lists the render targets of a frame and its passes in order. A
:class:`Pass` names the targets it draws into and its render state (clear colour and depth,
depth test and writes, colour writes, blending, culling); it holds :class:`Draw` items,
each a program (shader files and define set), the textures it samples (a target an earlier
pass wrote, or an input such as the tone texture) and its uniforms. A uniform is a fixed
:class:`Value`, a :class:`FromRule` (an output of a :class:`RuleCall`, evaluated for every
frame from the :class:`FrameContext`: camera, bounds, lights, time; see
:mod:`renderer.rules`), or a :class:`PerMesh` value (the mesh's own material or matrix).

:func:`render_plan` builds the plan of :meth:`renderer.Renderer.render` from a look and
the tone texture's shape, :func:`shade_plan` the plan of :meth:`renderer.Renderer.shade`;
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
from .gpu import srgb_to_linear
from .look import look_defines
from .programs import UniformSpec
from .sources import BY_DEFINE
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
    """A uniform set by rule call ``call`` of the plan (its output ``output``)."""

    call: str
    output: str


@dataclass(frozen=True)
class PerMesh:
    """A uniform each mesh has its own value of: ``base_color`` (its material colour,
    linear rgb and alpha), ``model_matrix`` / ``normal_matrix`` (exports: the mesh's
    transform; tonekit draws world-space vertices)."""

    what: str


@dataclass(frozen=True)
class RuleCall:
    """Rule ``rule`` of :data:`renderer.rules.RULES` with fixed ``args`` (the look's explicit
    parameters; None = automatic), evaluated with the bounds of ``object``."""

    rule: str
    args: Mapping = field(default_factory=dict)
    object: str = "model"

    def evaluate(self, ctx: FrameContext) -> dict:
        return _rules.RULES[self.rule](ctx, **self.args)


# ------------------------------------------------------------------------ targets, passes
@dataclass(frozen=True)
class Target:
    """A render target: ``color`` (``components`` of ``dtype``) or ``depth``, with
    ``samples`` (1 = single-sample). A multisampled target is resolved to a single-sample
    texture when a later pass samples it: once per frame, and only targets sampled."""

    kind: str = "color"
    components: int = 4
    dtype: str = "f4"
    samples: int = 1
    meaning: str = field(default="", compare=False)


@dataclass(frozen=True)
class State:
    """A pass's render state. ``clear_color`` clears every colour target of the pass (its
    colour targets even when ``color_write`` is off), ``clear_depth`` its depth target;
    ``depth_test`` is ``"less"``, ``"lequal"`` or None (off); ``blend`` the four factors
    (:data:`BLEND_OVER`, :data:`BLEND_OIT`) or None; ``cull`` ``"back"``/``"front"``/None."""

    clear_color: tuple | None = None
    clear_depth: float | None = None
    depth_test: str | None = None
    depth_write: bool = False
    color_write: bool = True
    blend: tuple[str, str, str, str] | None = None
    cull: str | None = None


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
            "targets": {k: _data(dataclasses.asdict(t)) for k, t in self.targets.items()},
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


def _uniform_data(name: str, src) -> dict:
    u = UNIFORMS.get(name) or OUTPUT_UNIFORMS.get(name)
    out = {"type": u.glsl if u is not None else ""}
    if isinstance(src, Value):
        out["value"] = _data(src.value)
    elif isinstance(src, FromRule):
        out.update(rule=src.call, output=src.output)
    else:
        out["per_mesh"] = src.what
    return out


def _pass_data(p: Pass) -> dict:
    return {
        "name": p.name,
        "targets": list(p.targets),
        "depth": p.depth,
        "state": _data(dataclasses.asdict(p.state)),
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
    if "XT_MODEL_MATRIX" in d:  # exports
        req |= {"u_model", "u_normal_matrix"}
    if "USE_BLEND" in d:
        req |= {"u_base_texture", "u_base_color"}
    if "PASS_AOV" in d:
        req |= {"u_view", "u_eye", "u_forward"}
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
    return UniformSpec(frozenset(req), frozenset({"u_eye", "u_forward"} - req))


def composite_uniforms(dset) -> UniformSpec:
    """Uniforms of the output pass: its inputs, the OIT resolve's, the outline's."""
    d = _flag_set(dset)
    req = {"u_color"}
    if "COMPOSITE_OIT" in d:
        req |= {"u_oit_weight", "u_background"}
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
) | {"u_gb_normal", "u_gb_coverage", "u_gb_depth", "u_gb_position", "u_gb_uv", "u_gb_diffuse"}


# --------------------------------------------------------------------- values of a look
def premultiplied_background(background) -> tuple[float, float, float, float]:
    """The background (sRGB straight RGBA) as the colour targets are cleared with it:
    premultiplied linear RGBA."""
    bg = np.asarray(background, dtype=np.float64)
    return (*(srgb_to_linear(bg[:3]) * bg[3]), bg[3])


def outline_uniforms(outline) -> dict[str, object]:
    """The outline's uniforms (see :data:`renderer.uniforms.OUTPUT_UNIFORMS`)."""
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
}
#: Sampler -> the input it samples (mesh programs).
_MESH_TEXTURES = {"u_tone": "tone", "u_base_texture": "material.base_texture"}


class _Builder:
    """Collects the rule calls of a plan while its draws are written."""

    def __init__(self, look, tone: ToneShape):
        self.look, self.tone = look, tone
        self.calls: dict[str, RuleCall] = {}
        self.params = dict(look.accepted_params)
        self.params.update(look.params)
        self.fixed = self._fixed_values()

    def _fixed_values(self) -> dict[str, object]:
        """Uniforms the look and the tone texture fix; the automatic source parameters
        (depth and focus ranges) become rule calls instead."""
        look, tone, out = self.look, self.tone, {}
        for src in look.sources:
            if src.rule:
                args = {a: self.params[a] for a in _rules.RULES[src.rule].args}
                if _rules.RULES[src.rule].is_automatic(args):
                    self.calls[src.rule] = RuleCall(src.rule, args)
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
        if rule not in self.calls:
            args: dict[str, object] = {}
            if rule == "pattern_scale":
                args = {
                    "space": self.look.pattern_space,
                    "scale": self.look.pattern_scale,
                    "tam_size": tuple(self.tone.tam_size),
                }
            elif rule == "tone_frames":
                args = {"frames": self.tone.frames}
            self.calls[rule] = RuleCall(rule, args)
        return rule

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

    def mesh_draw(self, program: str, defines: dict, *, export: bool) -> Draw:
        if export:
            defines = {**defines, **EXPORT_DEFINES}
        spec = xtoon_uniforms(_dset(defines))
        names = spec.required | spec.optional
        return Draw(
            program,
            "xtoon.vert.glsl",
            "xtoon.frag.glsl",
            defines,
            self.uniforms(names, per_mesh=True),
            {s: r for s, r in _MESH_TEXTURES.items() if s in names},
        )


def _dset(defines: Mapping) -> frozenset:
    from .programs import define_set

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
_AOV_TARGETS = {
    "aov_a": Target(meaning="x, D, alpha, coverage of the nearest surface"),
    "aov_b": Target(meaning="view-space shading normal, depth along the view axis"),
    "aov_c": Target(components=2, meaning="texture coordinates u, v"),
}
_OUTPUT = Target(meaning="the frame: straight-alpha sRGB")
#: The single-sample targets of every plan (the renderer makes them up front).
STANDARD_TARGETS = {**_AOV_TARGETS, "aov_depth": Target("depth"), "output": _OUTPUT}


def _output_draw(look, b: _Builder, color: str, background) -> Draw:
    defines = composite_defines(look)
    textures = {"u_color": color}
    uniforms: dict[str, Value | FromRule | PerMesh] = {}
    if look.alpha == "layered":
        textures["u_oit_weight"] = "oit_weight"
        uniforms["u_background"] = Value(background)
    if look.outline is not None:
        textures.update(u_aov_a="aov_a", u_aov_b="aov_b")
        uniforms.update({k: Value(v) for k, v in outline_uniforms(look.outline).items()})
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
    look, tone: ToneShape | None = None, *, aovs: bool = True, export: bool = False
) -> Plan:
    """The plan of :meth:`renderer.Renderer.render` for ``look`` and a tone texture of
    shape ``tone`` (its frames, or an art map's levels, rows and size).

    ``aovs``: the AOV pass is drawn (it also is for an outline, which is found in it);
    ``export``: the mesh programs take the export switches (:data:`EXPORT_DEFINES`) and
    their per-mesh model matrices, as the exported shaders do.

    Passes: ``aov`` (single-sample, exact per pixel: x, D, alpha, coverage, normal, depth,
    uv of the nearest surface), then the colour pass into a multisampled target of
    premultiplied linear colour: ``opaque`` (no blending), ``naive`` (alpha blending, depth
    test and writes, in draw order: X^2-Toon Fig. 11's artefact), ``front`` (a ``depth``
    pre-pass, then blending only at the stored depth), ``layered`` (weighted blended OIT:
    accumulation and revealage); then ``output``: OIT resolve, outline from the AOVs,
    un-premultiply, sRGB.
    """
    tone = tone or ToneShape()
    b = _Builder(look, tone)
    animated = tone.frames > 1 and tone.tam is None
    base = look_defines(look, animated=animated)
    bg = premultiplied_background(look.background)
    ms = look.samples
    targets: dict[str, Target] = {}
    passes: list[Pass] = []
    if aovs or look.outline is not None:
        targets.update(_AOV_TARGETS)
        targets["aov_depth"] = STANDARD_TARGETS["aov_depth"]
        passes.append(
            Pass(
                "aov",
                ("aov_a", "aov_b", "aov_c"),
                "aov_depth",
                State((0.0, 0.0, 0.0, 0.0), 1.0, "less", True),
                (b.mesh_draw("aov", {**base, "PASS_AOV": None}, export=export),),
            )
        )
    color = b.mesh_draw("look", {**base, **color_pass_defines(look)}, export=export)
    targets["color"] = Target(samples=ms, meaning="premultiplied linear colour")
    if look.alpha == "layered":
        targets["oit_weight"] = Target(samples=ms, meaning="OIT weight: r = sum of w a")
        # accumulation 0, revealage 1; the weight target's r = 0
        passes.append(
            Pass(
                "color",
                ("color", "oit_weight"),
                None,
                State((0.0, 0.0, 0.0, 1.0), blend=BLEND_OIT),
                (color,),
            )  # fmt: skip
        )
    else:
        targets["depth"] = Target("depth", samples=ms)
        clear = {"clear_color": bg, "clear_depth": 1.0}
        if look.alpha == "front":
            # Depth pre-pass: only the nearest surface survives the LEQUAL test below.
            depth = b.mesh_draw("depth", {"PASS_DEPTH": None}, export=export)
            state = State(**clear, depth_test="less", depth_write=True, color_write=False)
            passes.append(Pass("depth", ("color",), "depth", state, (depth,)))
            state = State(depth_test="lequal", depth_write=False, blend=BLEND_OVER)
        elif look.alpha == "naive":
            state = State(**clear, depth_test="less", depth_write=True, blend=BLEND_OVER)
        else:
            state = State(**clear, depth_test="less", depth_write=True)
        passes.append(Pass("color", ("color",), "depth", state, (color,)))
    targets["output"] = _OUTPUT
    passes.append(Pass("output", ("output",), None, State(), (_output_draw(look, b, "color", bg),)))
    return _plan(b, targets, passes, aovs=aovs, background=bg)


def _plan(b: _Builder, targets, passes, *, aovs: bool, background) -> Plan:
    inputs = {}
    for p in passes:
        for d in p.draws:
            for res in d.textures.values():
                if res not in targets:
                    inputs[res] = _INPUTS[res]
    return Plan(
        targets=targets,
        inputs=inputs,
        rules=dict(b.calls),
        passes=tuple(passes),
        output="output",
        aovs=dict(AOV_LAYOUT) if aovs else {},
        background=background,
    )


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
}


def shade_plan(
    look,
    tone: ToneShape | None = None,
    *,
    aovs: bool = True,
    passes: frozenset[str] = frozenset({"normal", "coverage", "depth"}),
) -> Plan:
    """The plan of :meth:`renderer.Renderer.shade`: a full-screen pass over G-buffer
    ``passes`` (the names of those given: ``depth`` or ``position``, ``uv``, ``diffuse``)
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
        steps.append(
            Pass("output", ("output",), None, State(), (_output_draw(look, b, "shaded", bg),))
        )
    return _plan(b, targets, steps, aovs=aovs, background=bg)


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
            out[name] = results[src.call][src.output]
    return out
