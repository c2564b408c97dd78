"""Errors and warnings of the model loaders."""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator
from contextvars import ContextVar

from ..mesh import MeshError


class ModelError(MeshError):
    """A model cannot be loaded: missing, unsupported, corrupt, empty or non-finite.

    A subclass of :class:`renderer.mesh.MeshError` (itself a ``ValueError``), so
    callers that catch ``MeshError`` for bad input catch this too. The message
    always names the file (or the ``builtin:`` spec).
    """


class ModelPathError(ModelError):
    """A file the geometry needs (the model file itself, a glTF buffer) is outside the
    folder loading is confined to (``load_model(root=...)``). ``path`` is that file."""

    def __init__(self, message: str, *, path):
        super().__init__(message)
        self.path = path


class ModelWarning(UserWarning):
    """A model loaded, but something in it was ignored or replaced (e.g. a missing texture)."""


# The list a load's warnings go to instead of ``warnings.warn`` (see collect_warnings): a
# context variable, so each thread (and each asyncio task) collects its own.
_SINK: ContextVar[list[str] | None] = ContextVar("tonekit_model_warnings", default=None)


def warn(message: str, *, stacklevel: int = 2) -> None:
    """Issue ``message`` as a :class:`ModelWarning`, or add it to the list of the
    :func:`collect_warnings` block this thread is in (once)."""
    sink = _SINK.get()
    if sink is None:
        warnings.warn(message, ModelWarning, stacklevel=stacklevel + 1)
    elif message not in sink:
        sink.append(message)


@contextlib.contextmanager
def collect_warnings() -> Iterator[list[str]]:
    """Collect the :class:`ModelWarning` messages of the loads made in this block (in this
    thread) into the list it yields, instead of issuing them.

    A server that loads models in worker threads answers each request with its own
    warnings; ``warnings.catch_warnings`` cannot do that (it swaps process-wide state).

    Examples
    --------
    >>> from tonekit.renderer.models import collect_warnings, load_model
    >>> with collect_warnings() as notes:
    ...     meshes = load_model("builtin:sphere")
    >>> notes
    []
    """
    sink: list[str] = []
    token = _SINK.set(sink)
    try:
        yield sink
    finally:
        _SINK.reset(token)
