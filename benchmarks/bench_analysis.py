"""Speed of ``frame_report`` on a 1024 x 1024 frame with every AOV.

Run: ``.venv/bin/python benchmarks/bench_analysis.py [--size 1024] [--repeats 7]``

The frame is synthetic but render-like: a lit sphere over a background,
four toon bands, fine hatching-like noise fading with depth, alpha from
depth, and the renderer's AOVs (x, D, depth, alpha, coverage, normal, uv).

Printed: the median time of ``frame_report`` and, as the baseline measured
in the same process (interleaved repeats), the naive route: calling the
public metric functions one by one on the colour image (each converts to
luma itself; correlations on every pixel). Then the median time of
each stage of the report, to show which metrics dominate.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from tonekit import analysis as an
from tonekit.analysis import report as rp


def synthetic_frame(size: int, rng=0):
    """A sphere render with AOVs, (H, W, 4) colour and a dict of AOVs."""
    rng = np.random.default_rng(rng)
    h = w = size
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    u = (xx + 0.5) / w * 2 - 1
    v = 1 - (yy + 0.5) / h * 2
    r2 = u * u + v * v
    cover = r2 < 0.8**2
    nz = np.sqrt(np.clip(1 - r2 / 0.8**2, 0, 1))
    normal = np.stack([u / 0.8, v / 0.8, nz], -1) * cover[..., None]
    light = np.array([0.5, 0.5, 0.707], np.float32)
    x = np.clip(normal @ light, 0, 1) * cover
    depth = (3.0 - nz * 0.8) * cover
    d_aov = np.clip(1 - np.log(np.maximum(depth, 2.2) / 2.2) / np.log(3.0 / 2.2), 0, 1) * cover
    bands = np.floor(x * 4).clip(0, 3) / 3
    noise = rng.random((h, w)).astype(np.float32)
    tone = np.clip(0.15 + 0.8 * bands + 0.15 * (noise - 0.5) * d_aov, 0, 1)
    alpha = np.where(cover, 0.3 + 0.7 * d_aov, 0.0).astype(np.float32)
    rgb = np.where(cover[..., None], tone[..., None] * np.array([1.0, 0.8, 0.6]), 1.0)
    color = np.concatenate([rgb, np.where(cover, alpha, 1.0)[..., None]], -1).astype(np.float32)
    aovs = {
        "x": x.astype(np.float32),
        "D": d_aov.astype(np.float32),
        "depth": depth.astype(np.float32),
        "alpha": alpha,
        "coverage": cover.astype(np.float32),
        "normal": normal.astype(np.float32),
        "uv": np.stack([(u + 1) / 2, (v + 1) / 2], -1).astype(np.float32),
    }
    return color, aovs


def naive_report(color, aovs):
    """The same numbers through the public functions, one call each (the baseline)."""
    m = aovs["coverage"] > 0.5
    out = {}
    out.update(an.luminance_stats(color, mask=m))
    out["tone_levels"] = an.tone_levels(color, mask=m)
    out["local_contrast"] = an.local_contrast(color, mask=m)
    out["edge_density"] = an.edge_density(color, mask=m)
    out["laplacian_var"] = an.laplacian_variance(color, mask=m)
    out["dog_energy"] = an.dog_energy(color, mask=m)
    out.update(an.stroke_orientation(color, mask=m))
    out.update(an.dot_stats(color, mask=m))
    out["alpha_mean"] = an.mean_alpha(aovs["alpha"], mask=m)
    out["mean_chroma"] = an.mean_chroma(color, mask=m)
    lum = an.luma(color)
    for k in ("depth", "D", "x"):
        out[f"rho_luma_{k}"] = an.spearman(lum, aovs[k], mask=m, max_samples=None)
        out[f"rho_alpha_{k}"] = an.spearman(aovs["alpha"], aovs[k], mask=m, max_samples=None)
    return out


def _time(fn, *args, **kwargs):
    t = time.perf_counter()
    fn(*args, **kwargs)
    return time.perf_counter() - t


#: Functions frame_report calls, timed in place (wrapped in the report module's namespace).
#: The second lane's tasks and the main lane's chain (``_main_lane``: DoG + structure tensor).
STAGES = (
    "_check_aovs",
    "_frame_mask",
    "_crop_box",
    "luma",
    "sample_indices",
    "masked_count_at",
    "_mask_denominators",
    "_scan_all",
    "_edge_metrics",
    "_dot_metrics",
    "_tone_metrics",
    "_local_contrast_at",
    "_colour_metrics",
    "_sample_ranks",
    "_driver_ranks",
    "_main_lane",
)


def stage_times(color, aovs, repeats):
    """Median ms per stage of frame_report, by wrapping each stage function with a timer.

    Run with ``parallel=False``: each stage's own cost, one after the other
    (with the second lane the stages overlap and their times do not add up).
    """
    times = {name: [] for name in STAGES}
    originals = {name: getattr(rp, name) for name in STAGES}

    def timed(name, fn):
        def run(*args, **kwargs):
            t = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                acc[name] += time.perf_counter() - t

        return run

    try:
        for name, fn in originals.items():
            setattr(rp, name, timed(name, fn))
        totals = []
        for _ in range(repeats):
            acc = dict.fromkeys(STAGES, 0.0)
            totals.append(_time(an.frame_report, color, aovs, parallel=False))
            for name in STAGES:
                times[name].append(acc[name])
    finally:
        for name, fn in originals.items():
            setattr(rp, name, fn)
    return {k: statistics.median(v) for k, v in times.items()}, statistics.median(totals)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    color, aovs = synthetic_frame(args.size)
    an.frame_report(color, aovs)  # warm caches and imports
    naive_report(color, aovs)
    fast, serial, slow = [], [], []
    for _ in range(args.repeats):  # interleaved, so drift hits all alike
        fast.append(_time(an.frame_report, color, aovs))
        serial.append(_time(an.frame_report, color, aovs, parallel=False))
        slow.append(_time(naive_report, color, aovs))
    tf, t1, ts = (statistics.median(v) for v in (fast, serial, slow))
    print(f"frame {args.size}x{args.size} RGBA + 7 AOVs, {args.repeats} interleaved repeats")
    print(f"frame_report            {tf * 1e3:8.1f} ms  (median; best {min(fast) * 1e3:.1f} ms)")
    print(f"  parallel=False        {t1 * 1e3:8.1f} ms  (median; best {min(serial) * 1e3:.1f} ms)")
    print(f"naive public calls      {ts * 1e3:8.1f} ms  (baseline)  ratio {ts / tf:5.2f}x")
    print(
        f"issue 19 target: frame_report at {args.size}x{args.size} in 25 ms: "
        f"{'met' if tf <= 0.025 else 'MISSED'} ({tf * 1e3:.1f} ms; {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.1f})"
    )
    med, total = stage_times(color, aovs, args.repeats)
    print(f"stages, parallel=False (median ms; total {total * 1e3:.1f} ms with timers):")
    for name, t in sorted(med.items(), key=lambda kv: -kv[1]):
        print(f"  {name:20s} {t * 1e3:7.1f} ms  {100 * t / total:5.1f} %")
    rest = total - sum(med.values())
    print(f"  {'(rest of report)':20s} {rest * 1e3:7.1f} ms  {100 * rest / total:5.1f} %")
    r = an.frame_report(color, aovs)
    print(
        "sample values:",
        {k: round(r[k], 3) for k in ("tone_levels", "rho_alpha_depth", "rho_luma_x", "rho_hf_D")},
    )


if __name__ == "__main__":
    main()
