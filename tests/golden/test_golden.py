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
TOLERANCE = {"texture": (0.5, 2.0), "render": (1.5, 24.0)}


@pytest.mark.parametrize("name", sorted(CASES))
def test_matches_golden_image(name):
    maker, kind = CASES[name]
    path = DATA / f"{name}.png"
    assert path.exists(), f"missing {path}: run python scripts/regen_golden.py"
    expected = io.read_image(path)
    actual = np.clip(maker(), 0.0, 1.0)
    assert actual.shape == expected.shape
    err = np.abs(actual - expected) * 255.0
    mean_tol, p99_tol = TOLERANCE[kind]
    assert err.mean() <= mean_tol, f"{name}: mean error {err.mean():.2f}/255 > {mean_tol}"
    p99 = float(np.percentile(err, 99))
    assert p99 <= p99_tol, f"{name}: 99th-percentile error {p99:.1f}/255 > {p99_tol}"
