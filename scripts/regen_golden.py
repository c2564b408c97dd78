"""Rewrite the golden images of tests/golden/ after an intended change of look.

    .venv/bin/python scripts/regen_golden.py          # every case
    .venv/bin/python scripts/regen_golden.py NAME...  # some

Open the PNGs it writes (tests/golden/data/) and check them before committing.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from tonekit import io

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("golden_cases", ROOT / "tests/golden/cases.py")
_cases = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_cases)
CASES = _cases.CASES


def main(names: list[str]) -> int:
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"unknown case(s): {', '.join(unknown)}; valid: {', '.join(sorted(CASES))}")
        return 2
    for name in names or sorted(CASES):
        maker, _ = CASES[name]
        path = ROOT / "tests" / "golden" / "data" / f"{name}.png"
        io.write_image(path, maker(), bit_depth=8)
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
