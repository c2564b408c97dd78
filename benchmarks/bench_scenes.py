"""Scenes: the cost of cast shadows, and the cost per object as a scene grows.

Run: ``.venv/bin/python benchmarks/bench_scenes.py [--size 512] [--repeats 15] [--single-thread]``

``--single-thread`` sets ``LP_NUM_THREADS=0`` (llvmpipe rasterises in the calling thread):
the process's CPU time is then the work a frame takes, the steadiest ratio on a machine
other jobs share (wall times there swing by 30 % between runs).

1. **Shadows**: a two-object scene (Spot on a ground, ``classic_toon``) at SIZE x SIZE,
   one directional light with and without ``shadows`` (the automatic map, twice the frame:
   1024 at 512, and 2048; and the ground declared as casting nothing, as a scene's ground
   would be: the map then covers Spot alone),
   rendered interleaved (round-robin over the repeats) in one process; the ratio of the
   medians against no shadows (issue 17's target: <= 1.3 on llvmpipe). A frame is
   ``Renderer.draw_scene(..., finish=True)``: every GPU pass, no read-back; also reported
   with the read-back of a frame's colour (``render_scene(aovs=False)``).
   1b. The same for the gallery's scene as shipped (``gallery/scenes/worlds/spot_bunny.toml``:
   Spot, the bunny and a ground, three looks), its light's shadows on and off.
2. **Objects**: 1, 10 and 100 copies of Spot on a grid, framed by one camera, sharing one
   look and tone texture (one batch) or each with its own tone texture (one batch each),
   interleaved; milliseconds per frame and per added object, and the ratio to one object.
   Then the same with a 12-triangle box: what a draw costs apart from its triangles.

Timings are medians of a shared, noisy machine: compare the ratios measured in the same
run, never absolute times across runs.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tonekit.renderer import (  # noqa: E402
    Camera,
    Drawable,
    FrameSettings,
    Light,
    Renderer,
    load_model,
    model_bounds,
)

from tonekit.presets import load_preset  # noqa: E402


def _moved(meshes, offset, scale=1.0):
    from tonekit.renderer import Mesh

    return [
        Mesh(
            positions=m.positions * scale + np.float32(offset),
            normals=m.normals,
            indices=m.indices,
            uvs=m.uvs,
            texture=m.texture,
            name=f"{m.name}@{offset}",
        )
        for m in meshes
    ]


def _ground(half: float, y: float):
    from tonekit.renderer import Mesh

    pos = np.array([[-half, y, -half], [half, y, -half], [half, y, half], [-half, y, half]])
    return Mesh(
        positions=pos,
        normals=[[0, 1, 0]] * 4,
        indices=[[0, 2, 1], [0, 3, 2]],
        uvs=[[0, 0], [1, 0], [1, 1], [0, 1]],
        name="ground",
    )


def _median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def _interleaved(cases: dict, repeats: int, *, cpu: bool = False) -> dict[str, float]:
    """Median ms of each case, measured round-robin (one of each per round). ``cpu``: the
    process's CPU time (every llvmpipe thread's) instead of the wall clock: the work a frame
    takes, less sensitive to the other users of a shared machine."""
    clock = time.process_time if cpu else time.perf_counter
    for fn in cases.values():  # warm-up: programs, uploads
        fn()
        fn()
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(repeats):
        for name, fn in cases.items():
            t0 = clock()
            fn()
            times[name].append(clock() - t0)
    return {k: statistics.median(v) * 1e3 for k, v in times.items()}


def shadows(r: Renderer, size: int, repeats: int) -> None:
    preset = load_preset("classic_toon")
    tone = preset.make_texture()
    look = preset.look()
    spot = load_model("builtin:spot")
    b = model_bounds(spot)
    ground = _ground(2.0 * float(np.ptp(b[:, 0])), float(b[0, 1]))
    drawables = [
        Drawable(tuple(spot), tone, look, object=0, name="spot"),
        Drawable((ground,), tone, look, object=1, name="ground"),
    ]
    # the same, the ground declared as casting nothing (casts_shadows = false in a scene)
    receiving = [
        drawables[0],
        Drawable((ground,), tone, look, object=1, name="ground", casts_shadows=False),
    ]
    camera = Camera.frame(model_bounds([*spot, ground]), direction=(0.6, 0.7, 1.0))
    direction = (-0.6, 1.0, 0.4)
    plain = [Light.directional(direction)]
    lit = [Light.directional(direction, shadows=True)]
    frames = {n: FrameSettings(shadow_map_size=n) for n in (None, 2048)}

    def frame(lights, settings=frames[None], read=False, ds=drawables):
        kw = dict(camera=camera, lights=lights, aovs=False, frame=settings)
        if read:
            return lambda: r.render_scene(ds, **kw)
        return lambda: r.draw_scene(ds, finish=True, **kw)

    cases = {
        "no shadows": frame(plain),
        "shadows (auto map)": frame(lit),
        "shadows (2048 map)": frame(lit, frames[2048]),
        "shadows (auto map), ground casts nothing": frame(lit, ds=receiving),
        "no shadows + read-back": frame(plain, read=True),
        "shadows (auto map) + read-back": frame(lit, read=True),
    }
    wall = _interleaved(cases, repeats)
    cpu = _interleaved(cases, repeats, cpu=True)
    print(f"\n## 1. Cast shadows: Spot on a ground, {size}x{size}, classic_toon, MSAA 4")
    print("| frame | wall ms | ratio | CPU ms (all threads) | ratio |")
    print("|---|---|---|---|---|")
    for base, names in (
        (
            "no shadows",
            (
                "no shadows",
                "shadows (auto map)",
                "shadows (2048 map)",
                "shadows (auto map), ground casts nothing",
            ),
        ),
        ("no shadows + read-back", ("no shadows + read-back", "shadows (auto map) + read-back")),
    ):
        for name in names:
            print(
                f"| {name} | {wall[name]:.1f} | {wall[name] / wall[base]:.2f} | "
                f"{cpu[name]:.1f} | {cpu[name] / cpu[base]:.2f} |"
            )
    print("target: <= 1.3 (issue 17, llvmpipe)")


def shipped_scene(r: Renderer, repeats: int) -> None:
    """The gallery's scene (Spot, the bunny and a ground, three looks, one light) with and
    without its light's shadows: a scene's frame as shipped, at the renderer's size."""
    from tonekit.scenes import load_scene_file

    path = Path(__file__).resolve().parents[1] / "gallery/scenes/worlds/spot_bunny.toml"
    size = list(r.size)
    lit = load_scene_file(path).override({"render.size": size}).load()
    plain = load_scene_file(path).override({"render.size": size, "lights.0.shadows": False})
    plain = plain.load()

    def frame(loaded):
        kw = dict(camera=loaded.camera, lights=loaded.lights(0), frame=loaded.frame)
        return lambda: r.draw_scene(list(loaded.drawables), aovs=False, finish=True, **kw)

    cases = {"no shadows": frame(plain), "shadows": frame(lit)}
    wall = _interleaved(cases, repeats)
    cpu = _interleaved(cases, repeats, cpu=True)
    print(f"\n## 1b. The shipped scene {path.name} ({size[0]}x{size[1]}, three looks, MSAA 4)")
    print("| frame | wall ms | ratio | CPU ms (all threads) | ratio |")
    print("|---|---|---|---|---|")
    for name in cases:
        print(
            f"| {name} | {wall[name]:.1f} | {wall[name] / wall['no shadows']:.2f} | "
            f"{cpu[name]:.1f} | {cpu[name] / cpu['no shadows']:.2f} |"
        )


