"""A small GLSL preprocessor: ``#include``, a ``#define`` prefix and a line map.

Pure Python, no GL. The assembled source is::

    #version ...            <- the root file's #version, always first
    #define NAME VALUE      <- the define prefix, sorted by name
    ...root file with every #include "file.glsl" replaced by that file...

Drivers report errors against the *assembled* line numbers (we do not emit
``#line``: drivers disagree on its numbering and Mesa ignores its source-string
number), so :class:`ShaderSource` keeps ``line_map``: assembled line -> (file,
line). :meth:`ShaderSource.context` turns a driver's line into numbered lines of
the original file.

Includes resolve relative to the shader directory (never the including file's
folder, never outside the directory). ``#pragma once`` makes a file include at
most once; a file that includes itself, directly or through others, is an error,
as is nesting deeper than ``max_depth``.

Examples
--------
>>> src = preprocess("main.glsl", defines={"USE_BLEND": None, "N": 4},
...                  loader={"main.glsl": "#version 330 core\\n#include \\"a.glsl\\"\\n",
...                          "a.glsl": "float f;\\n"})
>>> print(src.text)
#version 330 core
#define N 4
#define USE_BLEND
float f;
<BLANKLINE>
>>> src.origin(4)
('a.glsl', 1)
"""

from __future__ import annotations

import posixpath
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from .errors import ShaderError

#: Where the package's shaders live.
SHADER_DIR = Path(__file__).with_name("shaders")

_INCLUDE = re.compile(r"^\s*#\s*include\b\s*(.*?)\s*(//.*)?$")
_INCLUDE_NAME = re.compile(r'^"([^"]+)"$')
_VERSION = re.compile(r"^\s*#\s*version\b")
_PRAGMA_ONCE = re.compile(r"^\s*#\s*pragma\s+once\s*(//.*)?$")
_DEFINE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_BLANK_OR_COMMENT = re.compile(r"^\s*(//.*)?$")

#: Pseudo file name of the define prefix in the line map.
DEFINES_FILE = "<defines>"


class PreprocessError(ShaderError):
    """A shader source cannot be assembled (missing include, cycle, bad define...)."""


@dataclass(frozen=True)
class ShaderSource:
    """Assembled GLSL plus the map back to the original files.

    Attributes
    ----------
    name : the root file name.
    text : the assembled source.
    line_map : ``line_map[i - 1] = (file, line)`` for assembled line ``i`` (1-based).
    files : the original lines of every file read, by name (the define prefix as
        :data:`DEFINES_FILE`).
    """

    name: str
    text: str
    line_map: tuple[tuple[str, int], ...]
    files: Mapping[str, tuple[str, ...]]

    def origin(self, line: int) -> tuple[str, int]:
        """(file, line) of assembled line ``line`` (1-based); ``(name, line)`` if out of range."""
        if 1 <= line <= len(self.line_map):
            return self.line_map[line - 1]
        return (self.name, line)

    def context(self, line: int, *, radius: int = 3) -> str:
        """Numbered lines of the original file around assembled line ``line``.

        The faulty line is marked with ``>``.
        """
        file, lineno = self.origin(line)
        lines = self.files.get(file, ())
        if not lines:
            return f"  ({file}:{lineno}: source not available)"
        lo, hi = max(1, lineno - radius), min(len(lines), lineno + radius)
        width = len(str(hi))
        out = []
        for i in range(lo, hi + 1):
            mark = ">" if i == lineno else " "
            out.append(f"{mark} {i:>{width}} | {lines[i - 1]}")
        return "\n".join(out)


Loader = Callable[[str], str]


def _make_loader(loader: Path | str | Mapping[str, str] | Loader | None) -> Loader:
    if loader is None:
        loader = SHADER_DIR
    if isinstance(loader, Mapping):
        table = dict(loader)

        def load(name: str) -> str:
            if name not in table:
                raise FileNotFoundError(name)
            return table[name]

        return load
    if callable(loader):
        return loader
    root = Path(loader)

    def load_file(name: str) -> str:
        return (root / name).read_text(encoding="utf-8")

    return load_file


def _normalise_include(name: str, *, where: str) -> str:
    norm = posixpath.normpath(name.replace("\\", "/"))
    if posixpath.isabs(norm) or norm == ".." or norm.startswith("../"):
        raise PreprocessError(f"{where}: #include {name!r} leaves the shader directory")
    return norm


def _format_define(name: str, value) -> str:
    if not isinstance(name, str) or not _DEFINE_NAME.match(name):
        raise PreprocessError(f"define name {name!r} is not a GLSL identifier")
    if value is None or value is True:
        return f"#define {name}"
    if isinstance(value, bool):  # False: the caller meant "not defined"
        raise PreprocessError(f"define {name}=False: leave it out of the define set instead")
    text = str(value)
    if "\n" in text or "\r" in text:
        raise PreprocessError(f"define {name}: value {text!r} contains a newline")
    return f"#define {name} {text}"


