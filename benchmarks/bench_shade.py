"""``tonekit shade`` on a 1920x1080 shot: the shading pass against the I/O floor, 1 and 2 workers.

Run: ``.venv/bin/python benchmarks/bench_shade.py [--size 1920x1080] [--frames 48]
[--repeats 5]`` (needs ``tonekit[cluster]`` for the 2-worker row).

1. Writes a shot of passes once with tonekit's own renderer (Spot seen by an orbiting
   camera, ``render --aov`` EXRs with their camera) into a temporary folder.
2. **Per frame**: the shading pass alone (:meth:`tonekit.renderer.Renderer.shade` on passes in
   memory, readback included) against the I/O floor of one frame (read the EXR, write
   the PNG, nothing shaded), interleaved over ``--repeats`` rounds, medians.
3. **End to end**: frames/s of the whole sequence through ``tonekit.shading.run_jobs``
   (read, shade, write) with 1 worker (in process, OpenImageIO and llvmpipe on every
   core) and 2 workers (a dask LocalCluster of ``tonekit.shading.local_cluster``: each
   worker process with its share of the threads; started before the clock and every
   worker warmed up with a frame of its own, as a render farm would be), against the
   I/O floor run over the same frames. The configurations alternate for ``--rounds``
   rounds (medians), and each reports its **core use**: CPU seconds (user + system) of
   this process and all its children (the workers) per wall second, from ``psutil``.

Targets (2-core machine): shading <= 25 % of the I/O floor's time per frame (issue 9);
2 workers >= 1.5x the frames/s of 1 (issue 19; issue 9 had asked 1.7x).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tonekit.renderer import Camera, Look, Renderer, load_model, model_bounds  # noqa: E402

from tonekit import io  # noqa: E402
from tonekit.passes import camera_to_attributes, read_passes, to_gbuffer  # noqa: E402
from tonekit.presets import load_preset  # noqa: E402
from tonekit.shading import ShadeError, ShadeJob, local_cluster, run_jobs, shade_frame  # noqa: E402


def write_shot(folder: Path, size, frames: int) -> list[Path]:
    model = load_model("builtin:spot")
    bounds = model_bounds(model).astype(np.float64)
    centre = bounds.mean(axis=0)
    radius = float(np.linalg.norm(bounds[1] - bounds[0])) / 2
    paths = []
    with Renderer(size=size) as r:
        for k in range(frames):
            a = 2 * math.pi * k / frames
            eye = centre + 2.6 * radius * np.array([math.sin(a), 0.35, math.cos(a)])
            cam = Camera(
                eye=tuple(eye), target=tuple(centre), near=0.1 * radius, far=6 * radius, fov=40.0
            )
            f = r.render(model, np.ones((4, 8, 4), np.float32), camera=cam, look=Look(samples=1))
            path = folder / f"p.{k + 1:04d}.exr"
            io.write_channels(
                path, f.aov_channels(), attributes=camera_to_attributes(cam, size, bounds)
            )
            paths.append(path)
    return paths


def io_floor(passes: Path, out: Path) -> None:
    """What any compositing step costs: read the passes, write an 8-bit PNG."""
    p = read_passes(passes)
    img = np.zeros((*p.arrays["normal"].shape[:2], 4), np.float32)
    img[..., :3] = np.abs(p.arrays["normal"])
    img[..., 3] = p.arrays["coverage"]
    io.write_image(out, img)


def cpu_seconds() -> float:
    """User + system CPU seconds of this process and every child (the dask workers)."""
    import psutil

    me = psutil.Process()
    total = 0.0
    for p in [me, *me.children(recursive=True)]:
        try:
            t = p.cpu_times()
        except psutil.Error:  # a child that just exited
            continue
        total += t.user + t.system
    return total


def measured(fn) -> tuple[float, float]:
    """(wall seconds, cores busy) of ``fn()``: CPU seconds of the process tree per wall second."""
    c0, t0 = cpu_seconds(), time.perf_counter()
    fn()
    wall = time.perf_counter() - t0
    return wall, (cpu_seconds() - c0) / wall


def warm_workers(client, jobs, preset) -> None:
    """One frame on every worker (its EGL context, programs and textures), not on the clock."""
    workers = list(client.scheduler_info()["workers"])
    tone = preset.make_texture()
    futures = [
        client.submit(
            shade_frame, jobs[i % len(jobs)], preset, tone, pure=False, workers=[addr],
            allow_other_workers=False,
        )
        for i, addr in enumerate(workers)
    ]  # fmt: skip
    client.gather(futures)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=2, help="alternating end-to-end rounds")
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    preset = load_preset("xtoon_lod")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        shot = tmp / "shot"
        shot.mkdir()
        t0 = time.perf_counter()
        paths = write_shot(shot, (w, h), args.frames)
        print(f"wrote {len(paths)} frames of {w}x{h} passes in {time.perf_counter() - t0:.1f} s")

        # ---- per frame: shading pass vs I/O floor, interleaved
        passes = read_passes(paths[0])
        gbuffer = to_gbuffer(passes, passes.camera)
        tone = preset.make_texture()
        look = preset.look()
        lights = preset.lights(0, camera=passes.camera, bounds=passes.bounds)
        shade_t, floor_t = [], []
        with Renderer(size=(w, h)) as r:

            def shade_once():
                r.shade(gbuffer, tone, camera=passes.camera, lights=lights, look=look,
                        bounds=passes.bounds, aovs=False)  # fmt: skip

            shade_once()  # warm-up: compile, upload
            for k in range(args.repeats):
                for which in (0, 1) if k % 2 == 0 else (1, 0):  # alternate the order
                    t = time.perf_counter()
                    if which == 0:
                        shade_once()
                        shade_t.append(time.perf_counter() - t)
                    else:
                        io_floor(paths[k % len(paths)], tmp / "floor.png")
                        floor_t.append(time.perf_counter() - t)
        s, f = statistics.median(shade_t), statistics.median(floor_t)

        # ---- end to end
        out = tmp / "out"
        out.mkdir()
        jobs = [
            ShadeJob(passes=str(p), output=str(out / f"f.{i + 1:04d}.png"), index=i)
            for i, p in enumerate(paths)
        ]
        runs = {"floor": [], "one": [], "two": []}

        def floor_run():
            for p in paths:
                io_floor(p, tmp / "floor.png")

        run_jobs(jobs[:1], preset, workers=1, quiet=True)  # warm this process's renderer
        try:
            from dask.distributed import Client

            cluster_cm = local_cluster(2)
        except (ImportError, ShadeError):
            cluster_cm = None
            print("dask.distributed missing: pip install 'tonekit[cluster]' for the 2-worker row")
        with contextlib.ExitStack() as stack:
            client = None
            if cluster_cm is not None:
                cluster = stack.enter_context(cluster_cm)
                client = stack.enter_context(Client(cluster))
                warm_workers(client, jobs, preset)
            for _ in range(args.rounds):
                runs["floor"].append(measured(floor_run))
                runs["one"].append(measured(lambda: run_jobs(jobs, preset, quiet=True)))
                if client is not None:
                    runs["two"].append(
                        measured(
                            lambda: run_jobs(
                                jobs, preset, scheduler=cluster.scheduler_address, quiet=True
                            )
                        )
                    )
            if client is not None:
                client.close()
        n = len(paths)
        fps = {k: n / statistics.median(wall for wall, _ in v) for k, v in runs.items() if v}
        cores = {k: statistics.median(c for _, c in v) for k, v in runs.items() if v}
        floor_fps, one_fps = fps["floor"], fps["one"]
        two_fps = fps.get("two", float("nan"))

    print(
        f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared with "
        "other work: compare the ratios measured in one run, not absolute times)"
    )
    print()
    print(f"| {w}x{h}, {args.frames} frames | time | notes |")
    print("|---|---|---|")
    print(
        f"| shading pass, per frame | {s * 1e3:.1f} ms | {s / f:.0%} of the I/O floor "
        "(target <= 25 %) |"
    )
    print(f"| I/O floor, per frame (read EXR, write PNG) | {f * 1e3:.1f} ms | |")
    cpu = {k: cores[k] / fps[k] for k in fps}  # CPU seconds per frame, all processes
    print(
        f"| I/O floor, sequence | {floor_fps:.2f} frames/s | {cores['floor']:.2f} cores busy, "
        f"{cpu['floor']:.2f} CPU s a frame |"
    )
    print(
        f"| shade, 1 worker | {one_fps:.2f} frames/s | {one_fps / floor_fps:.0%} of the floor, "
        f"{cores['one']:.2f} cores busy, {cpu['one']:.2f} CPU s a frame |"
    )
    print(
        f"| shade, 2 workers (LocalCluster) | {two_fps:.2f} frames/s | "
        f"{two_fps / one_fps:.2f}x 1 worker (target >= 1.5x), "
        f"{cores.get('two', float('nan')):.2f} cores busy, "
        f"{cpu.get('two', float('nan')):.2f} CPU s a frame |"
    )
    print(
        f"({args.rounds} alternating rounds, medians; {os.cpu_count()} CPUs; core use = CPU "
        "seconds of this process and its children per wall second)"
    )


if __name__ == "__main__":
    main()
