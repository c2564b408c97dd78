"""The studio's workspace: the one folder it reads and writes, and the rules for its paths.

A request names files by a path relative to the workspace (``models/cup.obj``) or by a
preset name (``my_look``). :meth:`Workspace.resolve` refuses, with 403, anything that would
leave it: an absolute path, a ``..`` part, a backslash, or a symlink whose target is outside
(the check is made on the resolved path, so a link inside that points inside is fine). The
studio's own files (exports, temporaries) live in ``WORKSPACE/.studio/``; saved presets in
``WORKSPACE/presets/``. The shipped presets and models are reached by name only.
"""

from __future__ import annotations

import os
import re
import shutil
import time
from pathlib import Path

from tonekit.errors import TonekitError

from .errors import bad, forbidden, not_found

#: Where saved presets go, relative to the workspace.
PRESETS_DIR = "presets"
#: The studio's own folder inside the workspace (exports for the 3D view, temporaries).
CACHE_DIR = ".studio"
#: A preset name: what a file stem may be (no separators, no leading dot).
PRESET_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
#: Longest relative path a request may send.
MAX_PATH_CHARS = 512
#: Longest name of one file or folder (bytes of UTF-8): the limit of Linux, macOS and
#: Windows file systems; a longer one is refused before the file system says "too long".
MAX_NAME_BYTES = 255
#: Walking the workspace for models stops after this many folders deep and files found:
#: a workspace that is a home folder must not hang the model list.
MAX_DEPTH, MAX_MODELS = 6, 500


class WorkspaceError(TonekitError):
    """The workspace folder does not exist or is not a folder."""


