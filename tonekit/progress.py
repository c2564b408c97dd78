"""Progress bars for long work: on stderr when it is a terminal, silent otherwise.

One place decides whether a bar is shown, so every command behaves the same:
a bar appears only when stderr is a terminal and the user did not ask for
``--quiet`` (or set ``TONEKIT_QUIET=1``). Pipes, CI logs and tests see nothing, and
do not import tqdm: the bars are drawn by :mod:`tonekit._bars`, imported when the first
bar is shown.

Examples
--------
>>> with progress(total=3, desc="frames", quiet=True) as bar:
...     for _ in range(3):
...         bar.update(1)
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import TypeVar

T = TypeVar("T")

#: The module that draws bars (tqdm), imported with the first bar shown.
_BARS = "tonekit._bars"


def enabled(*, quiet: bool = False) -> bool:
    """True when a progress bar should be drawn."""
    if quiet or os.environ.get("TONEKIT_QUIET", "") not in ("", "0"):
        return False
    return sys.stderr is not None and sys.stderr.isatty()


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def set_postfix_str(self, s: str) -> None:
        pass


@contextmanager
def progress(*, total: int | None, desc: str, quiet: bool = False, unit: str = "it"):
    """A bar with ``update(n)``; a silent stand-in when bars are off."""
    if not enabled(quiet=quiet):
        yield _Silent()
        return
    with importlib.import_module(_BARS).bar(total=total, desc=desc, unit=unit) as bar:
        yield bar


def track(
    items: Iterable[T], *, total: int | None = None, desc: str, quiet: bool = False
) -> Iterator[T]:
    """Iterate ``items`` with a bar (see :func:`progress`)."""
    if total is None and hasattr(items, "__len__"):
        total = len(items)  # type: ignore[arg-type]
    with progress(total=total, desc=desc, quiet=quiet) as bar:
        for item in items:
            yield item
            bar.update(1)
