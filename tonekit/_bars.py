"""The progress bars :mod:`tonekit.progress` shows on a terminal (tqdm, on stderr)."""

from __future__ import annotations

import sys

from tqdm import tqdm


def bar(*, total: int | None, desc: str, unit: str = "it", **kwargs) -> tqdm:
    """A bar on stderr that leaves no line behind when it closes."""
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, **kwargs)
