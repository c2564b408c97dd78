"""Atomic file output: write to a temporary sibling, then rename over the target.

A reader never sees a half-written file, and a failed write leaves nothing
behind (neither a partial target nor the temporary file).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


def _target_mode(target: Path) -> int:
    """The existing file's permissions, else 0666 less the process umask."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    The temporary name keeps the target's extension, so libraries that pick a
    format from the extension (OpenImageIO, matplotlib) write the right one.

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
        from tonekit.errors import ImageIOError

        raise ImageIOError(f"path: output folder does not exist: '{parent}'")
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.stem}.", suffix=".tmp" + target.suffix, dir=parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        if not tmp.exists() or tmp.stat().st_size == 0:
            from tonekit.errors import ImageIOError

            raise ImageIOError(f"path: nothing was written for '{target}'")
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        os.chmod(tmp, _target_mode(target))
        os.replace(tmp, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
