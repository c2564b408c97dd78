"""Benchmark: blue-noise stipple positions and the hatching tonal art map.

Stipple positions, 10k points on a 512 x 512 torus:

- ``blue_noise_points`` (progressive Poisson-disk dart throwing, vectorised),
- the same plus 5 weighted-Lloyd iterations (``relax_iterations=5``),
- naive sequential dart throwing (Cook 1986) in plain Python with a grid,
  at the radius ``blue_noise_points`` reaches, until 10k points or a dart
  budget is spent; and again at 0.75 of the hexagonal spacing (a denser,
  better-spaced target that sequential darts cannot fill: it stops at the
  dart budget short of 10k points),
- white noise + 10 Lloyd iterations (Secord-style relaxation from scratch),
- white noise (quality reference only).

Each row reports time and quality: the normalised minimum distance (over the
hexagonal spacing; higher is better, white noise ~0) and the mean
periodogram below half the blue-noise peak frequency (white noise ~1).

TAM art maps (``make_art_maps``, 256 x 256, 6 levels): hatching, stipple and
stipple relaxed 4 iterations per level, with each level's darkness at mip 0
and at the coarsest drawn mip (they match: mips are drawn, not filtered).

Hatching, 512 x 256 TAM (8 levels, default parameters):

- ``hatching`` (placement + nesting + calibration + colour),
- ``hatching_levels`` (placement and the level images only),
- tonekit's own rasteriser drawing the TAM's strokes (each stroke once, in the
  level it is born at, then nested sums): the drawing inside ``hatching_levels``
  without its placement search,
- cv2.line baselines drawing the *same strokes* into every level image they
  belong to (no placement search, no calibration): LINE_AA at 1x with
  thickness 2, and LINE_8 on a 4x supersampled canvas downsampled with
  INTER_AREA (comparable antialiasing).

Times are wall and this thread's CPU time (every contender is single-threaded; on a
shared machine CPU time is the steadier figure). Issue 19's target: tonekit's drawing
at most 1.5 times cv2.line AA drawing the same strokes.

Weighted Lloyd relaxation against Rougier 2017 (issue 10, section 3): the
reference replication of Secord's weighted Voronoi stippling, run from its own
files (``--rougier-dir``, default ``../shared/peers/rougier2017``; imported at
run time, never copied here). Same work for both: its ``gradient.png``
density prepared as its ``stippler.py`` does (grey levels, nearest-neighbour
``scipy.ndimage.zoom``, threshold 255, ``1 - normalize``, rows flipped) at
``--zoom 2`` (2048 x 512), the same 10,000 initial points (its rejection
sampling, seeded) and 50 iterations. Both results are scored by one measure,
the weighted centroidal energy ``sum(w * d**2)`` over pixel centres to the
nearest site (exact, k-d tree). Rougier's centroid code puts density column
``j`` at ``x = j - 1`` and row ``i`` at ``y = i``, where tonekit puts pixel
centres at ``(j + 0.5, i + 0.5)``; its points are moved by ``(+1.5, +0.5)``
into tonekit's frame before scoring (the raw energy is printed too).
tonekit runs ``--repeats`` times (median), around Rougier's single run.

All contenders run in turn in every repeat (interleaved); medians are
reported with the ratio to the first row of each table. PNGs of both
textures and of both TAMs (a row per drawn mip level) go to ``--png-dir``
(default ``out/hatching``).

Run: ``.venv/bin/python benchmarks/bench_hatching_stipple.py [--repeats 3]
[--only stipple,hatching,tam,lloyd,pictures]`` (the Lloyd table takes a few
minutes: Rougier's 50 iterations).
"""

from __future__ import annotations

import argparse
import math
import os
import random
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tonekit.generators import hatching as hatching_module  # noqa: E402
from tonekit.generators._bluenoise import centroidal_energy, hex_spacing, lloyd_relax  # noqa: E402
from tonekit.generators.hatching import hatching, hatching_levels, hatching_strokes  # noqa: E402
from tonekit.generators.stipple import (  # noqa: E402
    blue_noise_points,
    normalized_min_distance,
    radial_power_spectrum,
    stipple,
)
from tonekit.generators.tam import make_art_maps, tam_darkness  # noqa: E402

N_POINTS, SIZE = 10_000, 512
TAM_SHAPE = (256, 512)
ROUGIER_DIR = ROOT.parent / "shared" / "peers" / "rougier2017"
SECTIONS = ("stipple", "hatching", "tam", "lloyd", "pictures")
TAM_SIDE, TAM_LEVELS = 256, 6


