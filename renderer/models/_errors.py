"""Errors and warnings of the model loaders."""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator
from contextvars import ContextVar

from ..mesh import MeshError


class ModelError(MeshError):
    """A model cannot be loaded: missing, unsupported, corrupt, empty or non-finite.

    A subclass of :class:`tonekit.renderer.mesh.MeshError` (itself a ``ValueError``), so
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


#: Messages of the ModelWarnings of the load running in this thread (None: not collected).
_collected: ContextVar[list[str] | None] = ContextVar("tonekit_model_warnings", default=None)


def warn(message: str, *, stacklevel: int) -> None:
    """Issue a :class:`ModelWarning` (``stacklevel`` as the caller would give it), noting it
    for :func:`collect_warnings` (the model cache keeps no load that warned)."""
    sink = _collected.get()
    if sink is not None:
        sink.append(message)
    warnings.warn(message, ModelWarning, stacklevel=stacklevel + 1)


@contextlib.contextmanager
def collect_warnings() -> Iterator[list[str]]:
    """The messages of the ModelWarnings issued in the block, in this thread (or task): a
    server that loads models in worker threads answers each request with its own
    (``warnings.catch_warnings`` cannot: it swaps process-wide state). Blocks nest: an
    inner block's messages reach the outer one's list too.

    Examples
    --------
    >>> from tonekit.renderer.models import collect_warnings, load_model
    >>> with collect_warnings() as notes:
    ...     meshes = load_model("builtin:sphere")
    >>> notes
    []
    """
    outer = _collected.get()
    sink: list[str] = []
    token = _collected.set(sink)
    try:
        yield sink
    finally:
        _collected.reset(token)
        if outer is not None:  # a block inside another (the model cache's): both hear it
            outer.extend(sink)
