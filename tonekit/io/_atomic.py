"""Atomic file output: write to a temporary sibling, then rename over the target.

A reader never sees a half-written file, and a failed write leaves nothing
behind (neither a partial target nor the temporary file).

Temporary files are named ``.NAME.tonekit-PID-XXXXXXXX.tmp.EXT`` (``NAME`` the
target's stem, ``PID`` the writing process, ``EXT`` the target's extension so
that libraries choosing a format by extension write the right one); temporary
folders (a whole export, :func:`make_temp_dir`) ``.NAME.tonekit-PID-XXXXXXXX.tmp``.
That naming is distinctive, so tonekit only ever deletes its own files:

- every temp this process creates is registered until it is renamed or removed,
  and :func:`install_signal_cleanup` (called by the CLI entry point) removes the
  registered ones on SIGTERM/SIGHUP before exiting with ``128 + signum``. A
  step that must not be cut in two (replacing an export folder: two renames)
  runs inside :func:`deferred_signals`: SIGTERM, SIGHUP and SIGINT that arrive
  during it take effect when it ends;
- a temp left by a process that was killed outright (SIGKILL, power loss) is
  removed by the next write of **the same target** at once when its PID is not
  a running process on this machine (:func:`clean_leftovers`: a rerun of a killed
  ``shade`` sequence, or ``--skip-existing``, cleans up after itself). A temp of
  another target is removed only once it is *stale*: its PID is not running here
  **and** it was last modified more than :data:`STALE_AFTER_S` seconds ago. Both
  conditions: the PID alone could be a writer on another machine sharing the
  folder, and the age alone would delete a slow live write. Stale temps are
  removed on the next write into the same folder (the first one of each process
  there: :func:`clean_stale_temps`, :func:`clean_leftovers`).
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from tonekit.errors import ImageIOError

#: A temp of our naming older than this (seconds since its last modification) whose
#: process is gone is removed by the next write into its folder.
STALE_AFTER_S = 300.0

_TEMP_RE = re.compile(
    r"^\.(?P<stem>.+)\.tonekit-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp(?P<ext>\.[^./]*)?$"
)

#: Temps created by this process and not yet renamed or removed (absolute paths).
_LIVE: dict[str, None] = {}
#: Temporary folders created by this process and not yet renamed or removed.
_LIVE_DIRS: dict[str, None] = {}
#: Folders this process has listed for leftovers: realpath -> target name -> the temps
#: of that target whose writer is gone (listed once each: a sequence of thousands of
#: frames into one folder must not list it thousands of times).
_LEFTOVERS: dict[str, dict[str, list[str]]] = {}


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _target_mode(target: Path) -> int:
    """The existing file's permissions, else 0666 less the process umask."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        return 0o666 & ~_umask()


def is_temp_name(name: str) -> bool:
    """Whether ``name`` (a file name, no folder) follows tonekit's temporary naming.

    >>> is_temp_name(".cow.tonekit-1234-ab_cd123.tmp.png"), is_temp_name(".cow.png.tmp")
    (True, False)
    """
    return _TEMP_RE.match(name) is not None


def make_temp(target: Path) -> Path:
    """Create (empty) and register a temporary sibling of ``target`` with tonekit's naming."""
    parent = target.parent if str(target.parent) else Path(".")
    with deferred_signals():  # a signal between creating and registering would leave it
        fd, name = tempfile.mkstemp(
            prefix=f".{target.stem}.tonekit-{os.getpid()}-",
            suffix=".tmp" + target.suffix,
            dir=parent,
        )
        tmp = Path(name).absolute()
        _LIVE[str(tmp)] = None
    os.close(fd)
    return tmp


def make_temp_dir(target: Path) -> Path:
    """Create and register a temporary sibling folder of ``target`` (tonekit's naming),
    with the mode a plain ``mkdir`` gives (``0777`` less the umask, not ``mkdtemp``'s 0700).

    Leftovers of ``target`` from killed writers are removed first (:func:`clean_leftovers`,
    the folder listed afresh: an export is one folder, not a sequence of thousands).
    """
    target = Path(target)
    parent = target.parent if str(target.parent) else Path(".")
    clean_leftovers(target)
    with deferred_signals():  # a signal between creating and registering would leave it
        name = tempfile.mkdtemp(prefix=f".{target.name}.tonekit-{os.getpid()}-", suffix=".tmp",
                                dir=parent)  # fmt: skip
        tmp = Path(name).absolute()
        _LIVE_DIRS[str(tmp)] = None
    os.chmod(tmp, 0o777 & ~_umask())
    return tmp