def low_frequency_power(points, size, n):
    r, p = radial_power_spectrum(points, (size, size))
    peak = size / math.sqrt(size * size / n)
    return float(p[(r >= 1) & (r < 0.5 * peak)].mean())


def dart_throwing(n, size, radius, seed, max_darts):
    """Sequential dart throwing in pure Python, grid-accelerated, on a torus."""
    rnd = random.Random(seed)
    cell = radius / math.sqrt(2.0)
    g = max(1, int(size / cell))
    cell = size / g
    grid: dict[tuple[int, int], tuple[float, float]] = {}
    pts = []
    r2 = radius * radius
    k = math.ceil(radius / cell)
    for _ in range(max_darts):
        x, y = rnd.random() * size, rnd.random() * size
        ix, iy = int(x / cell), int(y / cell)
        if (ix, iy) in grid:
            continue
        ok = True
        for dy in range(-k, k + 1):
            for dx in range(-k, k + 1):
                q = grid.get(((ix + dx) % g, (iy + dy) % g))
                if q is None:
                    continue
                ddx = abs(x - q[0])
                ddy = abs(y - q[1])
                ddx = min(ddx, size - ddx)
                ddy = min(ddy, size - ddy)
                if ddx * ddx + ddy * ddy < r2:
                    ok = False
                    break
            if not ok:
                break
        if ok:
            grid[(ix, iy)] = (x, y)
            pts.append((x, y))
            if len(pts) == n:
                break
    return np.array(pts)


def cv2_tam(strokes, shape, levels, supersample):
    """Draw every level image of the TAM with cv2.line, strokes repeated per level."""
    h, w = shape
    pw = w // levels
    f = supersample
    images = []
    half = 0.5 * strokes["length"]
    x0 = strokes["cx"] - half * np.cos(strokes["theta"])
    y0 = strokes["cy"] + half * np.sin(strokes["theta"])
    x1 = strokes["cx"] + half * np.cos(strokes["theta"])
    y1 = strokes["cy"] - half * np.sin(strokes["theta"])
    shift = 4  # cv2 sub-pixel bits
    s = f * (1 << shift)
    pts = np.round(np.column_stack([x0, y0, x1, y1]) * s).astype(np.int64)
    thick = max(1, round(float(strokes["width"][0]) * f)) if f > 1 else 2
    line_type = cv2.LINE_8 if f > 1 else cv2.LINE_AA
    for k in range(levels - 1):
        canvas = np.full((h * f, pw * f), 255, dtype=np.uint8)
        for a, b, c, d in pts[strokes["level"] >= k]:
            cv2.line(canvas, (int(a), int(b)), (int(c), int(d)), 0, thick, line_type, shift)
        if f > 1:
            canvas = cv2.resize(canvas, (pw, h), interpolation=cv2.INTER_AREA)
        images.append(canvas)
    return images


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


#: CPU seconds of the last :func:`run_table` per contender (this thread's CPU time: every
#: contender is single-threaded, and on a shared machine it is steadier than wall time).
CPU: dict[str, float] = {}


def run_table(title, contenders, repeats):
    times = {name: [] for name, _ in contenders}
    cpu = {name: [] for name, _ in contenders}
    last = {}
    for _ in range(repeats):
        for name, fn in contenders:
            c0 = time.thread_time()
            dt, out = timed(fn)
            cpu[name].append(time.thread_time() - c0)
            times[name].append(dt)
            last[name] = out
    base = statistics.median(times[contenders[0][0]])
    CPU.clear()
    CPU.update({name: statistics.median(t) for name, t in cpu.items()})
    print(f"\n{title}")
    return {name: statistics.median(t) for name, t in times.items()}, base, last


def save_png(path: Path, tex: np.ndarray) -> None:
    rgb = tex[..., :3] * tex[..., 3:4] + (1.0 - tex[..., 3:4])  # over white
    bgr = np.clip(np.round(rgb[..., ::-1] * 255.0), 0, 255).astype(np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), bgr)


