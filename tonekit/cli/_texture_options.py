"""What ``tonekit texture`` and its sub-commands share: the extensions ``-o`` takes, and the
options that tonekit's parameter names stand for in their errors."""

from __future__ import annotations

from tonekit import io

#: Library parameter names -> the options of ``tonekit texture NAME``.
OPTION_NAMES = {
    "path": "-o/--output",
    "frames": "--frames",
    "fps": "--fps",
    "bit_depth": "--bit-depth",
    "shape": "--size",
    "levels": "--tam",
    "detail_rows": "--detail-rows",
}


def tam_extensions() -> list[str]:
    """Extensions ``-o`` accepts with ``--tam`` (one subimage a level)."""
    return list(io.TAM_EXTENSIONS)


def single_extensions() -> list[str]:
    """Extensions ``-o`` accepts for one texture (whatever :mod:`tonekit.io` writes)."""
    return list(io.WRITE_FORMATS)


def sequence_extensions() -> list[str]:
    """Extensions ``-o`` accepts with ``--frames``."""
    return [e for e, f in io.WRITE_FORMATS.items() if f.multi] + [".mp4"]
