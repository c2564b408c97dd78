"""Model loading and PNG answers: what a studio render request pays besides the render.

Run: ``.venv/bin/python benchmarks/bench_models.py [--repeats 15] [--model bunny]``

Interleaved in one process, medians:

- **the ASCII original through trimesh**: the model's original file in ``model_sources/``
  read by :func:`tonekit.renderer.models._loader.load_file` with the built-in's rules, what
  ``load_model("builtin:NAME")`` did for every call before the shipped ``.npz`` and the
  cache (text parsing, then the vertex normals);
- **first load**: ``load_model("builtin:NAME")`` with an empty cache (the ``.npz``, then the
  normals), what a process pays once;
- **kept**: ``load_model("builtin:NAME")`` again (the cache: new Mesh objects over the kept
  read-only arrays).

Then the PNG of a 474 x 552 RGBA frame (the studio's render size): PIL at
``compress_level=1`` (the studio's encoder before) against :func:`tonekit.io.png_bytes`
(unfiltered rows, zlib level 1), both from float through :func:`tonekit.io.to_uint`, and
whether they decode to the same pixels.
"""

from __future__ import annotations

import argparse
import importlib.util
import io
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tonekit.renderer.models import _builtins, _loader, clear_cache, load_model  # noqa: E402

from tonekit.io import png_bytes, to_uint  # noqa: E402


def _sources() -> dict:
    spec = importlib.util.spec_from_file_location(
        "build_shipped_models", ROOT / "scripts" / "build_shipped_models.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.SOURCES


def interleaved(contenders: dict, repeats: int) -> dict[str, float]:
    times = {name: [] for name in contenders}
    order = list(contenders.items())
    for k in range(repeats):
        for name, fn in order[k % len(order) :] + order[: k % len(order)]:
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(t) for name, t in times.items()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--model", default="bunny", choices=_builtins.SHIPPED)
    args = ap.parse_args(argv)
    name = args.model
    source = _sources()[name]

    def original():
        return _loader.load_file(
            source,
            file_normals=name not in _builtins._IGNORE_FILE_NORMALS,
            default_crease=_builtins._FILE_DEFAULT_CREASE,
        )

    def first():
        clear_cache()
        return load_model(f"builtin:{name}")

    def kept():
        return load_model(f"builtin:{name}")

    [a], [b] = original(), first()
    same = all(
        np.array_equal(getattr(a, f), getattr(b, f)) for f in ("positions", "normals", "indices")
    )
    first()  # warm
    med = interleaved(
        {"ASCII original through trimesh": original, "first load (.npz)": first, "kept": kept},
        args.repeats,
    )
    base = med["ASCII original through trimesh"]
    print(
        f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared with "
        "other work: compare the ratios measured in one run, not absolute times)"
    )
    print(f"load_model('builtin:{name}'), {args.repeats} interleaved repeats, medians")
    print(f"{'path':34s} {'ms':>9s} {'vs original':>12s}")
    for k, v in med.items():
        print(f"{k:34s} {v * 1e3:9.3f} {v / base:11.4f}x")
    print(f"the .npz gives the original's positions, normals and faces bit for bit: {same}")

    rng = np.random.default_rng(0)
    frame = np.zeros((552, 474, 4), np.float32)
    frame[..., 3] = 1.0
    frame[100:450, 80:400, :3] = rng.random((350, 320, 3), dtype=np.float32) * 0.2 + 0.4
    from PIL import Image

    def pil():
        buf = io.BytesIO()
        Image.fromarray(to_uint(frame, 8), "RGBA").save(buf, "PNG", compress_level=1)
        return buf.getvalue()

    def ours():
        return png_bytes(frame)

    decoded = [np.asarray(Image.open(io.BytesIO(f()))) for f in (pil, ours)]
    med = interleaved({"PIL compress_level=1": pil, "tonekit.io.png_bytes": ours}, args.repeats)
    print()
    print(f"PNG of a 474x552 RGBA frame, {args.repeats} interleaved repeats, medians")
    for k, v in med.items():
        print(f"{k:34s} {v * 1e3:9.2f} ms {v / med['PIL compress_level=1']:7.2f}x")
    print(f"same decoded pixels: {np.array_equal(*decoded)}")


if __name__ == "__main__":
    main()
