"""Charts of the measurements as PNG files (matplotlib, Agg): what ``tonekit analyze --plot``
writes. Each function writes one PNG atomically (:func:`tonekit.io.atomic_path`).

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "seq.png"
>>> write_sequence_png(path, np.array([0.2, 0.5, 0.9]), np.array([0.1, 0.2]), "dissolve")
>>> path.read_bytes()[:4] == b"\\x89PNG"
True
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tonekit.io import atomic_path

__all__ = ["write_curves_png", "write_profiles_png", "write_sequence_png"]


def write_curves_png(path, curves: dict, title: str) -> None:
    """Response curves (mean quantity per AOV bin, :func:`~tonekit.analysis.response_curves`)
    as a grid: one row per quantity, one column per AOV."""
    quantities = sorted({q for q, _ in curves}, key=["luma", "alpha", "hf", "ink"].index)
    drivers = [d for d in ("depth", "angle", "D", "x") if any(k == d for _, k in curves)]
    fig = Figure(figsize=(3.2 * len(drivers), 2.4 * len(quantities)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(quantities), len(drivers), squeeze=False)
    for i, q in enumerate(quantities):
        for j, d in enumerate(drivers):
            ax = axes[i][j]
            centres, stat, counts = curves[(q, d)]
            ok = counts > 0
            ax.plot(centres[ok], stat[ok], "o-", ms=3)
            ax.set_xlabel(d + (" (deg)" if d == "angle" else ""))
            ax.set_ylabel(f"mean {q}")
            ax.grid(alpha=0.3)
    fig.suptitle(title)
    _save(fig, path)


def write_profiles_png(path, profiles: dict, title: str) -> None:
    """A tone texture's profiles (:func:`~tonekit.analysis.texture_profiles`): tone along x,
    detail and alpha along D."""
    fig = Figure(figsize=(8, 3), layout="constrained")
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(1, 2)
    ax1.plot(profiles["x"], profiles["tone"])
    ax1.set_xlabel("x (tone)")
    ax1.set_ylabel("column mean luma")
    ax2.plot(profiles["D"], profiles["detail"], label="detail (RMS high-pass)")
    ax2.plot(profiles["D"], profiles["alpha"], label="row mean alpha")
    ax2.set_xlabel("D (detail)")
    ax2.legend(fontsize="small")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    _save(fig, path)


def write_sequence_png(path, covered, flicker, title: str) -> None:
    """Covered fraction and flicker per frame of a sequence
    (:func:`~tonekit.analysis.covered_fraction`, :func:`~tonekit.analysis.flicker`)."""
    fig = Figure(figsize=(8, 3), layout="constrained")
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(1, 2)
    ax1.plot(np.arange(len(covered)), covered, "o-", ms=3)
    ax1.set_xlabel("frame")
    ax1.set_ylabel("covered fraction")
    ax1.set_ylim(-0.02, 1.02)
    ax2.plot(np.arange(1, len(flicker) + 1), flicker, "o-", ms=3)
    ax2.set_xlabel("frame")
    ax2.set_ylabel("flicker (mean |diff| luma)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    _save(fig, path)


def _save(fig, path) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
