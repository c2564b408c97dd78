"""The tone sources (x), detail sources (D) and shape abstractions, one table entry each.

Each entry says everything the rest of tonekit needs to know about one source:
its name and one-line doc, its parameters (tonekit's one descriptor,
:class:`tonekit.core.params.Param`: kind, default, range, doc; ``default=None`` means
automatic and ``auto`` says from what), the GLSL define that selects its code in
``shaders/xtoon.glsl`` (``X_SOURCE_<NAME>``, ``D_SOURCE_<NAME>``, ``SHAPE_<NAME>``), the
uniforms that code reads, how the uniform values follow from the parameters, the automatic
defaults, the cross-parameter rules, and which surface attributes it reads
(for passes that do not come from a mesh). The Look table (:mod:`tonekit.renderer.look`),
the program's uniform check, the preset schema, the CLI's ``--param`` help and the
exporters read these tables; nothing else lists the sources.

Adding a detail source is one :class:`Source` entry in :data:`DETAIL_SOURCE_TABLE` plus
its ``#elif defined(D_SOURCE_<NAME>)`` branch in ``xtoon_detail()``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import SimpleNamespace

from tonekit.core.params import Param

from . import rules
from ._validate import LookError

#: Uniforms of the light-direction vector Dir = normalize(S - n P) (X^2-Toon Eq. 2).
LIGHT_DIRECTION_UNIFORMS = frozenset({"u_ld_sum", "u_ld_count"})


def _no_uniforms(params: Mapping) -> dict:
    return {}


@dataclass(frozen=True)
class Source:
    """One tone source, detail source or shape abstraction.

    Attributes
    ----------
    name, doc : the value users write and what it means.
    params : its parameters.
    uniforms : uniforms its GLSL branch reads (the program requires exactly these).
    values : resolved params -> uniform values (those that depend on the params only).
    reads : surface attributes it needs: ``normal``, ``position``, ``eye`` (the view
        vector), ``forward`` (the camera's look-at vector), ``lights`` (and so the
        position too when a light is a point light).
    resolve : fills the automatic params from ``(params, camera, bounds)``.
    rule : the render-plan rule (:data:`tonekit.renderer.rules.RULES`) that sets its uniforms when
        a parameter is automatic: evaluated at every frame, by tonekit and the exports.
    check : cross-parameter rules on the given params.
    extra_defines : params -> defines besides the source's own.
    shadow : an x source: what it does with each light's visibility v (1 lit, 0 blocked)
        where lights cast shadows (``Light.shadows``; ``tonekit shade``: the key light's
        visibility pass). D sources ignore it: a shadow is a drop in x alone.
    """

    name: str
    doc: str
    params: tuple[Param, ...] = ()
    uniforms: frozenset[str] = frozenset()
    values: Callable[[Mapping], dict] = _no_uniforms
    reads: frozenset[str] = frozenset({"normal"})
    resolve: Callable | None = None
    check: Callable[[Mapping], None] | None = None
    extra_defines: Callable[[Mapping], dict] | None = None
    rule: str = ""
    shadow: str = ""
    define_prefix: str = field(default="", repr=False)

    @property
    def define(self) -> str:
        """The GLSL define that selects this source: ``D_SOURCE_DEPTH``."""
        return f"{self.define_prefix}_{self.name.upper()}"

    def param(self, name: str) -> Param | None:
        return next((p for p in self.params if p.name == name), None)

    def defaults(self) -> dict[str, object]:
        return {p.name: p.default for p in self.params}

    def defines(self, params: Mapping) -> dict[str, object]:
        out: dict[str, object] = {self.define: None}
        if self.extra_defines is not None:
            out.update(self.extra_defines(params))
        return out


# ------------------------------------------------------------------------- detail D
def _rule_context(camera, bounds):
    return SimpleNamespace(camera=camera, bounds=bounds)


def _resolve_with(params_of: Callable, names: tuple[str, ...]) -> Callable:
    """A source's ``resolve``: its rule's parameter function (:mod:`tonekit.renderer.rules`, the
    one implementation the render plan also evaluates), errors as :class:`LookError`."""

    def resolve(p: dict, camera, bounds) -> None:
        try:
            p.update(params_of(_rule_context(camera, bounds), **{n: p[n] for n in names}))
        except rules.RuleError as exc:
            raise LookError(exc.where, exc.reason) from None

    return resolve


def _check_depth(p: Mapping) -> None:
    if p.get("z_max") is not None and p.get("r") is not None:
        raise LookError("params.z_max", "give z_max or r, not both (r = z_max / z_min)")
    if p.get("z_max") is not None and p.get("z_min") is not None and p["z_max"] <= p["z_min"]:
        raise LookError("params.z_max", f"z_max ({p['z_max']:g}) must be > z_min ({p['z_min']:g})")


def _check_focus(p: Mapping) -> None:
    try:
        rules.focus_check(p)
    except rules.RuleError as exc:
        raise LookError(exc.where, exc.reason) from None


_EXPONENT = "exponent: larger values fall off faster"

#: The detail sources D (X-Toon's attribute maps and X^2-Toon's), in help order.
DETAIL_SOURCE_TABLE: tuple[Source, ...] = tuple(
    Source(define_prefix="D_SOURCE", **kw)
    for kw in (
        dict(
            name="constant",
            doc="the same detail everywhere: D = c",
            params=(Param("c", "float", 1.0, "the detail value", low=0.0, high=1.0),),
            uniforms=frozenset({"u_c"}),
            values=lambda p: {"u_c": p["c"]},
            reads=frozenset(),
        ),
        dict(
            name="depth",
            doc="X-Toon LOD / aerial perspective: D = 1 - log(z / z_min) / log(r)",
            params=(
                Param(
                    "z_min",
                    "float",
                    None,
                    "view depth of full detail",
                    low=0.0,
                    low_open=True,
                    auto="nearest depth of the model bounds",
                ),
                Param(
                    "z_max",
                    "float",
                    None,
                    "view depth of the coarsest detail",
                    low=0.0,
                    low_open=True,
                    auto="farthest depth of the model bounds",
                ),
                Param(
                    "r",
                    "float",
                    None,
                    "z_max / z_min",
                    low=1.0,
                    low_open=True,
                    auto="z_max / z_min",
                ),
            ),
            uniforms=frozenset({"u_z_min", "u_log_r", "u_eye", "u_forward"}),
            values=rules.depth_uniforms,
            reads=frozenset({"position", "forward"}),
            resolve=_resolve_with(rules.depth_params, ("z_min", "z_max", "r")),
            rule="depth_range",
            check=_check_depth,
        ),
        dict(
            name="focus",
            doc="X-Toon depth of field: full detail at the focus distance z_c",
            params=(
                Param(
                    "focus",
                    "float",
                    None,
                    "focus distance z_c",
                    low=0.0,
                    low_open=True,
                    auto="distance from the eye to the model centre",
                ),
                Param(
                    "z_min",
                    "float",
                    None,
                    "half width of the in-focus range",
                    low=0.0,
                    low_open=True,
                    auto="focus / 20",
                ),
                Param("r", "float", 4.0, "blur ratio", low=1.0, low_open=True),
            ),
            uniforms=frozenset({"u_focus", "u_eye"}),
            values=rules.focus_uniforms,
            reads=frozenset({"position"}),
            resolve=_resolve_with(rules.focus_params, ("focus", "z_min", "r")),
            rule="focus_range",
            check=_check_focus,
        ),
        dict(
            name="orientation",
            doc="X-Toon near-silhouette: D = |n . v|^r",
            params=(Param("r", "float", 1.0, _EXPONENT, low=0.0, low_open=True),),
            uniforms=frozenset({"u_exponent", "u_eye"}),
            values=lambda p: {"u_exponent": p["r"]},
            reads=frozenset({"normal", "position", "eye"}),
        ),
        dict(
            name="highlight",
            doc="X-Toon specular highlight: D = |v . reflect(-l, n)|^s (or Blinn)",
            params=(
                Param("s", "float", 16.0, "shininess", low=0.0, low_open=True),
                Param(
                    "highlight_model",
                    "choice",
                    "phong",
                    "highlight formula",
                    choices=("phong", "blinn"),
                ),
            ),
            uniforms=frozenset({"u_exponent", "u_eye", "u_key_light"}),
            values=lambda p: {"u_exponent": p["s"]},
            reads=frozenset({"normal", "position", "eye", "lights"}),
            extra_defines=lambda p: (
                {"HIGHLIGHT_BLINN": None} if p.get("highlight_model") == "blinn" else {}
            ),
        ),
        dict(
            name="angle",
            doc="X^2-Toon Eq. 1: D = 1 - acos(-f . n) / pi with the camera's look-at f",
            uniforms=frozenset({"u_forward"}),
            reads=frozenset({"normal", "forward"}),
        ),
        dict(
            name="light_direction",
            doc="X^2-Toon: D = max(n . Dir, 0)^r with Eq. 2's light direction",
            params=(Param("r", "float", 1.0, _EXPONENT, low=0.0, low_open=True),),
            uniforms=frozenset({"u_exponent"}) | LIGHT_DIRECTION_UNIFORMS,
            values=lambda p: {"u_exponent": p["r"]},
            reads=frozenset({"normal", "lights"}),
        ),
    )
)

# --------------------------------------------------------------------------- tone x
#: The tone sources x, in help order.
X_SOURCE_TABLE: tuple[Source, ...] = tuple(
    Source(define_prefix="X_SOURCE", reads=frozenset({"normal", "lights"}), **kw)
    for kw in (
        dict(
            name="lambert",
            doc="max(n . l, 0) of the key light",
            uniforms=frozenset({"u_key_light"}),
            shadow="x = max(n . l, 0) v of the key light: shadowed, x = 0",
        ),
        dict(
            name="lambert_sum",
            doc="sum of every light's weighted max(n . l, 0), one ramp lookup",
            uniforms=frozenset({"u_light_count", "u_lights", "u_light_weights"}),
            extra_defines=lambda p: {"MAX_LIGHTS": MAX_LIGHTS},
            shadow="each light's term times its own visibility: x = sum w_i max(n . l_i, 0) v_i",
        ),
        dict(
            name="half_lambert",
            doc="0.5 n . l + 0.5 of the key light (no hard terminator)",
            uniforms=frozenset({"u_key_light"}),
            shadow="the light's term is blocked, the wrap below the terminator is not: "
            "x = 0.5 (max(n . l, 0) v + min(n . l, 0)) + 0.5; shadowed, x = 0.5 (the "
            "terminator's band) on the lit side",
        ),
        dict(
            name="light_direction_key",
            doc="X^2-Toon Eq. 2 read literally: max(Dir . l_key, 0)",
            uniforms=frozenset({"u_key_light"}) | LIGHT_DIRECTION_UNIFORMS,
            shadow="x = max(Dir . l_key, 0) v of the key light (Dir itself unshadowed)",
        ),
        dict(
            name="light_direction_normal",
            doc="X^2-Toon Eq. 2 as shading: max(n . Dir, 0)",
            uniforms=LIGHT_DIRECTION_UNIFORMS,
            shadow="each light's term of Eq. 2's sum scaled by its visibility, over the "
            "unshadowed sum's length: x = max(n . sum w_i v_i t_i, 0) / |sum w_i t_i| "
            "(t_i = L_i - P, or d_i), so one light gives max(n . l, 0) v; tonekit shade's "
            "key light pass: x = max(n . Dir, 0) v",
        ),
    )
)

#: Most lights the ``lambert_sum`` tone source loops over (light_direction has no limit).
MAX_LIGHTS = 16

# ------------------------------------------------------------------ shape abstraction
#: Shape abstractions of the normals: n' = normalize(mix(n, n_abs, s)) (X-Toon Sec. 3.3).
SHAPE_TABLE: tuple[Source, ...] = tuple(
    Source(define_prefix="SHAPE", reads=frozenset({"normal", "position"}), **kw)
    for kw in (
        dict(
            name="sphere",
            doc="normals of the bounding sphere",
            uniforms=frozenset({"u_shape_amount", "u_shape_center"}),
        ),
        dict(
            name="ellipsoid",
            doc="normals of the bounding-box ellipsoid",
            uniforms=frozenset({"u_shape_amount", "u_shape_center", "u_shape_inv_axes2"}),
        ),
        dict(
            name="smooth",
            doc="Laplacian-smoothed mesh normals",
            params=(
                Param(
                    "smooth_iterations",
                    "int",
                    10,
                    "smoothing passes of the normals",
                    low=0,
                    high=1000,
                ),
            ),
            uniforms=frozenset({"u_shape_amount"}),
        ),
    )
)


def _by_name(table: tuple[Source, ...]) -> dict[str, Source]:
    return {s.name: s for s in table}


X_SOURCE = _by_name(X_SOURCE_TABLE)
DETAIL_SOURCE = _by_name(DETAIL_SOURCE_TABLE)
SHAPE = _by_name(SHAPE_TABLE)
#: Every source by its define, for the program's uniform check.
BY_DEFINE: dict[str, Source] = {
    s.define: s for s in (*X_SOURCE_TABLE, *DETAIL_SOURCE_TABLE, *SHAPE_TABLE)
}
