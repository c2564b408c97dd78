"""Every path a scene file names, resolved one way: :func:`resolve_path`.

A scene names model files, preset files, and through its presets texture files. Each is
relative to the file that names it (an absolute path is taken as it is), ``builtin:NAME``
models are not paths. A caller that confines what may be read to a folder (the studio: its
workspace) gives ``root``: a path that resolves outside it, symlinks followed, is refused
with :class:`OutsideRootError`, which names the key and the path.

Examples
--------
>>> from pathlib import Path
>>> resolve_path("models/a.obj", base=Path("/w/scenes"), key="objects[0].model").as_posix()
'/w/scenes/models/a.obj'
>>> resolve_path("../../etc/passwd", base=Path("/w/scenes"), root=Path("/w"), key="k")
Traceback (most recent call last):
...
tonekit.scenes.errors.OutsideRootError: k: '../../etc/passwd' is outside the folder /w
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import OutsideRootError


def resolve_path(ref: str | os.PathLike, *, base: Path, root: Path | None = None, key: str) -> Path:
    """The file ``ref`` names, relative to ``base`` (the folder of the file that names it),
    fully resolved (symlinks followed). With ``root``: refused unless it lies inside ``root``
    (:class:`OutsideRootError` naming ``key``, the path given and the root).

    ``base`` and ``root`` are resolved too, so a root reached through a symlink still holds
    its own files. Whether the file exists is the caller's question.
    """
    given = Path(ref)
    path = given if given.is_absolute() else Path(base) / given
    resolved = path.resolve()
    if root is not None:
        home = Path(root).resolve()
        if resolved != home and home not in resolved.parents:
            raise OutsideRootError(
                f"{key}: {str(ref)!r} is outside the folder {home.as_posix()}",
                key=key,
                path=str(ref),
                resolved=resolved,
            )
    return resolved
