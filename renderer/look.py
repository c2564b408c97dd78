"""The look of a render: tone source, detail source and their parameters, blending, alpha mode.

Pure data with validation; :func:`resolve_params` fills the automatic defaults
(depth range, focus distance) from the camera and the model bounds at render time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import RendererError

X_SOURCES = (
    "lambert",
    "lambert_sum",
    "half_lambert",
    "light_direction_key",
    "light_direction_normal",
)
DETAIL_SOURCES = (
    "constant",
    "depth",
    "focus",
    "orientation",
    "highlight",
    "angle",
    "light_direction",
)
SHAPES = (None, "sphere", "ellipsoid", "smooth")
ALPHA_MODES = ("opaque", "naive", "front", "layered")
HIGHLIGHT_MODELS = ("phong", "blinn")
SAMPLE_COUNTS = (1, 2, 4, 8, 16)

#: Parameters each detail source accepts and their defaults (None = automatic, see
#: :func:`resolve_params`).
DETAIL_PARAMS: dict[str, dict[str, object]] = {
    "constant": {"c": 1.0},
    "depth": {"z_min": None, "z_max": None, "r": None},
    "focus": {"focus": None, "z_min": None, "r": 4.0},
    "orientation": {"r": 1.0},
    "highlight": {"s": 16.0, "highlight_model": "phong"},
    "angle": {},
    "light_direction": {"r": 1.0},
}
#: Parameters accepted whatever the sources.
COMMON_PARAMS: dict[str, object] = {}
#: Accepted when ``shape == "smooth"``: Laplacian smoothing passes of the normals.
SMOOTH_PARAMS: dict[str, object] = {"smooth_iterations": 10}


def _choice(value, name, choices):
    if value not in choices:
        shown = ", ".join(repr(c) for c in choices)
        raise RendererError(f"{name} must be one of {shown}; got {value!r}")
    return value


def _num(value, name, *, low=None, high=None, low_open=False, high_open=False) -> float:
    if isinstance(value, bool):
        raise RendererError(f"{name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise RendererError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise RendererError(f"{name} must be finite, got {value!r}")
    if low is not None and (v <= low if low_open else v < low):
        raise RendererError(f"{name} must be {'>' if low_open else '>='} {low:g}, got {v:g}")
    if high is not None and (v >= high if high_open else v > high):
        raise RendererError(f"{name} must be {'<' if high_open else '<='} {high:g}, got {v:g}")
    return v


def _color(value, name, n_min, n_max) -> tuple[float, ...]:
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise RendererError(f"{name} must be {n_min} to {n_max} numbers, got {value!r}") from None
    if not (n_min <= arr.size <= n_max) or not np.isfinite(arr).all():
        raise RendererError(f"{name} must be {n_min} to {n_max} finite numbers, got {value!r}")
    if arr.min() < 0.0 or arr.max() > 1.0:
        raise RendererError(f"{name} components must be in [0, 1], got {value!r}")
    return tuple(float(c) for c in arr)


@dataclass(frozen=True)
class Outline:
    """Silhouette + crease lines drawn from AOV discontinuities.

    Parameters
    ----------
    width : line width in pixels, (0, 16].
    color : sRGB line colour.
    depth_threshold : relative depth jump (|dz| / z) that counts as an edge.
    normal_threshold : angle in degrees between neighbouring normals that counts as a crease.
    """

    width: float = 1.0
    color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    depth_threshold: float = 0.05
    normal_threshold: float = 40.0

    def __post_init__(self):
        s = object.__setattr__
        s(self, "width", _num(self.width, "outline width", low=0.0, low_open=True, high=16.0))
        s(self, "color", _color(self.color, "outline color", 3, 3))
        s(
            self,
            "depth_threshold",
            _num(self.depth_threshold, "outline depth_threshold", low=0.0, low_open=True),
        )
        s(
            self,
            "normal_threshold",
            _num(
                self.normal_threshold,
                "outline normal_threshold",
                low=0.0,
                low_open=True,
                high=180.0,
            ),
        )


@dataclass(frozen=True)
class Look:
    """Everything about how a model is shaded (see ``/renderer_api.md``).

    Parameters
    ----------
    x_source : tone axis, one of :data:`X_SOURCES`.
    detail_source : detail axis D, one of :data:`DETAIL_SOURCES`.
    params : parameters of the detail source (:data:`DETAIL_PARAMS`), plus
        ``smooth_iterations`` with ``shape="smooth"``. Unknown keys raise.
    shape : shape abstraction, None | "sphere" | "ellipsoid" | "smooth".
    shape_amount : s in [0, 1]; default 1 when ``shape`` is set, else 0.
    shape_detail : drive s by the detail: s = shape_amount * (1 - D).
    per_vertex : evaluate x and D per vertex (the paper's XNA shader) instead of per pixel.
    blend : multiply the tone colour with the model colour, in linear light.
    alpha : "opaque" | "naive" | "front" | "layered".
    outline : None or :class:`Outline` (``True`` gives the default outline).
    background : RGBA (or RGB) sRGB straight alpha; alpha 0 = transparent background.
    samples : MSAA samples for the colour image (1 = off).

    Examples
    --------
    >>> Look(detail_source="depth", params={"z_min": 1.0, "r": 3.0}).params["r"]
    3.0
    """

    x_source: str = "lambert"
    detail_source: str = "constant"
    params: Mapping[str, object] = field(default_factory=dict)
    shape: str | None = None
    shape_amount: float | None = None
    shape_detail: bool = False
    per_vertex: bool = False
    blend: bool = False
    alpha: str = "opaque"
    outline: Outline | None = None
    background: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    samples: int = 4

    def __post_init__(self):
        s = object.__setattr__
        _choice(self.x_source, "x_source", X_SOURCES)
        _choice(self.detail_source, "detail_source", DETAIL_SOURCES)
        _choice(self.shape, "shape", SHAPES)
        _choice(self.alpha, "alpha", ALPHA_MODES)
        for name in ("shape_detail", "per_vertex", "blend"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise RendererError(f"{name} must be True or False, got {getattr(self, name)!r}")
            s(self, name, bool(getattr(self, name)))
        if self.shape_amount is None:
            s(self, "shape_amount", 1.0 if self.shape else 0.0)
        else:
            s(self, "shape_amount", _num(self.shape_amount, "shape_amount", low=0.0, high=1.0))
            if self.shape is None and self.shape_amount != 0.0:
                raise RendererError(
                    f"shape_amount={self.shape_amount:g} needs a shape (sphere, ellipsoid, smooth)"
                )
        if self.shape_detail and self.shape is None:
            raise RendererError("shape_detail=True needs a shape (sphere, ellipsoid, smooth)")
        if self.outline is True:
            s(self, "outline", Outline())
        elif self.outline is False:
            s(self, "outline", None)
        elif self.outline is not None and not isinstance(self.outline, Outline):
            raise RendererError(f"outline must be None, True or an Outline, got {self.outline!r}")
        bg = _color(self.background, "background", 3, 4)
        s(self, "background", bg if len(bg) == 4 else (*bg, 1.0))
        if isinstance(self.samples, bool) or self.samples not in SAMPLE_COUNTS:
            raise RendererError(f"samples must be one of {SAMPLE_COUNTS}, got {self.samples!r}")
        s(self, "samples", int(self.samples))
        s(self, "params", _validate_params(self))

    def replace(self, **changes) -> Look:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    @property
    def accepted_params(self) -> dict[str, object]:
        """Parameter names this look accepts, with their defaults (None = automatic)."""
        out = dict(COMMON_PARAMS)
        out.update(DETAIL_PARAMS[self.detail_source])
        if self.shape == "smooth":
            out.update(SMOOTH_PARAMS)
        return out


def _validate_params(look: Look) -> dict[str, object]:
    if not isinstance(look.params, Mapping):
        raise RendererError(f"params must be a mapping, got {type(look.params).__name__}")
    accepted = look.accepted_params
    out: dict[str, object] = {}
    for key, value in look.params.items():
        if key not in accepted:
            names = ", ".join(sorted(accepted)) or "none"
            raise RendererError(
                f"param {key!r} is not used by detail_source={look.detail_source!r}"
                f"{' with shape=smooth' if look.shape == 'smooth' else ''} (accepted: {names})"
            )
        name = f"param {key}"
        if key == "highlight_model":
            out[key] = _choice(value, name, HIGHLIGHT_MODELS)
        elif key == "smooth_iterations":
            if isinstance(value, bool) or int(_num(value, name, low=0, high=1000)) != float(value):
                raise RendererError(f"{name} must be an integer in [0, 1000], got {value!r}")
            out[key] = int(value)
        elif key == "c":
            out[key] = _num(value, name, low=0.0, high=1.0)
        elif key == "r" and look.detail_source in ("depth", "focus"):
            out[key] = _num(value, name, low=1.0, low_open=True)
        else:  # z_min, z_max, focus, r (exponents), s
            out[key] = _num(value, name, low=0.0, low_open=True)
    p = out
    if look.detail_source == "depth":
        if "z_max" in p and "r" in p:
            raise RendererError("depth: give param z_max or r, not both (r = z_max / z_min)")
        if "z_max" in p and "z_min" in p and p["z_max"] <= p["z_min"]:
            raise RendererError(f"depth: z_max ({p['z_max']:g}) must be > z_min ({p['z_min']:g})")
    if look.detail_source == "focus" and "focus" in p and "z_min" in p:
        _check_focus(p["focus"], p["z_min"], p.get("r", DETAIL_PARAMS["focus"]["r"]))
    return out


def _check_focus(zc: float, zmin: float, r: float) -> None:
    if zc - r * zmin <= 0.0:
        raise RendererError(
            f"focus: need focus - r * z_min > 0 (near side of the focus formula), got "
            f"focus={zc:g}, z_min={zmin:g}, r={r:g}"
        )


def resolve_params(look: Look, *, camera, bounds: np.ndarray) -> dict[str, float | str]:
    """Every parameter of ``look`` with its value for this camera and model.

    Automatic values: depth ``z_min`` / ``z_max`` = nearest / farthest view depth of the
    bounding-box corners (``z_min`` at least the near plane); ``r = z_max / z_min``.
    focus: ``focus`` = distance from the eye to the bounds centre, ``z_min = focus / 20``.
    """
    p = {k: v for k, v in look.accepted_params.items()}
    p.update(look.params)
    src = look.detail_source
    eye = np.asarray(camera.eye)
    if src == "depth":
        corners = np.array(
            [
                [bounds[i, 0], bounds[j, 1], bounds[k, 2]]
                for i in (0, 1)
                for j in (0, 1)
                for k in (0, 1)
            ]
        )
        depths = (corners - eye) @ np.asarray(camera.forward)
        if p["z_min"] is None:
            p["z_min"] = max(float(depths.min()), camera.near)
        if p["r"] is None:
            z_max = p["z_max"] if p["z_max"] is not None else float(depths.max())
            if z_max <= p["z_min"] * (1 + 1e-6):
                raise RendererError(
                    f"depth: z_max ({z_max:g}) must be > z_min ({p['z_min']:g}); set params "
                    "z_min and z_max (the automatic range from the model bounds is empty)"
                )
            p["r"] = z_max / p["z_min"]
        p["z_max"] = p["z_min"] * p["r"]
    elif src == "focus":
        if p["focus"] is None:
            p["focus"] = float(np.linalg.norm(bounds.mean(axis=0) - eye))
        if p["z_min"] is None:
            p["z_min"] = p["focus"] / 20.0
        _check_focus(p["focus"], p["z_min"], p["r"])
    return p