def preprocess(
    name: str,
    *,
    defines: Mapping[str, object] | None = None,
    loader: Path | str | Mapping[str, str] | Loader | None = None,
    max_depth: int = 8,
) -> ShaderSource:
    """Assemble the GLSL file ``name`` with its includes and a define prefix.

    Parameters
    ----------
    name : root file, relative to the shader directory.
    defines : ``{NAME: value}``; ``None`` or ``True`` gives a bare ``#define NAME``.
        Emitted sorted by name so the same set gives the same text.
    loader : a directory (default: the package's ``shaders/``), a mapping
        ``{file name: text}`` (tests) or a callable ``name -> text``.
    max_depth : deepest include nesting allowed (the root is depth 0).

    Returns
    -------
    ShaderSource

    Raises
    ------
    PreprocessError
        Missing file, include cycle, nesting deeper than ``max_depth``,
        ``#version`` missing / not first / inside an include, bad define.

    Examples
    --------
    >>> preprocess("a", loader={"a": "#version 330 core\\nvoid main(){}\\n"}).text.splitlines()[0]
    '#version 330 core'
    """
    load = _make_loader(loader)
    files: dict[str, tuple[str, ...]] = {}
    out: list[str] = []
    line_map: list[tuple[str, int]] = []
    once: set[str] = set()

    def read(fname: str, *, where: str) -> tuple[str, ...]:
        if fname not in files:
            try:
                text = load(fname)
            except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
                raise PreprocessError(f"{where}: shader file {fname!r} not found") from None
            files[fname] = tuple(text.splitlines())
        return files[fname]

    root_name = _normalise_include(name, where="preprocess")
    root = read(root_name, where="preprocess")

    # #version must be the first directive: only blank lines and // comments before it.
    version_at = None
    for i, line in enumerate(root):
        if _VERSION.match(line):
            version_at = i
            break
        if not _BLANK_OR_COMMENT.match(line):
            break
    if version_at is None:
        raise PreprocessError(f"{root_name}: the first directive must be #version")
    out.append(root[version_at].strip())
    line_map.append((root_name, version_at + 1))

    define_lines = [_format_define(k, v) for k, v in sorted((defines or {}).items())]
    files[DEFINES_FILE] = tuple(define_lines)
    for i, line in enumerate(define_lines, start=1):
        out.append(line)
        line_map.append((DEFINES_FILE, i))

    def emit(fname: str, lines: tuple[str, ...], stack: tuple[str, ...], skip: int | None):
        for i, line in enumerate(lines, start=1):
            if skip is not None and i == skip:
                continue
            where = f"{fname}:{i}"
            if _VERSION.match(line):
                raise PreprocessError(f"{where}: #version is only allowed first in the root file")
            if _PRAGMA_ONCE.match(line):
                once.add(fname)
                continue
            m = _INCLUDE.match(line)
            if m:
                target = _INCLUDE_NAME.match(m.group(1))
                if not target:
                    raise PreprocessError(f'{where}: expected #include "file.glsl", got {line!r}')
                child = _normalise_include(target.group(1), where=where)
                if child in stack:
                    chain = " -> ".join((*stack, child))
                    raise PreprocessError(f"{where}: include cycle: {chain}")
                if len(stack) > max_depth:
                    chain = " -> ".join((*stack, child))
                    raise PreprocessError(
                        f"{where}: includes nested deeper than max_depth={max_depth}: {chain}"
                    )
                child_lines = read(child, where=where)
                if child in once:
                    continue
                emit(child, child_lines, (*stack, child), None)
                continue
            out.append(line)
            line_map.append((fname, i))

    emit(root_name, root, (root_name,), version_at + 1)
    return ShaderSource(
        name=root_name,
        text="\n".join(out) + "\n",
        line_map=tuple(line_map),
        files=files,
    )


# Driver log formats: Mesa "0:12(5): error: ...", NVIDIA "0(12) : error ...",
# AMD / ANGLE "ERROR: 0:12: ...".
_LOG_PATTERNS = (
    re.compile(r"^\s*(?:ERROR|WARNING):\s*\d+:(\d+):\s*(.*)$"),
    re.compile(r"^\s*\d+:(\d+)\(\d+\):\s*(.*)$"),
    re.compile(r"^\s*\d+\((\d+)\)\s*:\s*(.*)$"),
)


def parse_log(log: str) -> list[tuple[int, str]]:
    """(assembled line, message) for every line of a driver log that names a line.

    Examples
    --------
    >>> parse_log("0:12(5): error: bad")
    [(12, 'error: bad')]
    """
    found = []
    for raw in log.splitlines():
        for pat in _LOG_PATTERNS:
            m = pat.match(raw)
            if m:
                found.append((int(m.group(1)), m.group(2).strip()))
                break
    return found
