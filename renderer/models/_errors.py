"""Errors and warnings of the model loaders."""

from __future__ import annotations

from ..mesh import MeshError


class ModelError(MeshError):
    """A model cannot be loaded: missing, unsupported, corrupt, empty or non-finite.

    A subclass of :class:`renderer.mesh.MeshError` (itself a ``ValueError``), so
    callers that catch ``MeshError`` for bad input catch this too. The message
    always names the file (or the ``builtin:`` spec).
    """


class ModelWarning(UserWarning):
    """A model loaded, but something in it was ignored or replaced (e.g. a missing texture)."""
