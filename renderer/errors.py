"""Errors raised by the renderer.

:class:`RendererError` is the user's to fix (bad look, camera, texture, or a
machine without EGL): the CLI prints it as one line. :class:`ShaderError` is a
bug in the package's own GLSL and keeps its traceback.
"""

from __future__ import annotations

#: System packages that provide headless EGL + the Mesa software rasteriser.
EGL_PACKAGES = "sudo apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri"


class RendererError(ValueError):
    """Bad renderer input, or no usable OpenGL context."""


class ShaderError(RuntimeError):
    """A GLSL program failed to preprocess, compile or link, or lacks a required uniform."""