def forget_temp_dir(tmp: Path) -> None:
    """Stop tracking a temporary folder (renamed into place: no longer a temp)."""
    _LIVE_DIRS.pop(str(Path(tmp).absolute()), None)


def discard_temp_dir(tmp: Path) -> None:
    """Remove a temporary folder (if it still exists) and forget it."""
    shutil.rmtree(tmp, ignore_errors=True)
    forget_temp_dir(tmp)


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


def _remove(path: str) -> None:
    """Unlink a temp file, or remove a temp folder with what it holds."""
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path)
    else:
        os.unlink(path)


def _dead_temps(folder, now: float):
    """``(entry, match, stale)`` for every temp of tonekit's naming in ``folder`` whose
    writer is not a running process here (ours still open are left out)."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        m = _TEMP_RE.match(entry.name)
        path = str(Path(entry.path).absolute())
        if m is None or path in _LIVE or path in _LIVE_DIRS:
            continue
        try:
            if not (entry.is_file(follow_symlinks=False) or entry.is_dir(follow_symlinks=False)):
                continue
            age = now - entry.stat(follow_symlinks=False).st_mtime
        except OSError:
            continue
        if _pid_alive(int(m.group("pid"))):
            continue
        yield entry, m, age > STALE_AFTER_S


def clean_stale_temps(folder: str | os.PathLike, *, now: float | None = None) -> list[Path]:
    """Remove stale temps of tonekit's naming in ``folder``; returns the removed paths.

    Stale: the creating PID is not running here and the file (or temporary folder) was
    last modified more than :data:`STALE_AFTER_S` seconds ago (see the module
    docstring). Other files, including temporaries of other programs, are never
    touched. Errors (a folder that cannot be listed, a file that vanished) are
    ignored: cleaning is best effort.
    """
    now = time.time() if now is None else now
    removed = []
    for entry, _, stale in _dead_temps(folder, now):
        if stale:
            with contextlib.suppress(OSError):
                _remove(entry.path)
                removed.append(Path(entry.path))
    return removed


def _leftovers(folder, *, fresh: bool) -> dict[str, list[str]]:
    """The folder's temps of dead writers by target name (the stale ones, of any target,
    are removed while listing). Listed once per process unless ``fresh``."""
    key = os.path.realpath(folder)
    found = None if fresh else _LEFTOVERS.get(key)
    if found is None:
        found = _LEFTOVERS[key] = {}
        for entry, m, stale in _dead_temps(folder, time.time()):
            if stale:
                with contextlib.suppress(OSError):
                    _remove(entry.path)
            else:
                found.setdefault(m.group("stem") + (m.group("ext") or ""), []).append(entry.path)
    return found


def clean_leftovers(targets, *, fresh: bool = True) -> list[Path]:
    """Remove the temps that killed writers left of ``targets`` (one path or several: files,
    or export folders), at once: no age rule, the same outputs are being written again
    (see the module docstring). Stale temps of other targets in their folders go too.
    Each folder is listed once a call; with ``fresh=False`` once a process (what every
    write does, so a sequence of thousands of frames does not list its folder each time).
    Returns the removed temps.

    Examples
    --------
    >>> import tempfile, pathlib, subprocess, sys
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
    ...                       capture_output=True, text=True).stdout.strip()
    >>> _ = (folder / f".f.0014.tonekit-{gone}-ab12.tmp.png").write_bytes(b"")
    >>> [p.name for p in clean_leftovers(folder / "f.0014.png")] == [
    ...     f".f.0014.tonekit-{gone}-ab12.tmp.png"]
    True
    >>> list(folder.iterdir())
    []
    """
    if isinstance(targets, str | os.PathLike):
        targets = [targets]
    by_folder: dict[Path, set[str]] = {}
    for target in map(Path, targets):
        parent = target.parent if str(target.parent) else Path(".")
        by_folder.setdefault(parent, set()).add(target.name)
    removed = []
    for parent, names in by_folder.items():
        found = _leftovers(parent, fresh=fresh)
        for name in names:
            for path in found.pop(name, []):
                with contextlib.suppress(OSError):
                    _remove(path)
                    removed.append(Path(path))
    return removed


def remove_live_temps() -> None:
    """Remove every temp (file or folder) this process created and has not renamed yet."""
    for name in list(_LIVE):
        with contextlib.suppress(OSError):
            os.unlink(name)
        _LIVE.pop(name, None)
    for name in list(_LIVE_DIRS):
        shutil.rmtree(name, ignore_errors=True)
        _LIVE_DIRS.pop(name, None)


_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))

#: Threads inside :func:`deferred_signals` (thread id -> depth), and the signals that
#: arrived while the main thread was in one (handled when it leaves).
_GUARD = threading.Condition()
_DEFERRING: dict[int, int] = {}
_PENDING: list[int] = []
#: How long a signal waits for another thread's deferred step (a rename or two) to end.
_DEFER_WAIT_S = 30.0


def _defer(signum: int) -> bool:
    """True (and the signal recorded) when this thread is inside :func:`deferred_signals`;
    otherwise wait, a bounded while, for other threads to leave theirs."""
    with _GUARD:
        if _DEFERRING.get(threading.get_ident()):
            _PENDING.append(signum)
            return True
        _GUARD.wait_for(lambda: not _DEFERRING, timeout=_DEFER_WAIT_S)
    return False


def _on_signal(signum, frame) -> None:  # noqa: ARG001 - signal handler signature
    if _defer(signum):
        return
    remove_live_temps()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(128 + signum)


def _on_interrupt(signum, frame) -> None:
    """SIGINT: Python's KeyboardInterrupt, after a deferred step if one is running."""
    if _defer(signum):
        return
    signal.default_int_handler(signum, frame)


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Run a short step that must not be cut in two: SIGTERM, SIGHUP and SIGINT that
    arrive during it are handled when it ends (a signal handled in another thread waits
    for it). Needs :func:`install_signal_cleanup` for SIGTERM/SIGHUP; SIGINT is deferred
    either way when this runs in the main thread.

    Examples
    --------
    >>> with deferred_signals():
    ...     pass  # rename a folder away, rename its replacement in
    """
    tid = threading.get_ident()
    main = threading.current_thread() is threading.main_thread()
    own_sigint = main and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if own_sigint:
        signal.signal(signal.SIGINT, _on_interrupt)
    with _GUARD:
        _DEFERRING[tid] = _DEFERRING.get(tid, 0) + 1
    try:
        yield
    finally:
        with _GUARD:
            _DEFERRING[tid] -= 1
            if not _DEFERRING[tid]:
                del _DEFERRING[tid]
            _GUARD.notify_all()
            outermost = tid not in _DEFERRING
            pending = list(_PENDING) if outermost and main else []
            if pending:
                _PENDING.clear()
        if own_sigint:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        for signum in pending:  # now, outside the step, as if it had just arrived
            handler = signal.getsignal(signum)
            if handler is _on_interrupt:
                handler = signal.default_int_handler
            if callable(handler):
                handler(signum, None)
            else:  # SIG_DFL or SIG_IGN: what the system would have done
                os.kill(os.getpid(), signum)


def install_signal_cleanup() -> None:
    """On SIGTERM/SIGHUP remove this process's temporary files, then exit ``128 + signum``.

    For programs (the ``tonekit`` CLI entry point calls it); a library should not
    take over signals, so importing tonekit does not install it. Must be called from
    the main thread. Handlers a program set before are replaced; ``SIGINT`` keeps
    Python's ``KeyboardInterrupt``, which unwinds through the writers' own cleanup
    (after a :func:`deferred_signals` step, when one is running).

    Examples
    --------
    >>> import signal
    >>> install_signal_cleanup()
    >>> signal.getsignal(signal.SIGTERM).__name__
    '_on_signal'
    >>> signal.getsignal(signal.SIGINT).__name__
    '_on_interrupt'
    >>> _ = signal.signal(signal.SIGTERM, signal.SIG_DFL)  # undo for the doctest
    >>> _ = signal.signal(signal.SIGINT, signal.default_int_handler)
    """
    for sig in _SIGNALS:
        signal.signal(sig, _on_signal)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_interrupt)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    The temporary name keeps the target's extension, so libraries that pick a
    format from the extension (OpenImageIO, matplotlib) write the right one.
    Stale temps of tonekit's naming in the folder, and a killed writer's temps of
    ``path`` itself, are removed first (:func:`clean_leftovers`; the folder listed
    once per process).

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
    clean_leftovers(target, fresh=False)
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