def tam_table(args) -> None:
    """Time the TAM art maps (placement + every drawn mip) and print each level's darkness."""
    shape = (TAM_SIDE, TAM_SIDE)
    contenders = [
        ("hatching art maps", lambda: make_art_maps("hatching", shape, levels=TAM_LEVELS, rng=1)),
        ("stipple art maps", lambda: make_art_maps("stipple", shape, levels=TAM_LEVELS, rng=1)),
        (
            "  relaxed (4 per level)",
            lambda: make_art_maps("stipple", shape, levels=TAM_LEVELS, relax_iterations=4, rng=1),
        ),
    ]
    med, base, last = run_table(
        f"TAM art maps {TAM_SIDE}x{TAM_SIDE}, {TAM_LEVELS} levels, full detail; "
        f"median of {args.repeats}",
        contenders,
        args.repeats,
    )
    print(f"{'method':24s} {'time s':>8s} {'ratio':>7s}  mips  darkness per level, mip 0 / last")
    for name, _ in contenders:
        maps = last[name]
        d0 = " ".join(f"{d:.3f}" for d in tam_darkness(maps[0][0]))
        dn = " ".join(f"{d:.3f}" for d in tam_darkness(maps[-1][0]))
        print(f"{name:24s} {med[name]:8.3f} {med[name] / base:7.2f} {len(maps):5d}  {d0} / {dn}")


def save_tam_png(path: Path, maps) -> None:
    """One row per drawn mip level (shown at mip-0 size, nearest), one column per tone level."""
    full = maps[0].shape[2]
    rows = []
    for mip in maps:
        f = full // mip.shape[2]
        levels = [np.repeat(np.repeat(lvl, f, axis=0), f, axis=1) for lvl in mip[0]]
        rows.append(np.concatenate([np.pad(t, ((2, 2), (2, 2), (0, 0))) for t in levels], axis=1))
    save_png(path, np.concatenate(rows, axis=0))


def rougier_density(folder: Path, zoom: int) -> np.ndarray:
    """``gradient.png`` prepared as Rougier's ``stippler.py`` does, at an integer ``zoom``."""
    import scipy.ndimage
    from PIL import Image

    # scipy.misc.imread(flatten=True) is PIL's 'F' conversion (ITU-R 601 luma).
    d = np.asarray(Image.open(folder / "gradient.png").convert("F"), dtype=np.float64)
    d = scipy.ndimage.zoom(d, zoom, order=0)
    d = np.minimum(d, 255)
    lo, hi = d.min(), d.max()
    d = (d - lo) / (hi - lo) if hi - lo > 1e-5 else np.zeros_like(d)
    return (1.0 - d)[::-1, :].copy()


def rejection_points(n: int, density: np.ndarray, seed: int) -> np.ndarray:
    """Rougier's initialisation (rejection sampling on the density), seeded."""
    rng = np.random.default_rng(seed)
    h, w = density.shape
    out = np.zeros((0, 2))
    while len(out) < n:
        x = rng.uniform(0, w, 10 * n)
        y = rng.uniform(0, h, 10 * n)
        keep = rng.uniform(0, 1, 10 * n) < density[y.astype(np.int64), x.astype(np.int64)]
        out = np.concatenate([out, np.column_stack([x, y])[keep]])
    return out[:n]


