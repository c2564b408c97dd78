"""Shared test set-up: tests marked ``gl`` skip (not fail) where no OpenGL context exists.

Whether a headless OpenGL 3.3 context can be made through EGL is probed once, the
first time a ``gl`` test is about to run (about 0.3 s), with the renderer's own
:func:`renderer.gpu.create_context`, so the skip reason names the system packages
to install. Set ``TONEKIT_REQUIRE_GL=1`` (a CI machine that has EGL) to make those
tests run, and fail, instead of skipping: a broken EGL set-up must not pass quietly.
"""

from __future__ import annotations

import os

import pytest

_GL_STATE: dict[str, str | None] = {}


def _gl_unavailable() -> str | None:
    """None when a context can be made, else the reason (cached for the session)."""
    if "reason" not in _GL_STATE:
        try:
            from tonekit.renderer.gpu import create_context

            create_context("egl").release()
        except Exception as exc:  # RendererError, or an import failure of moderngl itself
            _GL_STATE["reason"] = f"no OpenGL context: {exc}"
        else:
            _GL_STATE["reason"] = None
    return _GL_STATE["reason"]


def pytest_runtest_setup(item):
    if item.get_closest_marker("gl") is None:
        return
    reason = _gl_unavailable()
    if reason is not None and not os.environ.get("TONEKIT_REQUIRE_GL"):
        pytest.skip(reason)


#: Marker -> the variable that makes its skips failures. CI sets them: a suite whose
#: browser or Blender is missing must not pass quietly there.
_REQUIRED = {"browser": "TONEKIT_REQUIRE_BROWSER", "blender": "TONEKIT_REQUIRE_BLENDER"}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if not report.skipped or hasattr(report, "wasxfail"):
        return
    for marker, env in _REQUIRED.items():
        if item.get_closest_marker(marker) is not None and os.environ.get(env):
            reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
            report.outcome = "failed"
            report.longrepr = f"{env} is set, and this {marker} test was skipped: {reason}"
            return
