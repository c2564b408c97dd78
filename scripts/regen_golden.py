"""Rewrite the golden images of tests/golden/ after an intended change of look,
or measure how much the GL renders vary on this machine.

    .venv/bin/python scripts/regen_golden.py              # rewrite every case
    .venv/bin/python scripts/regen_golden.py NAME...      # some
    .venv/bin/python scripts/regen_golden.py --variation  # measure, write nothing

Open the PNGs it writes (tests/golden/data/) and check them before committing.

``--variation`` renders every GL case in fresh processes under several llvmpipe
set-ups (``LP_NUM_THREADS`` = 1, 2, 4 and the default, and the 128-bit code path
``LP_NATIVE_VECTOR_WIDTH=128``), each ``--repeat`` times, and prints the error of
each run against the stored PNG and against the first run, in 8-bit steps: the
numbers behind ``TOLERANCE`` in tests/golden/test_golden.py.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from tonekit import io

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "golden" / "data"
_spec = importlib.util.spec_from_file_location("golden_cases", ROOT / "tests/golden/cases.py")
_cases = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_cases)
CASES = _cases.CASES

#: llvmpipe set-ups of ``--variation``: name -> environment overrides.
SETUPS = {
    "default": {},
    "LP_NUM_THREADS=1": {"LP_NUM_THREADS": "1"},
    "LP_NUM_THREADS=2": {"LP_NUM_THREADS": "2"},
    "LP_NUM_THREADS=4": {"LP_NUM_THREADS": "4"},
    "LP_NATIVE_VECTOR_WIDTH=128": {"LP_NATIVE_VECTOR_WIDTH": "128"},
}


def regenerate(names: list[str]) -> int:
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"unknown case(s): {', '.join(unknown)}; valid: {', '.join(sorted(CASES))}")
        return 2
    for name in names or sorted(CASES):
        maker, _ = CASES[name]
        path = DATA / f"{name}.png"
        io.write_image(path, maker(), bit_depth=8)
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


def _dump(path: str) -> int:
    """Render every GL case and save the float images (and the GL renderer string)."""
    from tonekit.renderer import Renderer

    out = {n: np.clip(make(), 0.0, 1.0) for n, (make, kind) in CASES.items() if kind == "render"}
    with Renderer(size=(8, 8)) as r:
        out["_renderer"] = np.array(r.gl_info.get("GL_RENDERER", "unknown"))
    np.savez(path, **out)
    return 0


def variation(repeat: int) -> int:
    gl = sorted(n for n, (_, kind) in CASES.items() if kind == "render")
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for setup, env in SETUPS.items():
            for k in range(repeat):
                path = os.path.join(tmp, f"{len(runs)}.npz")
                proc = subprocess.run(
                    [sys.executable, __file__, "--dump", path],
                    env={**os.environ, **env},
                    capture_output=True,
                    text=True,
                )
                if proc.returncode:
                    print(f"{setup}: render failed:\n{proc.stderr}")
                    return 1
                data = np.load(path)
                runs.append((f"{setup} #{k + 1}", {n: data[n] for n in gl}, str(data["_renderer"])))
    print(f"GL: {', '.join(sorted({r[2] for r in runs}))}")
    print("error in 8-bit steps: mean / 99th percentile / max; vs the stored PNG | vs run 1")
    worst = {n: [0.0, 0.0, 0.0, 0.0] for n in gl}
    for name in gl:
        stored = io.read_image(DATA / f"{name}.png")
        print(f"{name} {stored.shape}")
        for label, images, _ in runs:
            err = np.abs(images[name] - stored) * 255.0
            run = float(np.abs(images[name] - runs[0][1][name]).max() * 255.0)
            p99 = float(np.percentile(err, 99))
            w = worst[name]
            w[:] = [max(w[0], err.mean()), max(w[1], p99), max(w[2], err.max()), max(w[3], run)]
            print(f"  {label:32s} {err.mean():.3f} / {p99:.3f} / {err.max():.3f} | max {run:.4f}")
    print("worst over the runs (mean, p99, max vs PNG; max vs run 1):")
    for name, (mean, p99, mx, run) in worst.items():
        print(f"  {name}: {mean:.3f}, {p99:.3f}, {mx:.3f}; {run:.4f}")
    return 0


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="cases to rewrite (default: all)")
    ap.add_argument("--variation", action="store_true", help="measure; write nothing")
    ap.add_argument("--repeat", type=int, default=2, help="runs per set-up (--variation)")
    ap.add_argument("--dump", metavar="NPZ", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.dump:
        return _dump(args.dump)
    if args.variation:
        return variation(max(1, args.repeat))
    return regenerate(args.names)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