def lloyd_table(args) -> None:
    folder = args.rougier_dir
    if not (folder / "voronoi.py").exists():
        print(f"\nLloyd vs Rougier 2017: skipped, no voronoi.py in {folder} (--rougier-dir)")
        return
    sys.path.insert(0, str(folder))
    try:
        import voronoi  # Rougier 2017, BSD: numpy + scipy.spatial only
    finally:
        sys.path.remove(str(folder))
    density = rougier_density(folder, args.zoom)
    h, w = density.shape
    n, iters = args.lloyd_points, args.lloyd_iterations
    start = rejection_points(n, density, seed=1)
    density_p = density.cumsum(axis=1)
    density_q = density_p.cumsum(axis=1)

    def ours():
        return lloyd_relax(start, (h, w), weights=density, iterations=iters, wrap=False)

    def rougier():
        pts = start
        for _ in range(iters):
            _, pts = voronoi.centroids(pts, density, density_p, density_q)
        return pts

    times, out = [], None
    half = max(1, args.repeats // 2)
    for _ in range(half):
        dt, out = timed(ours)
        times.append(dt)
    t_rougier, theirs = timed(rougier)
    for _ in range(max(1, args.repeats - half)):
        dt, out = timed(ours)
        times.append(dt)
    t_ours = statistics.median(times)

    def energy(pts):
        return centroidal_energy(pts, (h, w), weights=density, wrap=False)

    e_start = energy(start)
    e_ours = energy(out)
    e_theirs = energy(theirs + [1.5, 0.5])
    e_theirs_raw = energy(theirs)
    print(
        f"\nweighted Lloyd: {n} points, gradient.png at {w}x{h} (zoom {args.zoom}), "
        f"{iters} iterations; tonekit median of {len(times)}, Rougier 1 run"
    )
    head = ("method", "time s", "s/iter", "speed-up", "points", "energy")
    print("{:26s} {:>9s} {:>8s} {:>9s} {:>7s} {:>12s}".format(*head))
    print(f"{'initial points':26s} {'':>9s} {'':>8s} {'':>9s} {n:7d} {e_start:12.6g}")
    print(
        f"{'Rougier 2017 voronoi.py':26s} {t_rougier:9.2f} {t_rougier / iters:8.3f} "
        f"{1.0:9.1f} {len(theirs):7d} {e_theirs:12.6g}"
    )
    print(
        f"{'tonekit lloyd_relax':26s} {t_ours:9.2f} {t_ours / iters:8.3f} "
        f"{t_rougier / t_ours:9.1f} {len(out):7d} {e_ours:12.6g}"
    )
    print(
        f"energy ratio tonekit / Rougier: {e_ours / e_theirs:.4f} "
        f"(Rougier's raw frame, unshifted: {e_theirs_raw:.6g})"
    )


def stipple_table(args) -> None:
    seed = 1
    ours = blue_noise_points((SIZE, SIZE), n=N_POINTS, rng=seed)
    d_hex = hex_spacing(SIZE * SIZE, N_POINTS)
    d_min = normalized_min_distance(ours, (SIZE, SIZE)) * d_hex
    white = np.random.default_rng(seed).random((N_POINTS, 2)) * SIZE
    contenders = [
        ("blue_noise_points", lambda: blue_noise_points((SIZE, SIZE), n=N_POINTS, rng=seed)),
        (
            "  + relax 5",
            lambda: blue_noise_points((SIZE, SIZE), n=N_POINTS, rng=seed, relax_iterations=5),
        ),
        ("dart throwing (py)", lambda: dart_throwing(N_POINTS, SIZE, d_min, seed, args.max_darts)),
        (
            "  at 0.75 hex radius",
            lambda: dart_throwing(N_POINTS, SIZE, 0.75 * d_hex, seed, args.max_darts),
        ),
        ("white + Lloyd 10", lambda: lloyd_relax(white, (SIZE, SIZE), iterations=10)),
        ("white noise", lambda: np.random.default_rng(seed).random((N_POINTS, 2)) * SIZE),
    ]
    med, base, last = run_table(
        f"stipple positions: {N_POINTS} points on {SIZE}x{SIZE}, median of {args.repeats}",
        contenders,
        args.repeats,
    )
    head = ("method", "time s", "ratio", "points", "min-dist", "lowfreq")
    print("{:22s} {:>8s} {:>7s} {:>7s} {:>9s} {:>8s}".format(*head))
    for name, _ in contenders:
        pts = last[name]
        print(
            f"{name:22s} {med[name]:8.3f} {med[name] / base:7.2f} {len(pts):7d} "
            f"{normalized_min_distance(pts, (SIZE, SIZE)):9.3f} "
            f"{low_frequency_power(pts, SIZE, len(pts)):8.3f}"
        )


def tonekit_tam(strokes, shape, levels):
    """Draw the level images of the TAM with tonekit's own rasteriser, from its strokes.

    What ``hatching_levels`` draws, without the placement search: every stroke once, in
    the level it is born at (log transmission), then each level is the sum over it and
    the lighter ones (nesting), as coverage.
    """
    h, w = shape
    pw = w // levels
    p = {"width": float(strokes["width"][0]), "taper": 0.6, "wrap": True}
    logt = np.zeros((levels, h, pw))
    for b in range(levels - 1):
        m = strokes["level"] == b
        if m.any():
            batch = {k: strokes[k][m] for k in ("cx", "cy", "theta", "length")}
            logt[b] = hatching_module._raster(h, pw, batch, p, None)
    return 1.0 - np.exp(hatching_module._level_stack(logt))


def hatching_table(args) -> None:
    seed = 1
    strokes = hatching_strokes(TAM_SHAPE, rng=seed)
    levels = 8
    drawn = int(sum((strokes["level"] >= k).sum() for k in range(levels - 1)))
    contenders = [
        ("hatching", lambda: hatching(TAM_SHAPE, rng=seed)),
        ("hatching_levels", lambda: hatching_levels(TAM_SHAPE, rng=seed)),
        ("tonekit drawing only", lambda: tonekit_tam(strokes, TAM_SHAPE, levels)),
        ("cv2.line AA 1x", lambda: cv2_tam(strokes, TAM_SHAPE, levels, 1)),
        ("cv2.line 4x SSAA", lambda: cv2_tam(strokes, TAM_SHAPE, levels, 4)),
    ]
    med, base, last = run_table(
        f"hatching TAM {TAM_SHAPE[1]}x{TAM_SHAPE[0]}, {levels} levels: {len(strokes['cx'])} "
        f"strokes, {drawn} stroke draws over the level images; median of {args.repeats}",
        contenders,
        args.repeats,
    )
    cv2_wall, cv2_cpu = med["cv2.line AA 1x"], CPU["cv2.line AA 1x"]
    print(
        f"{'method':22s} {'time s':>8s} {'ratio':>7s} {'CPU s':>8s} {'vs cv2.line AA (CPU)':>21s}"
    )
    for name, _ in contenders:
        print(
            f"{name:22s} {med[name]:8.3f} {med[name] / base:7.2f} {CPU[name]:8.3f} "
            f"{CPU[name] / cv2_cpu:20.2f}x"
        )
    r_cpu = CPU["tonekit drawing only"] / cv2_cpu
    r_wall = med["tonekit drawing only"] / cv2_wall
    print(
        f"drawing the TAM's strokes / cv2.line AA drawing the same strokes: {r_cpu:.2f}x CPU, "
        f"{r_wall:.2f}x wall (target <= 1.5x: {'met' if r_cpu <= 1.5 else 'MISSED'}); "
        f"with the placement search (hatching_levels): "
        f"{CPU['hatching_levels'] / cv2_cpu:.2f}x CPU"
    )
    same = np.array_equal(last["tonekit drawing only"].astype(np.float32), last["hatching_levels"])
    print(f"tonekit drawing only gives hatching_levels' images: {same}")


def pictures(args) -> None:
    seed = 1
    ours = blue_noise_points((SIZE, SIZE), n=N_POINTS, rng=seed)
    out = args.png_dir
    save_png(out / "hatching_none.png", hatching(TAM_SHAPE, detail_mode="none", rng=seed))
    save_png(out / "hatching_transparent.png", hatching(TAM_SHAPE, rng=seed))
    save_png(out / "hatching_thin.png", hatching(TAM_SHAPE, detail_mode="thin", rng=seed))
    save_png(out / "stipple_none.png", stipple(TAM_SHAPE, detail_mode="none", rng=seed))
    save_png(out / "stipple_transparent.png", stipple(TAM_SHAPE, rng=seed))
    save_png(
        out / "stipple_relaxed.png",
        stipple(TAM_SHAPE, detail_mode="none", relax_iterations=5, rng=seed),
    )
    for name in ("hatching", "stipple"):
        maps = make_art_maps(name, (TAM_SIDE, TAM_SIDE), levels=TAM_LEVELS, rng=seed)
        save_tam_png(out / f"{name}_tam.png", maps)
    pts_img = np.full((SIZE, SIZE), 255, dtype=np.uint8)
    for x, y in ours:
        cv2.circle(pts_img, (int(x * 4), int(y * 4)), 4, 0, -1, cv2.LINE_AA, 2)
    cv2.imwrite(str(out / "blue_noise_points.png"), pts_img)
    print(f"\nPNGs written to {out}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--max-darts", type=int, default=400_000)
    ap.add_argument("--png-dir", type=Path, default=ROOT / "out" / "hatching")
    ap.add_argument("--rougier-dir", type=Path, default=ROUGIER_DIR)
    ap.add_argument("--zoom", type=int, default=2, help="density zoom (2: 2048x512)")
    ap.add_argument("--lloyd-points", type=int, default=10_000)
    ap.add_argument("--lloyd-iterations", type=int, default=50)
    ap.add_argument(
        "--only", default=",".join(SECTIONS), help=f"comma-separated subset of {SECTIONS}"
    )
    args = ap.parse_args(argv)
    only = {x.strip() for x in args.only.split(",") if x.strip()}
    if not only <= set(SECTIONS):
        ap.error(f"--only: unknown section(s) {sorted(only - set(SECTIONS))}; valid: {SECTIONS}")
    print(
        f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared with "
        "other work: compare the ratios measured in one run, not absolute times)"
    )
    if "stipple" in only:
        stipple_table(args)
    if "hatching" in only:
        hatching_table(args)
    if "tam" in only:
        tam_table(args)
    if "lloyd" in only:
        lloyd_table(args)
    if "pictures" in only:
        pictures(args)


if __name__ == "__main__":
    main()
