"""Reproduce every X^2-Toon figure and check it by numbers.

``python gallery/reproduce.py [--out DIR] [--only fig12,fig19] [--size N]``: the same
command as ``tonekit gallery``, with the same options.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):
    # Run as a script: Python put gallery/ itself first on sys.path, where its modules
    # (scene, render, report...) would shadow top-level names. Put the repository root
    # (which holds gallery/ and tonekit/) there instead.
    _here = Path(__file__).resolve().parent
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _here]
    sys.path.insert(0, str(_here.parent))

from tonekit.gallery.cli import gallery  # noqa: E402  (after the path, when run as a script)


def main(argv=None):
    return gallery.main(args=argv, prog_name="python gallery/reproduce.py")


if __name__ == "__main__":
    main()
