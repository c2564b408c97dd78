"""Start-up: ``tonekit --version``, ``--help`` and a 64x64 ``tonekit render``, from the shell.

Run: ``.venv/bin/python benchmarks/bench_startup.py [--repeats 15] [--importtime]``.

Each command runs as a fresh process (the console script ``tonekit`` beside this Python,
as a shell runs it), interleaved with its baseline round by round so that both see the
same machine load; the figures are medians over ``--repeats`` rounds, and the ratios are
taken between medians of the same run:

- ``tonekit --version`` and ``tonekit --help`` against ``python -c "import numpy, click"``;
- ``tonekit render builtin:sphere --size 64x64 -o OUT.png`` (the default preset) against a
  bare moderngl EGL context, ``python -c "import moderngl;
  moderngl.create_standalone_context(backend='egl')"``;
- shell completion (what bash runs on TAB, ``_TONEKIT_COMPLETE=bash_complete``): the
  command names (``tonekit <TAB>``) against ``python -c "import numpy, click"``, and the
  preset names (``tonekit render --preset <TAB>``) against ``tonekit render --help``, which
  imports the same command.

The package is byte-compiled first (as ``pip install`` leaves it), so that no run pays
for compiling tonekit's sources, whatever ``PYTHONDONTWRITEBYTECODE`` says.

``--importtime`` then prints the slowest imports of each tonekit command
(``python -X importtime``, cumulative microseconds), which is where start-up goes.

Targets (issue 19): ``--version`` and ``--help`` <= 2x their baseline; the render <= 3x
its baseline. Completion (issue 18): the command names <= 2x their baseline, like ``--help``;
a command's values <= 1.25x its ``--help`` (reading the names costs next to nothing).
"""

from __future__ import annotations

import argparse
import compileall
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PYTHON = sys.executable
#: The console script, as installed beside this Python (pip's entry point wrapper).
TONEKIT = str(Path(PYTHON).with_name("tonekit"))


def completion(words: str) -> list[str]:
    """What bash runs when TAB is pressed after ``words`` (the last word being completed)."""
    cword = len(words.split()) - (0 if words.endswith(" ") else 1)
    env = ["_TONEKIT_COMPLETE=bash_complete", f"COMP_WORDS={words}", f"COMP_CWORD={cword}"]
    return ["env", *env, TONEKIT]


def commands(out: Path) -> dict[str, list[str]]:
    render = [TONEKIT, "render", "builtin:sphere", "--size", "64x64", "-o", str(out)]
    return {
        "import numpy, click": [PYTHON, "-c", "import numpy, click"],
        "tonekit --version": [TONEKIT, "--version"],
        "tonekit --help": [TONEKIT, "--help"],
        "bare EGL context": [
            PYTHON,
            "-c",
            "import moderngl; moderngl.create_standalone_context(backend='egl')",
        ],
        "tonekit render 64x64": render,
        "complete tonekit <TAB>": completion("tonekit "),
        "tonekit render --help": [TONEKIT, "render", "--help"],
        "complete --preset <TAB>": completion("tonekit render --preset "),
    }


#: (command, its baseline, the target ratio)
TARGETS = (
    ("tonekit --version", "import numpy, click", 2.0),
    ("tonekit --help", "import numpy, click", 2.0),
    ("tonekit render 64x64", "bare EGL context", 3.0),
    ("complete tonekit <TAB>", "import numpy, click", 2.0),
    ("complete --preset <TAB>", "tonekit render --help", 1.25),
)


def compile_package() -> None:
    """Byte-compile tonekit's folders (``tonekit`` and the ones it maps in) once."""
    for name in ("tonekit", "tonekit.generators", "tonekit.renderer", "tonekit.gallery"):
        spec = importlib.util.find_spec(name)
        for folder in spec.submodule_search_locations or ():
            compileall.compile_dir(folder, quiet=1)


def run_once(argv: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def slowest_imports(argv: list[str], env: dict, n: int = 12) -> list[tuple[int, str]]:
    """The ``n`` largest cumulative import times (us, module) of one run of ``argv``."""
    if argv[0] == TONEKIT:  # what the console script runs, under -X importtime
        code = f"import sys; sys.argv = {['tonekit', *argv[1:]]!r}; "
        code += "from tonekit.cli import main; main()"
        run = [PYTHON, "-X", "importtime", "-c", code]
    else:
        run = [PYTHON, "-X", "importtime", *argv[1:]]
    res = subprocess.run(run, env=env, capture_output=True, text=True, check=True)
    rows = []
    for line in res.stderr.splitlines():
        if line.startswith("import time:") and "cumulative" not in line:
            _self, cumulative, name = line.removeprefix("import time:").split("|")
            rows.append((int(cumulative), name.strip()))
    rows.sort(reverse=True)
    return rows[:n]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--importtime", action="store_true", help="also list the slowest imports")
    ap.add_argument(
        "--strict", action="store_true", help="exit with status 1 when a target is missed"
    )
    args = ap.parse_args(argv)
    if not Path(TONEKIT).exists():
        sys.exit(f"no console script at {TONEKIT}: install tonekit into this environment")
    env = {**os.environ, "TONEKIT_QUIET": "1"}
    compile_package()
    with tempfile.TemporaryDirectory() as tmp:
        cmds = commands(Path(tmp) / "out.png")
        for argv_ in cmds.values():  # warm the file cache and the shader caches once
            run_once(argv_, env)
        times: dict[str, list[float]] = {name: [] for name in cmds}
        names = list(cmds)
        for k in range(args.repeats):
            order = names[k % len(names) :] + names[: k % len(names)]  # rotate the order
            for name in order:
                times[name].append(run_once(cmds[name], env))
        med = {name: statistics.median(t) for name, t in times.items()}
        print(f"start-up, {args.repeats} interleaved rounds, medians (min):")
        for name in names:
            print(f"  {name:24s} {med[name] * 1e3:7.1f} ms  ({min(times[name]) * 1e3:.1f} ms)")
        print("ratios (median / median of the baseline, same run):")
        for name, base, target in TARGETS:
            ratio = med[name] / med[base]
            verdict = "met" if ratio <= target else "MISSED"
            print(f"  {name:24s} {ratio:5.2f}x {base!r}  (target <= {target:g}x: {verdict})")
        missed = [name for name, base, target in TARGETS if med[name] / med[base] > target]
        if args.importtime:
            for name in ("tonekit --version", "tonekit --help", "tonekit render 64x64"):
                print(f"slowest imports of {name} (cumulative ms):")
                for us, module in slowest_imports(cmds[name], env):
                    print(f"  {us / 1e3:8.1f}  {module}")
    return 1 if (missed and args.strict) else 0


if __name__ == "__main__":
    sys.exit(main())
