"""The errors tonekit raises for bad user input.

Anything in :func:`user_error_types` is the user's to fix: the CLI prints its
message as one line and exits non-zero, without a traceback. Every other
exception is a bug and keeps its traceback.
"""

from __future__ import annotations

from tonekit.core.params import ParamError  # generators' ParameterError, LookError...
from tonekit.renderer.errors import RendererError
from tonekit.renderer.mesh import MeshError


class TonekitError(ValueError):
    """Base class for tonekit's own user-facing errors."""


class ImageIOError(TonekitError, OSError):
    """An image file cannot be read or written (missing, corrupt, wrong format...)."""


class BudgetError(TonekitError):
    """Work that would need more memory than the budget (``--max-memory``), or a bad budget."""


class OutputError(TonekitError, OSError):
    """An output path is unusable: missing or unwritable folder, wrong extension, or a clash
    with another output or with an input of the same run."""


def user_error_types() -> tuple[type[BaseException], ...]:
    """Errors from every package that mean 'bad input'."""
    return (TonekitError, ParamError, MeshError, RendererError)
