"""Frame-sequence file names: ``name.####.ext`` (Blender's ``#``) or ``name.%04d.ext``.

One definition for every command that reads or writes frame sequences (``tonekit shade``'s
passes and outputs, ``tonekit render``'s shots).

>>> expand("shot/p.####.exr", 12), expand("f.%03d.png", 7), is_pattern("a.png")
('shot/p.0012.exr', 'f.007.png', False)
"""

from __future__ import annotations

import re

#: The frame-number part of a pattern: ``#`` (one a digit) or ``%0Nd``.
PATTERN = re.compile(r"#+|%0?(\d*)d")


def expand(pattern: str, frame: int) -> str:
    """``shot/p.####.exr`` or ``shot/p.%04d.exr`` at ``frame`` -> ``shot/p.0012.exr``."""

    def sub(m):
        width = len(m.group(0)) if m.group(0).startswith("#") else int(m.group(1) or 0)
        return f"{frame:0{width}d}"

    return PATTERN.sub(sub, pattern, count=1)


def is_pattern(path: str) -> bool:
    """Whether ``path`` names a sequence of frame files."""
    return PATTERN.search(path) is not None
