"""Table 1 of X^2-Toon on this machine: FPS of each method against base X-Toon.

Run: ``.venv/bin/python benchmarks/bench_render.py [--size 512] [--repeats 31]
[--model builtin:spot]``

Timing: one frame = ``Renderer.draw(..., aovs=False, finish=True)``: every GPU pass of a
colour render (MSAA colour pass, resolve, composite) plus the Python-side uniform setup,
ended by ``glFinish``; readback excluded (its cost is reported once, separately). All
methods run interleaved in one process (round-robin over the repeats) after a warm-up that
compiles every program; the median is reported and % difference is against base X-Toon
(lambert + depth) measured in the same rounds.

The "plain Lambert" floor is one pass of a minimal n.l shader into the same MSAA target
plus the resolve, without the composite pass: the cost of the geometry and the target.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import moderngl  # noqa: E402
from tonekit.renderer import (  # noqa: E402
    Camera,
    Light,
    Look,
    Renderer,
    TonalArtMap,
    load_model,
    model_bounds,
)

from tonekit import generators  # noqa: E402

LAMBERT_VS = """#version 330 core
uniform mat4 u_view_proj;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_normal;
void main() { gl_Position = u_view_proj * vec4(in_position, 1.0); v_normal = in_normal; }
"""
LAMBERT_FS = """#version 330 core
uniform vec3 u_light;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
void main() { o_color = vec4(vec3(max(dot(normalize(v_normal), u_light), 0.0)), 1.0); }
"""


def tone_texture() -> np.ndarray:
    """A 256x128 tone texture with some transparency (so transparency modes do blend)."""
    h, w = 128, 256
    x = np.linspace(0, 1, w, dtype=np.float32)[None, :]
    d = np.linspace(1, 0, h, dtype=np.float32)[:, None]
    tex = np.empty((h, w, 4), np.float32)
    tex[..., 0] = np.floor(x * 3.999) / 3
    tex[..., 1] = tex[..., 0] * (0.5 + 0.5 * d)
    tex[..., 2] = 0.3 + 0.5 * (1 - d)
    tex[..., 3] = 0.4 + 0.6 * d
    return np.clip(tex, 0, 1)


def ring_lights(n: int, radius: float, centre) -> list[Light]:
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return [
        Light.point(np.asarray(centre) + radius * np.array([np.cos(t), 0.8, np.sin(t)])) for t in a
    ]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--model", default="builtin:spot")
    args = ap.parse_args(argv)

    model = load_model(args.model)
    bounds = model_bounds(model)
    centre = bounds.mean(axis=0)
    radius = float(np.linalg.norm(bounds[1] - bounds[0])) / 2
    cam = Camera.frame(bounds, direction=(1, 0.4, -1))
    key = [Light.directional((0.6, 0.8, 0.5))]
    tone = tone_texture()
    n_tri = sum(len(m.indices) for m in model)
    base = Look(detail_source="depth")
    ld = Look(x_source="light_direction_normal", detail_source="depth")

    methods = {  # name -> (look, lights)
        "Original X-Toon (lambert+depth)": (base, key),
        "Light Direction (2 lights)": (ld, ring_lights(2, 2 * radius, centre)),
        "Angle": (Look(detail_source="angle"), key),
        "Texture Blending": (base.replace(blend=True), key),
        "Transparency (naive)": (base.replace(alpha="naive"), key),
        "Light Direction (64 lights)": (ld, ring_lights(64, 2 * radius, centre)),
        "Light Direction (1024 lights)": (ld, ring_lights(1024, 2 * radius, centre)),
        "Transparency front": (base.replace(alpha="front"), key),
        "Transparency layered (OIT)": (base.replace(alpha="layered"), key),
        "Per-vertex X-Toon": (base.replace(per_vertex=True), key),
        # Pattern spaces (issue 10): a 256x256 hatching art map, 6 tone levels, its drawn mip
        # chain, one detail row (2 level taps); object space = 1 or 2 triplanar projections x
        # 2 levels (the second only in a narrow band at the seams; llvmpipe pays it everywhere).
        "TAM uv space": (base.replace(pattern_space="uv", pattern_scale=512.0), key),
        "TAM object space (triplanar)": (base.replace(pattern_space="object"), key),
        "TAM screen space": (base.replace(pattern_space="screen"), key),
    }
    tam = TonalArtMap(generators.make_art_maps("hatching", (256, 256), levels=6, rng=0))
    size = (args.size, args.size)
    with Renderer(size=size) as r:
        info = r.gl_info
        with r.ctx:
            prog = r.ctx.program(vertex_shader=LAMBERT_VS, fragment_shader=LAMBERT_FS)
        floor_vaos = {}

        from tonekit.renderer.plan import render_plan

        floor_plan = render_plan(base, aovs=False)  # the colour target X-Toon draws into

        def plain_lambert():
            with r.ctx:
                fbo = r._framebuffer(floor_plan, ("color",), "depth")
                fbo.use()
                fbo.clear(1.0, 1.0, 1.0, 1.0, depth=1.0)
                r.ctx.enable_only(moderngl.DEPTH_TEST)
                prog["u_view_proj"].write(
                    (cam.projection_matrix(1.0) @ cam.view_matrix()).T.astype("f4").tobytes()
                )
                prog["u_light"].value = tuple(key[0].vector)
                for m in model:
                    g = r._gpu_mesh(m)
                    vao = floor_vaos.get(id(m))
                    if vao is None:
                        vao = r.ctx.vertex_array(
                            prog,
                            [
                                (g.buffers["in_position"], "3f", "in_position"),
                                (g.buffers["in_normal"], "3f", "in_normal"),
                            ],
                            g.ibo,
                        )
                        floor_vaos[id(m)] = vao
                    vao.render()
                r._sampled_texture(floor_plan, "color", set())  # the resolve
                r.ctx.finish()

        runs = {
            name: (
                lambda lk=lk, li=li: r.draw(
                    model,
                    tam if lk.pattern_space != "tone" else tone,
                    camera=cam,
                    lights=li,
                    look=lk,
                    aovs=False,
                    finish=True,
                )
            )
            for name, (lk, li) in methods.items()
        }
        runs["Plain Lambert shader (floor)"] = plain_lambert
        for fn in runs.values():  # warm-up: compile, upload
            fn()
            fn()
        times: dict[str, list[float]] = {k: [] for k in runs}
        order = list(runs.items())
        for k in range(args.repeats):
            # Rotate the order every round so that no method always runs first (after the
            # previous round's last one): the position in a round biases llvmpipe timings.
            for name, fn in order[k % len(order) :] + order[: k % len(order)]:
                t0 = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - t0)
        # Readback cost, for reference.
        rb = []
        for _ in range(5):
            t0 = time.perf_counter()
            r.render(model, tone, camera=cam, lights=key, look=base, aovs=True)
            rb.append(time.perf_counter() - t0)
        with r.ctx:
            for vao in floor_vaos.values():
                vao.release()
            prog.release()

    print(
        f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared with "
        "other work: compare the ratios measured in one run, not absolute times)"
    )
    med = {k: statistics.median(v) for k, v in times.items()}
    ref = med["Original X-Toon (lambert+depth)"]
    print(f"device: {info['GL_RENDERER']} | {info['GL_VERSION']}")
    print(
        f"model: {args.model} ({n_tri} triangles), {size[0]}x{size[1]}, MSAA 4, "
        f"{args.repeats} interleaved repeats, median"
    )
    print(f"{'method':34s} {'ms':>8s} {'FPS':>8s} {'FPS max':>8s} {'% diff':>8s}")
    for name, t in med.items():
        diff = "-" if t == ref else f"{100 * (ref / t - 1):+.2f}"
        print(f"{name:34s} {1e3 * t:8.2f} {1 / t:8.1f} {1 / min(times[name]):8.1f} {diff:>8s}")
    print(
        f"full render() with AOV pass + readback of colour and 3 AOVs: "
        f"{1e3 * statistics.median(rb):.2f} ms"
    )
    # Issue 19: object-space TAM at most 1.8x base X-Toon (the 0.2 goal was 1.5x).
    for name in ("TAM uv space", "TAM object space (triplanar)", "TAM screen space"):
        print(f"{name} / base X-Toon: {med[name] / ref:.2f}x", end="")
        print(" (target <= 1.8x)" if "object" in name else "")


if __name__ == "__main__":
    main()
