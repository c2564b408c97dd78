"""Golden images: small fixed textures and renders compared with a tolerance.

They catch unintended changes of look that the analytic tests do not pin
down (stroke placement, dot layout, shader colour handling). After an
intended change, regenerate them with ``python scripts/regen_golden.py``,
look at the new PNGs in ``tests/golden/data/`` and commit them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tonekit import io

DATA = Path(__file__).parent / "data"


def _load_cases():
    # By path: tests/ is not a package, and scripts/regen_golden.py loads the same file.
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "golden_cases", Path(__file__).with_name("cases.py")
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.CASES


CASES = _load_cases()

#: (mean absolute error, 99th-percentile absolute error), in 8-bit steps.
#:
#: Renders: measured with ``python scripts/regen_golden.py --variation`` (Mesa llvmpipe,
#: LLVM 15, 2-core x86-64): every GL case is bit-identical across ``LP_NUM_THREADS`` =
#: 1, 2, 4 and the default, across the 256- and 128-bit code paths and across runs (0.0
#: between runs); against the stored 8-bit PNGs the error is the PNG's own rounding plus
#: a few one-step differences: mean <= 0.036, p99 <= 0.495, max 1.21 (render_spot_blend).
#: The bounds keep a small margin over that: a mean of 0.1 (about 3x) and a p99 of one
#: 8-bit step (2x), room for another Mesa/LLVM build rounding an edge sample differently,
#: while a change of look of one step on more than 1 % of the values fails.
#: Textures are NumPy only: their error is the PNG rounding (<= 0.5).
TOLERANCE = {"texture": (0.5, 2.0), "render": (0.1, 1.0)}


def _params():
    for name in sorted(CASES):
        _, kind = CASES[name]
        yield pytest.param(name, marks=[pytest.mark.gl] if kind == "render" else [])


def problems(actual: np.ndarray, expected: np.ndarray, kind: str) -> list[str]:
    """Why ``actual`` does not match ``expected`` within ``TOLERANCE[kind]`` (none: it does)."""
    if actual.shape != expected.shape:
        return [f"shape {actual.shape} != {expected.shape}"]
    err = np.abs(np.clip(actual, 0.0, 1.0) - expected) * 255.0
    mean_tol, p99_tol = TOLERANCE[kind]
    p99 = float(np.percentile(err, 99))
    out = []
    if err.mean() > mean_tol:
        out.append(f"mean error {err.mean():.3f}/255 > {mean_tol}")
    if p99 > p99_tol:
        out.append(f"99th-percentile error {p99:.2f}/255 > {p99_tol}")
    return out


@pytest.mark.parametrize("name", list(_params()))
def test_matches_golden_image(name):
    maker, kind = CASES[name]
    path = DATA / f"{name}.png"
    assert path.exists(), f"missing {path}: run python scripts/regen_golden.py"
    assert not problems(maker(), io.read_image(path), kind), name


@pytest.mark.parametrize("name", ["render_sphere_depth", "render_spot_blend"])
def test_render_tolerance_rejects_a_small_change_of_look(name):
    """The render bounds are tight enough to see a one-step change or a one-pixel shift."""
    stored = io.read_image(DATA / f"{name}.png")
    assert not problems(stored, stored, "render")
    brighter = stored.copy()
    brighter[..., :3] = np.clip(brighter[..., :3] + 1.0 / 255.0, 0.0, 1.0)
    assert problems(brighter, stored, "render")
    assert problems(np.roll(stored, 1, axis=1), stored, "render")
