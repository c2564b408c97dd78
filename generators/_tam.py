"""What the tonal-art-map (TAM) generators share: tone targets, mip sizes, detail, shading.

A TAM generator places its marks once in an *art-map plan*: an object with

* ``shapes``: the ``(h, w)`` of every drawn mip level, finest first;
* ``coverage(mip, scale=1.0)``: ``(L, h, w)`` float64 ink coverage of every
  tone level at that mip level, with every mark's size (stroke width, dot
  radius) multiplied by ``scale`` (the ``thin`` detail mode).

:func:`render` turns one mip level of a plan into TAM levels as seen at a
detail value D, following the generators' ``detail_mode``; see
:mod:`tonekit.generators.tam` for the public contract.
"""

from __future__ import annotations

import numpy as np

from tonekit.core.params import Param

from ._strokes import shade_coverage
from ._validate import ParameterError, check_shape

#: A drawn mip level is at least this many texels on its shorter side.
MIN_MIP_SIZE = 16
#: Smallest TAM side, in texels.
MIN_SIDE = 8

# The arguments of a TAM besides its generator's parameters, for make_tam, make_art_maps,
# a preset's ``texture.tam_levels`` / ``texture.detail_rows``, the CLI and the studio: each
# limit is written here once. A renderer uploads ``levels * detail_rows`` layers into one
# texture array: 32 x 16 = 512 layers fits every OpenGL 4.5 implementation (at least 2048;
# llvmpipe has 2048) and desktop WebGL2, where 64 x 64 = 4096 did not.
#: The tone levels L of a TAM.
TAM_LEVELS = Param(
    "levels", "int", 6, "tone levels L of the tonal art map, lightest first", low=2, high=32
)
#: The detail rows V of the art maps.
TAM_DETAIL_ROWS = Param(
    "detail_rows",
    "int",
    1,
    "detail rows V of the art maps: row v is drawn at D = 1 - v / (V - 1)",
    low=1,
    high=16,
)
#: The detail value one TAM is drawn at.
TAM_DETAIL = Param(
    "detail", "float", 1.0, "detail value D the TAM is drawn at (1: full detail)", low=0.0, high=1.0
)
TAM_ARGS = (TAM_LEVELS, TAM_DETAIL_ROWS, TAM_DETAIL)


def check_tam_shape(shape) -> tuple[int, int]:
    return check_shape(shape, min_size=MIN_SIDE)


def check_levels(levels) -> int:
    return TAM_LEVELS.check(levels, error=ParameterError)


def check_detail(detail) -> float:
    return TAM_DETAIL.check(detail, error=ParameterError)


def check_detail_rows(rows) -> int:
    return TAM_DETAIL_ROWS.check(rows, error=ParameterError)


def level_targets(levels: int, darkness: float) -> np.ndarray:
    """Ink coverage each tone level aims at: ``darkness * k / (L - 1)``, level 0 bare paper."""
    return darkness * np.arange(levels) / (levels - 1)


def level_tones(levels: int) -> np.ndarray:
    """The tone x each level stands for: 1 (lit, level 0) down to 0 (the darkest)."""
    return 1.0 - np.arange(levels) / (levels - 1)


def mip_shapes(shape: tuple[int, int], *, keep=lambda m: True) -> list[tuple[int, int]]:
    """Shapes of the drawn mip chain: halve while both sides are even and stay >= MIN_MIP_SIZE.

    ``keep(m)`` can stop the chain earlier (marks that would not survive
    being drawn at mip ``m``).
    """
    h, w = shape
    out = [(h, w)]
    m = 1
    while h % 2 == 0 and w % 2 == 0 and min(h, w) // 2 >= MIN_MIP_SIZE and keep(m):
        h, w = h // 2, w // 2
        out.append((h, w))
        m += 1
    return out


def detail_rows_d(rows: int) -> np.ndarray:
    """D of each detail row: 1 (row 0, full detail) down to 0 (the last row)."""
    if rows == 1:
        return np.ones(1)
    return np.linspace(1.0, 0.0, rows)


def render(plan, mip: int, detail: float, p: dict) -> np.ndarray:
    """One mip level of ``plan`` as TAM levels at detail ``detail``: ``(L, h, w, 4)`` float32.

    ``p`` holds ``ink``, ``paper``, ``paper_alpha``, ``detail_mode`` and
    ``detail_gamma``; the strength is ``s = detail ** detail_gamma``:
    ``thin`` draws the marks at ``s`` times their size, ``fade`` scales the
    ink by ``s``, ``flatten`` blends each level into its own mean coverage
    (a flat tone at D = 0), ``transparent`` multiplies alpha by ``s``,
    ``drop`` keeps the first-ranked ``s`` of each level's marks (plans whose
    ``coverage`` takes ``keep``: stipple).
    """
    mode = p["detail_mode"]
    s = 1.0 if mode == "none" else float(detail) ** p["detail_gamma"]
    if mode == "thin":
        cov = plan.coverage(mip, scale=s)
    elif mode == "drop":
        cov = plan.coverage(mip, keep=s)
    else:
        cov = plan.coverage(mip)
    if mode == "fade":
        cov = cov * s
    elif mode == "flatten":
        flat = cov.mean(axis=(1, 2), keepdims=True)
        cov = s * cov + (1.0 - s) * flat
    out = np.empty(cov.shape + (4,), dtype=np.float32)
    for k in range(len(cov)):
        out[k] = shade_coverage(cov[k], p["ink"], p["paper"], p["paper_alpha"])
    if mode == "transparent" and s != 1.0:
        out[..., 3] *= np.float32(s)
    return out


def art_maps(plan, detail_rows: int, p: dict) -> list[np.ndarray]:
    """Every drawn mip level at every detail row: a list of ``(V, L, h, w, 4)``."""
    ds = detail_rows_d(detail_rows)
    return [np.stack([render(plan, m, float(d), p) for d in ds]) for m in range(len(plan.shapes))]
