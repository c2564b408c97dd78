"""Benchmark: ``tonekit studio`` answers, end to end: texture previews and a look render.

For every generator at its defaults, a 256 x 128 texture: a real ``tonekit studio`` server
(its own process, as a user runs it) on a free loopback port, and one keep-alive HTTP
client sending what the page sends when a slider moves: ``POST /api/texture`` with the
page's channel header, one parameter changed each time (the generator's first ranged
number, stepped through distinct values around its default, so no answer comes from the
cache). The time is from sending the request to having the whole PNG: server time plus
transfer. The first requests of each generator are a warm-up and are not counted.

Prints one row per generator (p50, p95, max, the server's own time, PNG size) against the
budget (p95 <= 150 ms). Exits 0; ``--strict`` exits 1 when a generator is over budget.

Then the look render (issue 19): ``POST /api/look/render`` (``--render-preset`` hologram on
builtin:bunny, 474 x 552) to the same server, interleaved with the same render in this
process (a warm :class:`~tonekit.renderer.Renderer`, the scene built once: the GL work and the
readback of the colour, ``render_scene``), ``--render-repeats`` rounds, medians; target: the
request at most 1.5 times the in-process render. Also printed, in the same rounds: the
in-process render plus building the scene and encoding the PNG (what the server does
besides HTTP), and the PNG encoding alone.

Run: ``.venv/bin/python benchmarks/bench_studio.py [--changes 30] [--size 256x128]
[--render-repeats 15] [--only previews,render]``
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tonekit import generators  # noqa: E402

BUDGET_MS = 150.0
WARMUP = 3


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def slider(gen):
    """(name, values): the parameter a user drags and the values it passes through, or
    (None, None) when the generator has no ranged number (the seed is stepped instead)."""
    ranged = [p for p in gen.params if p.kind in ("float", "int") and None not in (p.low, p.high)]
    floats = [p for p in ranged if p.kind == "float"]
    p = (floats or ranged or [None])[0]
    if p is None:
        return None, None

    def values(n):
        span = p.high - p.low
        step = 1 if p.kind == "int" else span / 400
        out, v, sign = [], p.default, 1
        for _ in range(n):
            nxt = v + sign * step
            if not p.low <= nxt <= p.high:
                sign = -sign
                nxt = v + sign * step
            v = round(nxt) if p.kind == "int" else nxt
            out.append(v)
        return out

    return p.name, values


def percentile(xs, q):
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--changes", type=int, default=30, help="slider changes per generator")
    ap.add_argument("--size", default="256x128", help="texture WIDTHxHEIGHT")
    ap.add_argument("--strict", action="store_true", help="exit 1 when a p95 is over budget")
    ap.add_argument("--render-repeats", type=int, default=15)
    ap.add_argument("--render-preset", default="hologram")
    ap.add_argument("--render-model", default="builtin:bunny")
    ap.add_argument("--render-size", default="474x552")
    ap.add_argument("--only", default="previews,render", help="previews, render or both")
    args = ap.parse_args(argv)
    only = {x.strip() for x in args.only.split(",") if x.strip()}
    if not only <= {"previews", "render"}:
        ap.error(f"--only: expected previews and/or render, got {args.only!r}")
    w, h = (int(v) for v in args.size.split("x"))
    import httpx

    port = _free_port()
    with tempfile.TemporaryDirectory() as ws:
        server = subprocess.Popen(
            [
                str(Path(sys.executable).with_name("tonekit")),
                "studio",
                "--workspace",
                ws,
                "--port",
                str(port),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            env={**os.environ, "TONEKIT_QUIET": "1"},
        )
        base = f"http://127.0.0.1:{port}"
        try:
            with httpx.Client(base_url=base, timeout=60) as client:
                deadline = time.monotonic() + 60
                while True:
                    try:
                        client.get("/api/info").raise_for_status()
                        break
                    except httpx.TransportError:
                        if time.monotonic() > deadline or server.poll() is not None:
                            err = server.stderr.read().decode() if server.stderr else ""
                            raise SystemExit(f"tonekit studio did not start: {err}") from None
                        time.sleep(0.1)
                rows = []
                if "previews" in only:
                    rows = [
                        _bench(client, g, (w, h), args.changes) for g in generators.all_generators()
                    ]
                render = _bench_render(client, args, ws) if "render" in only else None
        finally:
            server.terminate()
            server.wait(timeout=30)
    print(
        f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared with "
        "other work: compare the ratios measured in one run, not absolute times)"
    )
    over = _print_previews(rows, args, (w, h)) if rows else 0
    if render is not None:
        _print_render(render, args)
    return 1 if (over and args.strict) else 0


def _print_previews(rows, args, size) -> int:
    w, h = size
    cpu = os.cpu_count()
    print(
        f"tonekit studio: slider change -> texture preview, {w}x{h}, {args.changes} changes "
        f"per generator after {WARMUP} warm-up, {cpu} CPUs; budget p95 <= {BUDGET_MS:g} ms"
    )
    print()
    print("| generator | slider | p50 ms | p95 ms | max ms | server p50 ms | PNG KiB | within |")
    print("|---|---|---:|---:|---:|---:|---:|---|")
    over = 0
    for r in rows:
        ok = r["p95"] <= BUDGET_MS
        over += not ok
        print(
            f"| {r['name']} | {r['slider']} | {r['p50']:.1f} | {r['p95']:.1f} | {r['max']:.1f} "
            f"| {r['server']:.1f} | {r['kib']:.1f} | {'yes' if ok else 'NO'} |"
        )
    print()
    print(f"{len(rows) - over} of {len(rows)} generators within budget")
    return over


def _bench_render(client, args, workspace) -> dict:
    """The look render request against the same render in this process, interleaved."""
    from tonekit.renderer import Renderer

    from tonekit.scene import render_scene
    from tonekit.studio import looks
    from tonekit.studio.textures import png_bytes
    from tonekit.studio.workspace import Workspace

    rw, rh = (int(v) for v in args.render_size.split("x"))
    body = {"preset": args.render_preset, "model": args.render_model, "size": [rw, rh]}
    headers = {"X-Tonekit-Channel": "render-bench"}
    ws_ = Workspace(Path(workspace))
    req = looks.look_request(body, workspace=ws_, extra=("size", "camera"))
    times = {"request": [], "server": [], "render": [], "scene+render+png": [], "png": []}
    with Renderer(size=(rw, rh)) as renderer:
        scene, _ = looks.build_scene(req, size_wh=(rw, rh), camera={}, workspace=ws_)
        colour = render_scene(renderer, scene).color

        def request():
            r = client.post("/api/look/render", json=body, headers=headers)
            data = r.content
            if r.status_code != 200:
                raise SystemExit(f"look render: {r.status_code} {r.text}")
            times["server"].append(float(r.headers["X-Tonekit-Server-Ms"]) / 1e3)
            return data

        def whole():
            s, _ = looks.build_scene(req, size_wh=(rw, rh), camera={}, workspace=ws_)
            return looks.render_png(renderer, s)

        steps = {
            "request": request,
            "render": lambda: render_scene(renderer, scene),
            "scene+render+png": whole,
            "png": lambda: png_bytes(colour),
        }
        for _ in range(3):  # warm-up: the server loads the model and compiles once
            for fn in steps.values():
                fn()
        times["server"].clear()
        order = list(steps.items())
        for k in range(args.render_repeats):
            for name, fn in order[k % len(order) :] + order[: k % len(order)]:
                t0 = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - t0)
    same = request() == png_bytes(colour)
    return {"body": body, "same": same, **{k: statistics.median(v) for k, v in times.items()}}


def _print_render(res, args) -> None:
    body = res["body"]
    ref = res["render"]
    print()
    print(
        f"look render: POST /api/look/render {body['preset']} on {body['model']}, "
        f"{body['size'][0]}x{body['size'][1]}, {args.render_repeats} interleaved rounds, medians"
    )
    print()
    print("| step | ms | vs in-process render |")
    print("|---|---:|---:|")
    names = {
        "request": "request (HTTP, end to end)",
        "server": "  the server's own time",
        "render": "in-process render (render_scene)",
        "scene+render+png": "in-process scene + render + PNG",
        "png": "PNG encoding alone",
    }
    for key, label in names.items():
        print(f"| {label} | {res[key] * 1e3:.1f} | {res[key] / ref:.2f}x |")
    print()
    ok = res["request"] <= 1.5 * ref
    print(
        f"request / in-process render: {res['request'] / ref:.2f}x (target <= 1.5x: "
        f"{'met' if ok else 'MISSED'}); the server's PNG is the in-process PNG: {res['same']}"
    )


def _bench(client, gen, size, changes) -> dict:
    name, values = slider(gen)
    headers = {"X-Tonekit-Channel": "texture-bench"}
    if name is None:
        bodies = [
            {"generator": gen.name, "size": list(size), "seed": s}
            for s in range(1, changes + WARMUP + 1)
        ]
    else:
        bodies = [
            {"generator": gen.name, "size": list(size), "params": {name: v}}
            for v in values(changes + WARMUP)
        ]
    times, server, sizes = [], [], []
    for i, body in enumerate(bodies):
        t0 = time.perf_counter()
        r = client.post("/api/texture", json=body, headers=headers)
        data = r.content  # the whole body: transfer included
        dt = (time.perf_counter() - t0) * 1000
        if r.status_code != 200:
            raise SystemExit(f"{gen.name}: {r.status_code} {r.text}")
        if i >= WARMUP:
            times.append(dt)
            server.append(float(r.headers["X-Tonekit-Server-Ms"]))
            sizes.append(len(data))
    return {
        "name": gen.name,
        "slider": name or "seed",
        "p50": statistics.median(times),
        "p95": percentile(times, 0.95),
        "max": max(times),
        "server": statistics.median(server),
        "kib": statistics.mean(sizes) / 1024,
    }


if __name__ == "__main__":
    sys.exit(main())