class Workspace:
    """The folder ``root`` (which must exist) and the paths a request may use in it.

    Parameters
    ----------
    root : the workspace folder; resolved once, so later checks compare real paths.

    Examples
    --------
    >>> import tempfile
    >>> ws = Workspace(tempfile.mkdtemp())
    >>> ws.resolve("models/a.obj", param="model").name
    'a.obj'
    >>> ws.resolve("../etc/passwd", param="model")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    tonekit.studio.errors.ApiError: model: '..' is not allowed in a workspace path
    """

    def __init__(self, root):
        path = Path(root).expanduser()
        if not path.is_dir():
            raise WorkspaceError(f"--workspace: not a folder: '{path}'")
        self.root = path.resolve()

    @property
    def presets_dir(self) -> Path:
        return self.root / PRESETS_DIR

    @property
    def cache_dir(self) -> Path:
        return self.root / CACHE_DIR

    def scratch(self, kind: str) -> Path:
        """``.studio/KIND/`` (created): the studio's own files of one kind.

        Each folder on the way is checked before it is used or created, and again after:
        a ``.studio`` (or ``.studio/KIND``) that is a symlink out of the workspace is 403
        naming ``.studio``, and nothing is created through it.
        """
        folder = self.root
        for part in (CACHE_DIR, kind):
            folder = folder / part
            self._own_folder(folder)
            try:
                folder.mkdir(exist_ok=True)
            except FileExistsError:  # a file where the folder goes
                raise forbidden(
                    CACHE_DIR, f"{CACHE_DIR}: {self.relative(folder)!r} is not a folder"
                ) from None
            self._own_folder(folder)
        return folder

    def _own_folder(self, folder: Path) -> None:
        """403 (``.studio``) when ``folder``, links followed, is outside the workspace."""
        if not folder.resolve().is_relative_to(self.root):
            rel = folder.relative_to(self.root).as_posix()
            raise forbidden(
                CACHE_DIR,
                f"{CACHE_DIR}: {rel!r} leads outside the workspace (a symlink out?); the studio "
                "writes its own files only inside it",
                rel,
            )

    def resolve(self, text, *, param: str) -> Path:
        """The real path of ``text``, a path relative to the workspace; 403 when it leaves it.

        ``text`` must be a relative path of at most :data:`MAX_PATH_CHARS` characters, each
        name at most :data:`MAX_NAME_BYTES` bytes, without ``..`` parts or backslashes (422
        when it is not a string, too long, or cannot be resolved). It need not exist.
        """
        if not isinstance(text, str) or not text.strip():
            raise bad(param, f"{param}: expected a path relative to the workspace", text)
        if len(text) > MAX_PATH_CHARS or "\0" in text:
            raise bad(
                param,
                f"{param}: expected a path of at most {MAX_PATH_CHARS} characters",
                f"a path of {len(text)} characters",
            )
        longest = max(len(part.encode("utf-8", "surrogatepass")) for part in text.split("/"))
        if longest > MAX_NAME_BYTES:
            raise bad(
                param,
                f"{param}: a name in the path is {longest} bytes long; at most "
                f"{MAX_NAME_BYTES} (a file system's limit)",
                f"a path of {len(text)} characters",
            )
        if "\\" in text:
            raise forbidden(
                param, f"{param}: backslashes are not allowed in a workspace path", text
            )
        rel = Path(text)
        if rel.is_absolute():
            raise forbidden(param, f"{param}: absolute paths are not allowed: {text!r}", text)
        if ".." in rel.parts:
            raise forbidden(param, f"{param}: '..' is not allowed in a workspace path", text)
        try:
            real = (self.root / rel).resolve()  # follows symlinks: the target is checked
        except (OSError, RuntimeError) as exc:  # a loop of links, say
            raise bad(param, f"{param}: {text!r} cannot be resolved: {exc}", text) from None
        if not real.is_relative_to(self.root):
            raise forbidden(param, f"{param}: {text!r} leads outside the workspace", text)
        return real

    def existing_file(self, text, *, param: str) -> Path:
        """:meth:`resolve`, and the file must exist (404 otherwise)."""
        path = self.resolve(text, param=param)
        try:
            found = path.is_file()
        except OSError as exc:  # the file system refuses the name (too long for it, say)
            raise bad(param, f"{param}: {text!r} cannot be read: {exc.strerror}", text) from None
        if not found:
            raise not_found(param, f"{param}: no such file in the workspace: {text!r}", text)
        return path

    def relative(self, path: Path) -> str | None:
        """``path`` relative to the workspace (POSIX form), or None when it is outside."""
        real = Path(path).resolve()
        return real.relative_to(self.root).as_posix() if real.is_relative_to(self.root) else None

    # ------------------------------------------------------------------ presets
    def preset_file(self, name, *, param: str = "name") -> Path:
        """``presets/NAME.toml`` for a valid preset name (403 for a path, 422 otherwise)."""
        if isinstance(name, str) and ("/" in name or "\\" in name or ".." in name):
            raise forbidden(param, f"{param}: a preset name, not a path: {name!r}", name)
        if not isinstance(name, str) or not PRESET_NAME.fullmatch(name):
            raise bad(
                param,
                f"{param}: expected a preset name (letters, digits, '_', '-', '.', at most 64, "
                f"not starting with a dot), got {name!r}",
                name,
            )
        return self.resolve(f"{PRESETS_DIR}/{name}.toml", param=param)

    def preset_names(self) -> list[str]:
        """Names of the presets saved in the workspace (``presets/*.toml``), sorted."""
        folder = self.presets_dir
        if not folder.is_dir() or self.relative(folder) is None:
            return []
        out = []
        for f in folder.glob("*.toml"):
            if PRESET_NAME.fullmatch(f.stem) and f.is_file() and self.relative(f) is not None:
                out.append(f.stem)
        return sorted(out)

    # ------------------------------------------------------------------- models
    def model_files(self, extensions) -> list[str]:
        """Model files in the workspace (relative POSIX paths), hidden folders and links out
        skipped, at most :data:`MAX_MODELS`."""
        return self._files(extensions)

    def scene_files(self) -> list[str]:
        """Scene files in the workspace: its ``.toml`` files (relative POSIX paths) but the
        saved presets (``presets/``), hidden folders and links out skipped, at most
        :data:`MAX_MODELS`."""
        return self._files((".toml",), skip=(PRESETS_DIR,))

    def _files(self, extensions, *, skip=()) -> list[str]:
        """Files of the workspace whose names end in ``extensions``; the top-level folders
        ``skip`` not walked."""
        exts = tuple(e.lower() for e in extensions)
        found: list[str] = []
        for folder, dirs, files in os.walk(self.root, followlinks=False):
            depth = len(Path(folder).relative_to(self.root).parts)
            dirs[:] = sorted(
                d
                for d in dirs
                if not d.startswith(".")
                and depth < MAX_DEPTH
                and _nameable(d)
                and not (depth == 0 and d in skip)
            )
            for name in sorted(files):
                if not _nameable(name):
                    continue  # not UTF-8 on disk: no request (JSON) can name it
                if name.lower().endswith(exts) and not name.startswith("."):
                    rel = self.relative(Path(folder) / name)
                    if rel is not None:
                        found.append(rel)
                        if len(found) >= MAX_MODELS:
                            return found
        return found


def _nameable(name: str) -> bool:
    """False for a file name that is not UTF-8 on disk (Python holds it with surrogates)."""
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def prune(folder: Path, *, keep: int) -> None:
    """Remove all but the ``keep`` most recently modified entries of ``folder``.

    The exports of the 3D view are one folder per state; an afternoon of dragging sliders
    must not fill the disk.
    """
    entries = sorted(folder.iterdir(), key=lambda p: p.stat().st_mtime, reverse=True)
    for old in entries[keep:]:
        if old.is_dir() and not old.is_symlink():
            shutil.rmtree(old, ignore_errors=True)
        else:
            old.unlink(missing_ok=True)


def touch(path: Path) -> None:
    """Mark ``path`` as just used (for :func:`prune`)."""
    now = time.time()
    os.utime(path, (now, now))
