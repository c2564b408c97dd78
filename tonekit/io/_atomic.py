"""Atomic file output: write to a temporary sibling, then rename over the target.

A reader never sees a half-written file, and a failed write leaves nothing
behind (neither a partial target nor the temporary file).

Temporary files are named ``.NAME.tonekit-PID-XXXXXXXX.tmp.EXT`` (``NAME`` the
target's stem, ``PID`` the writing process, ``EXT`` the target's extension so
that libraries choosing a format by extension write the right one). That
naming is distinctive, so tonekit only ever deletes its own files:

- every temp this process creates is registered until it is renamed or removed,
  and :func:`install_signal_cleanup` (called by the CLI entry point) removes the
  registered ones on SIGTERM/SIGHUP before exiting with ``128 + signum``;
- a temp left by a process that was killed outright (SIGKILL, power loss) is
  *stale* when its PID is not a running process on this machine **and** it was
  last modified more than :data:`STALE_AFTER_S` seconds ago. Both conditions:
  the PID alone could be a writer on another machine sharing the folder, and
  the age alone would delete a slow live write. Stale temps are removed on the
  next write into the same folder (the first one of each process there:
  :func:`clean_stale_temps`).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

from tonekit.errors import ImageIOError

#: A temp of our naming older than this (seconds since its last modification) whose
#: process is gone is removed by the next write into its folder.
STALE_AFTER_S = 300.0

_TEMP_RE = re.compile(r"^\..+\.tonekit-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp(\.[^./]*)?$")

#: Temps created by this process and not yet renamed or removed (absolute paths).
_LIVE: dict[str, None] = {}
#: Folders this process has already cleaned of stale temps (once each: a sequence of
#: thousands of frames into one folder must not list it thousands of times).
_CLEANED: set[str] = set()


def _target_mode(target: Path) -> int:
    """The existing file's permissions, else 0666 less the process umask."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


def is_temp_name(name: str) -> bool:
    """Whether ``name`` (a file name, no folder) follows tonekit's temporary naming.

    >>> is_temp_name(".cow.tonekit-1234-ab_cd123.tmp.png"), is_temp_name(".cow.png.tmp")
    (True, False)
    """
    return _TEMP_RE.match(name) is not None


def make_temp(target: Path) -> Path:
    """Create (empty) and register a temporary sibling of ``target`` with tonekit's naming."""
    parent = target.parent if str(target.parent) else Path(".")
    fd, name = tempfile.mkstemp(
        prefix=f".{target.stem}.tonekit-{os.getpid()}-", suffix=".tmp" + target.suffix, dir=parent
    )
    os.close(fd)
    tmp = Path(name).absolute()
    _LIVE[str(tmp)] = None
    return tmp


def is_registered_temp(path: Path) -> bool:
    """Whether ``path`` is a temp this process created and still owns."""
    return str(Path(path).absolute()) in _LIVE


def discard_temp(tmp: Path) -> None:
    """Remove a temp (if it still exists) and forget it."""
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp)
    _LIVE.pop(str(Path(tmp).absolute()), None)


def finish_temp(tmp: Path, target: Path) -> None:
    """Rename a written temp onto ``target``, with the mode a plain ``open()`` would give."""
    # mkstemp makes the file private (0600); give it the mode a plain open() would.
    os.chmod(tmp, _target_mode(target))
    os.replace(tmp, target)
    _LIVE.pop(str(Path(tmp).absolute()), None)


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True  # exists but is another user's (or an impossible pid: keep it)
    return True


def clean_stale_temps(folder: str | os.PathLike, *, now: float | None = None) -> list[Path]:
    """Remove stale temps of tonekit's naming in ``folder``; returns the removed paths.

    Stale: the creating PID is not running here and the file was last modified more
    than :data:`STALE_AFTER_S` seconds ago (see the module docstring). Other files,
    including temporaries of other programs, are never touched. Errors (a folder that
    cannot be listed, a file that vanished) are ignored: cleaning is best effort.
    """
    now = time.time() if now is None else now
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMP_RE.match(entry.name)
        if m is None or str(Path(entry.path).absolute()) in _LIVE:
            continue
        try:
            if not entry.is_file(follow_symlinks=False):
                continue
            if now - entry.stat(follow_symlinks=False).st_mtime <= STALE_AFTER_S:
                continue
            if _pid_alive(int(m.group("pid"))):
                continue
            os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


def clean_stale_temps_once(folder: str | os.PathLike) -> None:
    """:func:`clean_stale_temps` the first time this process writes into ``folder``."""
    key = os.path.realpath(folder)
    if key not in _CLEANED:
        _CLEANED.add(key)
        clean_stale_temps(folder)


def remove_live_temps() -> None:
    """Remove every temp this process created and has not renamed yet."""
    for name in list(_LIVE):
        with contextlib.suppress(OSError):
            os.unlink(name)
        _LIVE.pop(name, None)


_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


def _on_signal(signum, frame) -> None:  # noqa: ARG001 - signal handler signature
    remove_live_temps()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(128 + signum)


def install_signal_cleanup() -> None:
    """On SIGTERM/SIGHUP remove this process's temporary files, then exit ``128 + signum``.

    For programs (the ``tonekit`` CLI entry point calls it); a library should not
    take over signals, so importing tonekit does not install it. Must be called from
    the main thread. Handlers a program set before are replaced; ``SIGINT`` keeps
    Python's ``KeyboardInterrupt``, which unwinds through the writers' own cleanup.

    Examples
    --------
    >>> import signal
    >>> install_signal_cleanup()
    >>> signal.getsignal(signal.SIGTERM).__name__
    '_on_signal'
    >>> _ = signal.signal(signal.SIGTERM, signal.SIG_DFL)  # undo for the doctest
    """
    for sig in _SIGNALS:
        signal.signal(sig, _on_signal)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    The temporary name keeps the target's extension, so libraries that pick a
    format from the extension (OpenImageIO, matplotlib) write the right one.
    Stale temps of tonekit's naming in the folder are removed first (once per
    folder and process).

    If ``path`` is itself a temp this process staged (:meth:`tonekit.outputs.Outputs.stage`),
    it is yielded as is: the write goes straight into it and the stage's commit
    renames it, so there is never a temp of a temp.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("hello")
    >>> target.read_text()
    'hello'
    """
    target = Path(path)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise ImageIOError(f"path: output folder does not exist: '{parent}'")
    if is_registered_temp(target):
        yield target
        if not target.exists() or target.stat().st_size == 0:
            raise ImageIOError(f"path: nothing was written for '{target}'")
        return
    clean_stale_temps_once(parent)
    try:
        tmp = make_temp(target)
    except PermissionError:
        raise ImageIOError(f"path: output folder is not writable: '{parent}'") from None
    try:
        yield tmp
        if not tmp.exists() or tmp.stat().st_size == 0:
            raise ImageIOError(f"path: nothing was written for '{target}'")
        finish_temp(tmp, target)
    finally:
        discard_temp(tmp)
