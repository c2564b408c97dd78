"""Read-back and MSAA resolve: what a frame costs around its GL work (issue 19).

Run: ``.venv/bin/python benchmarks/bench_readback.py [--sizes 512 2048] [--repeats 9]``

Read-back: a ``Renderer.render`` with AOVs against one without, interleaved in one process
(round-robin over the repeats, median); target at 2048 x 2048: at most 1.4 times. For
reference, the same frame read back the way the renderer did before the render plan (four
RGBA float32 ``Framebuffer.read`` calls, each flipped by a copy, then seven strided
channel copies) is timed in the same rounds.

Resolve: how many MSAA resolves a frame makes for each alpha mode (the plan resolves a
multisampled target once per frame, only when a later pass samples it; ``samples=1``
renders straight into the sampled texture), and the resolve's share of a colour render,
timed with ``glFinish`` on both sides of each resolve (without it, cProfile charges the
pending rasterisation to the resolve: the first call that waits for the GPU).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tonekit.renderer import Look, Renderer, load_model  # noqa: E402


def tone_texture() -> np.ndarray:
    h, w = 32, 128
    x = np.linspace(0, 1, w, dtype=np.float32)[None, :]
    tex = np.empty((h, w, 4), np.float32)
    tex[..., :3] = np.floor(x * 3.999)[..., None] / 3
    tex[..., 3] = 1.0
    return tex


def old_readback(r: Renderer, plan) -> dict:
    """The read-back before the plan: read() + flip copy per attachment, channel copies."""
    w, h = r.size

    def read(name):
        target = plan.targets[name]
        fbo = r._framebuffer(plan, (name,), None)
        raw = fbo.read(components=4 if target.components == 4 else target.components, dtype="f4")
        return np.frombuffer(raw, dtype=np.float32).reshape(h, w, target.components)[::-1].copy()

    color = read("output")
    a, b, c = (read(n) for n in ("aov_a", "aov_b", "aov_c"))
    return {
        "color": color,
        "alpha": a[..., 2].copy(),
        "x": a[..., 0].copy(),
        "D": a[..., 1].copy(),
        "depth": b[..., 3].copy(),
        "normal": b[..., :3].copy(),
        "coverage": a[..., 3].copy(),
        "uv": c[..., :2].copy(),
    }


def bench_readback(size: int, repeats: int, model, tone) -> dict[str, float]:
    look = Look(detail_source="depth")
    with Renderer(size=(size, size)) as r:

        def old():
            info = r.draw(model, tone, look=look, aovs=True)
            with r.ctx:
                old_readback(r, info["plan"])

        runs = {
            "render, AOVs": lambda: r.render(model, tone, look=look, aovs=True),
            "render, no AOVs": lambda: r.render(model, tone, look=look, aovs=False),
            "render, AOVs, old read-back": old,
            # the GL work alone (glFinish, no read-back): the AOV pass's own cost
            "draw, AOVs": lambda: r.draw(model, tone, look=look, aovs=True, finish=True),
            "draw, no AOVs": lambda: r.draw(model, tone, look=look, aovs=False, finish=True),
        }
        for fn in runs.values():
            fn()
        times: dict[str, list[float]] = {k: [] for k in runs}
        order = list(runs.items())
        for k in range(repeats):
            for name, fn in order[k % len(order) :] + order[: k % len(order)]:
                t0 = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


def bench_resolve(size: int, repeats: int, model, tone) -> list[tuple]:
    rows = []
    with Renderer(size=(size, size)) as r:
        ctx = r.ctx
        blit = ctx.copy_framebuffer
        spent: list[float] = []

        def timed_blit(dst, src):
            ctx.finish()  # the pending rasterisation is not the resolve's
            t0 = time.perf_counter()
            blit(dst, src)
            ctx.finish()
            spent.append(time.perf_counter() - t0)

        ctx.copy_framebuffer = timed_blit
        try:
            for alpha in ("opaque", "front", "layered"):
                for samples in (4, 1):
                    look = Look(alpha=alpha, samples=samples)
                    for _ in range(2):
                        r.draw(model, tone, look=look, aovs=False, finish=True)
                    frames, blits, counts = [], [], []
                    for _ in range(repeats):
                        spent.clear()
                        t0 = time.perf_counter()
                        r.draw(model, tone, look=look, aovs=False, finish=True)
                        frames.append(time.perf_counter() - t0)
                        blits.append(sum(spent))
                        counts.append(len(spent))
                    rows.append(
                        (
                            alpha,
                            samples,
                            max(counts),
                            statistics.median(blits),
                            statistics.median(frames),
                        )
                    )
        finally:
            del ctx.copy_framebuffer
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[512, 2048])
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--model", default="builtin:spot")
    args = ap.parse_args(argv)
    model = load_model(args.model)
    tone = tone_texture()
    print(f"model {args.model}; medians of {args.repeats} interleaved repeats; shared machine")
    for size in args.sizes:
        med = bench_readback(size, args.repeats, model, tone)
        with_, without = med["render, AOVs"], med["render, no AOVs"]
        old = med["render, AOVs, old read-back"]
        print(f"== read-back {size}x{size}")
        for name, t in med.items():
            print(f"  {name:32s} {1e3 * t:8.1f} ms")
        aov_pass = med["draw, AOVs"] - med["draw, no AOVs"]
        readback = with_ - med["draw, AOVs"]
        print(f"  AOVs / no AOVs: {with_ / without:.2f} (target <= 1.4)")
        print(f"  old read-back / no AOVs: {old / without:.2f}; new / old: {with_ / old:.2f}")
        print(f"  of the AOVs' extra: the AOV pass's GL work {1e3 * aov_pass:.1f} ms, "
              f"the read-back of the colour and 3 AOV targets {1e3 * readback:.1f} ms")  # fmt: skip
    size = args.sizes[0]
    print(f"== resolve {size}x{size} (colour render, no AOVs; resolve timed between glFinish)")
    print(f"  {'alpha':8s} {'samples':>7s} {'resolves':>8s} {'resolve ms':>10s} "
          f"{'frame ms':>9s} {'share':>6s}")  # fmt: skip
    for alpha, samples, n, blit, frame in bench_resolve(size, args.repeats, model, tone):
        print(f"  {alpha:8s} {samples:7d} {n:8d} {1e3 * blit:10.2f} {1e3 * frame:9.2f} "
              f"{blit / frame:6.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