def _box():
    from tonekit.renderer import Mesh

    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], np.float64)
    faces = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ]
    normals = corners - 0.5
    return [
        Mesh(
            positions=corners,
            normals=normals / np.linalg.norm(normals, axis=1)[:, None],
            indices=faces,
            uvs=np.zeros((8, 2)),
            name="box",
        )
    ]


def objects(r: Renderer, repeats: int, model: str = "builtin:spot") -> None:
    preset = load_preset("classic_toon")
    look = preset.look()
    tone = preset.make_texture()
    spot = load_model(model) if model != "box" else _box()
    b = model_bounds(spot)
    step = 1.3 * float(np.ptp(b[:, [0, 2]], axis=0).max())
    grid = [(i, j) for i in range(10) for j in range(10)]
    copies = [_moved(spot, (i * step, 0.0, j * step)) for i, j in grid]
    every = model_bounds([m for c in copies for m in c])
    camera = Camera.frame(every, direction=(0.5, 0.8, 1.0))
    lights = [Light.directional((-0.6, 1.0, 0.4))]

    def scene(n: int, shared: bool) -> list[Drawable]:
        return [
            Drawable(
                tuple(copies[k]), tone if shared else tone.copy(), look, object=k, name=f"spot{k}"
            )
            for k in range(n)
        ]

    cases = {}
    for n in (1, 10, 100):
        for shared in (True, False):
            ds = scene(n, shared)
            cases[(n, shared)] = lambda ds=ds: r.draw_scene(
                ds, camera=camera, lights=lights, aovs=False, finish=True
            )
    got = _interleaved(cases, repeats)
    tris = sum(len(m.indices) for m in spot)
    print(f"\n## 2. Cost per object: copies of {model} ({tris} triangles each), one camera")
    print(
        "| objects | one batch (shared look): ms | per added object | ratio to 1 "
        "| one batch each: ms | per added object | ratio to 1 |"
    )
    print("|---|---|---|---|---|---|---|")
    for n in (1, 10, 100):
        row = [str(n)]
        for shared in (True, False):
            t, t1 = got[(n, shared)], got[(1, shared)]
            per = "" if n == 1 else f"{(t - t1) / (n - 1):.2f}"
            row += [f"{t:.1f}", per, f"{t / t1:.1f}"]
        print("| " + " | ".join(row) + " |")
    print(
        "(one batch: one program setup and one set of uniforms for every copy; each its own "
        "batch: a program and uniform setup per object)"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument(
        "--single-thread",
        action="store_true",
        help="llvmpipe in the calling thread (LP_NUM_THREADS=0): CPU time = a frame's work",
    )
    args = ap.parse_args(argv)
    if args.single_thread:
        import os

        os.environ["LP_NUM_THREADS"] = "0"  # read when the GL context is made
    with Renderer(size=(args.size, args.size)) as r:
        print(
            f"renderer: {r.gl_info.get('GL_RENDERER')}"
            f"{' in one thread' if args.single_thread else ''}  (timings on a shared machine: "
            "read the ratios)"
        )
        shadows(r, args.size, args.repeats)
        shipped_scene(r, args.repeats)
        objects(r, max(5, args.repeats // 2))
        objects(r, max(5, args.repeats // 2), model="box")  # the draws' own cost


if __name__ == "__main__":
    main()
