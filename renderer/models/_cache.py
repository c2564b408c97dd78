"""Models loaded once per process and file version.

:func:`tonekit.renderer.models.load_model` keeps what it loaded, keyed by the spec and the options
that change the result. A built-in is loaded once. A file is loaded again when it, or a
file it reads (MTL library, texture, glTF buffer), has changed: each is compared by path,
size and modification time (nanoseconds) on every call, which costs a few ``stat`` calls.
A load that warned (a missing texture, say) is not kept, so it warns again next time.

Callers cannot corrupt the kept model: every array of a kept mesh is read-only, and
every call returns new :class:`~tonekit.renderer.mesh.Mesh` objects (shallow copies), so
reassigning a field of a returned mesh changes only that mesh. A caller that wants to
edit arrays in place copies them first (``mesh.positions.copy()``).
"""

from __future__ import annotations

import copy
import os
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..mesh import Mesh
from ._errors import collect_warnings

#: Most models kept, and the most memory their arrays may hold together (the least
#: recently used go first; a model larger than the allowance is not kept).
MAX_ENTRIES, MAX_BYTES = 32, 1024**3

_ARRAY_FIELDS = ("positions", "normals", "indices", "uvs", "colors", "texture")

#: A file's version: (size, mtime in ns), or None when it does not exist.
Version = tuple[int, int] | None


def cache_key_path(path: Path) -> str:
    """The absolute path a file model is kept under (the current folder may change)."""
    return os.path.abspath(path)


def file_version(path: Path) -> Version:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_size, st.st_mtime_ns)


@dataclass(frozen=True)
class _Entry:
    meshes: tuple[Mesh, ...]
    versions: tuple[tuple[Path, Version], ...]  # files that must be unchanged; () built-ins
    nbytes: int

    def current(self) -> bool:
        return all(file_version(p) == v for p, v in self.versions)


def _nbytes(meshes) -> int:
    arrays = (getattr(m, f) for m in meshes for f in _ARRAY_FIELDS)
    return sum(a.nbytes for a in arrays if isinstance(a, np.ndarray))


_lock = threading.Lock()
_entries: OrderedDict[tuple, _Entry] = OrderedDict()
_stats = {"hits": 0, "misses": 0}


def _freeze(meshes: list[Mesh]) -> tuple[Mesh, ...]:
    for m in meshes:
        for name in _ARRAY_FIELDS:
            value = getattr(m, name)
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
    return tuple(meshes)


def _copies(meshes: tuple[Mesh, ...]) -> list[Mesh]:
    return [copy.copy(m) for m in meshes]


def cached(key: tuple, load: Callable[[list[Path]], list[Mesh]], path: Path | None) -> list[Mesh]:
    """The model of ``key``: kept, or ``load(dependencies)`` (which appends the other files
    it read to ``dependencies``) and kept. ``path``: the model file, None for a built-in."""
    with _lock:
        entry = _entries.get(key)
        if entry is not None and entry.current():
            _entries.move_to_end(key)
            _stats["hits"] += 1
            return _copies(entry.meshes)
    path = None if path is None else Path(os.path.abspath(path))
    main = file_version(path) if path is not None else None  # before reading: a write
    dependencies: list[Path] = []  # during the load shows as a change next time
    with collect_warnings() as warned:
        meshes = load(dependencies)
    frozen = _freeze(meshes)
    size = _nbytes(frozen)
    if not warned and size <= MAX_BYTES:
        versions = () if path is None else ((path, main),)
        for p in dict.fromkeys(Path(os.path.abspath(p)) for p in dependencies):
            versions += ((p, file_version(p)),)
        with _lock:
            _entries[key] = _Entry(frozen, versions, size)
            _entries.move_to_end(key)
            total = sum(e.nbytes for e in _entries.values())
            while len(_entries) > MAX_ENTRIES or total > MAX_BYTES:
                _, old = _entries.popitem(last=False)
                total -= old.nbytes
    with _lock:
        _stats["misses"] += 1
    return _copies(frozen)


def clear_cache() -> None:
    """Forget every kept model (the next :func:`load_model` of each reads it again)."""
    with _lock:
        _entries.clear()
        _stats.update(hits=0, misses=0)


def cache_info() -> dict:
    """``{"hits", "misses", "entries"}`` of the model cache since the last :func:`clear_cache`."""
    with _lock:
        return {**_stats, "entries": len(_entries)}
