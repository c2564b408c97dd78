"""The errors of scene files."""

from __future__ import annotations

from tonekit.schema import SchemaError


class SceneError(SchemaError):
    """A scene file holds a bad key or value, or names something that cannot be loaded; the
    message names the file and the key by its table path (``objects[1].look.alpha``)."""


class OutsideRootError(SceneError):
    """A path a scene names resolves outside the folder it is confined to. ``path`` is the
    path as the file gave it, ``resolved`` where it leads."""

    def __init__(self, message: str, *, key: str = "", path: str = "", resolved=None):
        super().__init__(message, key=key or None)
        self.path, self.resolved = path, resolved

    def __reduce__(self):  # pickles with its parts (worker processes send it back)
        kw = {"key": self.key or "", "path": self.path, "resolved": self.resolved}
        return _rebuild, (type(self), str(self), kw)


def _rebuild(cls, message: str, kw: dict):
    return cls(message, **kw)
