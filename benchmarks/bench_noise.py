"""Benchmark: tonekit's NumPy fBm against pyfastnoiselite and opensimplex.

5-octave fBm at 1024 x 1024 (lacunarity 2, gain 0.5, 8 cells across):

- ``noise_field(kind="gradient"|"simplex")`` (vectorised NumPy),
- pyfastnoiselite ``FastNoiseLite.gen_from_coords`` (Cython/C++), Perlin and
  OpenSimplex2 with its built-in FBm,
- ``opensimplex.noise2array``, one call per octave summed with the same
  weights (the library has no fBm). Without numba installed opensimplex
  runs pure-Python loops and is very slow, so it gets fewer repeats
  (``--os-repeats``) inside the same interleaved loop.

Every repeat runs all contenders in turn (interleaved), and the median of
each is reported with its ratio to ``noise_field(kind="gradient")``; then the
issue-19 target, tonekit's simplex fBm at most the time of FastNoiseLite's
OpenSimplex2 fBm (same octaves, lacunarity, gain and size).

Run: ``.venv/bin/python benchmarks/bench_noise.py [--size 1024] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tonekit.generators.noise import noise_field  # noqa: E402

OCTAVES, LACUNARITY, GAIN, SCALE = 5, 2.0, 0.5, 8.0


def _ours(kind, size):
    def run():
        return noise_field(
            (size, size),
            kind=kind,
            scale=SCALE,
            octaves=OCTAVES,
            lacunarity=LACUNARITY,
            gain=GAIN,
            rng=1,
        )

    return run


def _fastnoiselite(noise_type, size):
    from pyfastnoiselite.pyfastnoiselite import FastNoiseLite, FractalType, NoiseType

    fnl = FastNoiseLite(1)
    fnl.noise_type = getattr(NoiseType, noise_type)
    fnl.fractal_type = FractalType.FractalType_FBm
    fnl.fractal_octaves = OCTAVES
    fnl.fractal_lacunarity = LACUNARITY
    fnl.fractal_gain = GAIN
    fnl.frequency = SCALE / size  # lattice cells per pixel
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    coords = np.stack([xx.ravel(), yy.ravel()])  # (2, N), as gen_from_coords wants

    def run():
        return fnl.gen_from_coords(coords).reshape(size, size)

    return run


def _opensimplex(size):
    import opensimplex

    opensimplex.seed(1)
    pix = np.arange(size, dtype=np.float64)

    def run():
        acc = np.zeros((size, size))
        for k in range(OCTAVES):
            f = SCALE / size * LACUNARITY**k
            acc += GAIN**k * opensimplex.noise2array(pix * f, pix * f)
        return acc

    return run


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--os-repeats", type=int, default=1, help="repeats for opensimplex (slow)")
    ap.add_argument("--no-opensimplex", action="store_true")
    args = ap.parse_args(argv)
    size = args.size

    contenders = {
        "tonekit gradient": _ours("gradient", size),
        "tonekit simplex": _ours("simplex", size),
        "fastnoiselite Perlin": _fastnoiselite("NoiseType_Perlin", size),
        "fastnoiselite OpenSimplex2": _fastnoiselite("NoiseType_OpenSimplex2", size),
    }
    os_note = ""
    if not args.no_opensimplex:
        contenders["opensimplex noise2array"] = _opensimplex(size)
        if importlib.util.find_spec("numba") is None:
            os_note = " (numba not installed: pure-Python fallback)"
    times = {name: [] for name in contenders}
    for name, run in contenders.items():  # warm-up: imports, caches, numba JIT if any
        if not name.startswith("opensimplex"):
            run()
    for rep in range(args.repeats):
        for name, run in contenders.items():
            if name.startswith("opensimplex") and rep >= args.os_repeats:
                continue
            t0 = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - t0)

    print(
        f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared with "
        "other work: compare the ratios measured in one run, not absolute times)"
    )
    base = statistics.median(times["tonekit gradient"])
    print(f"5-octave fBm, {size}x{size}, medians of interleaved repeats")
    print(f"{'contender':32s} {'median ms':>10s} {'runs':>5s} {'vs tonekit gradient':>20s}")
    for name, ts in times.items():
        med = statistics.median(ts)
        note = os_note if name.startswith("opensimplex") else ""
        print(f"{name:32s} {med * 1e3:10.1f} {len(ts):5d} {med / base:19.2f}x{note}")
    ratio = statistics.median(times["tonekit simplex"]) / statistics.median(
        times["fastnoiselite OpenSimplex2"]
    )
    print(
        f"tonekit simplex / fastnoiselite OpenSimplex2: {ratio:.2f}x "
        f"(target <= 1.00x: {'met' if ratio <= 1.0 else 'MISSED'}; both single-threaded)"
    )


if __name__ == "__main__":
    main()
