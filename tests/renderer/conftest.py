"""Fixtures for the renderer tests.

Every GL test shares one 64x64 renderer (creating an EGL context costs ~0.3 s). The
closed-form geometry lives in ``renderer_helpers.py`` beside this file (put on sys.path
here because pytest runs with ``--import-mode=importlib``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from renderer_helpers import SIZE, uv_sphere  # noqa: E402
from tonekit.renderer import Renderer, RendererError  # noqa: E402


@pytest.fixture(scope="session")
def renderer():
    try:
        r = Renderer(size=SIZE)
    except RendererError as exc:  # no EGL on this machine
        pytest.skip(f"no OpenGL context: {exc}")
    yield r
    r.release()


@pytest.fixture(scope="session")
def sphere():
    return uv_sphere()


@pytest.fixture(scope="session")
def ramp_tone():
    """x ramp in red (sRGB), D ramp in green; 2 rows differ."""
    w, h = 32, 16
    t = np.zeros((h, w, 4), np.float32)
    t[..., 0] = np.linspace(0, 1, w)[None, :]
    t[..., 1] = np.linspace(1, 0, h)[:, None]
    t[..., 3] = 1.0
    return t
