"""Digests of the frames of every shipped preset: the byte-for-byte check of a refactor.

    .venv/bin/python scripts/frame_digests.py -o before.json      # on the old tree
    .venv/bin/python scripts/frame_digests.py -o after.json       # on the new tree
    .venv/bin/python scripts/frame_digests.py --compare before.json after.json

Each case renders a preset on its own model at a small, non-square size (every frame of an
animated preset's first and last frame), with AOVs and without, through ``Renderer.render``
and through ``Renderer.shade`` (G-buffer passes made from the render's own AOVs), plus
variants of the passes (every alpha mode, outline, sample counts, shapes, per-vertex).
A digest is the SHA-256 of the float32 bytes of the colour and of each AOV, so two runs on
the same machine agree exactly or the frame changed. (Digests depend on the GL driver:
compare runs made on one machine.)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

SIZE = (56, 40)
#: Pass variants on top of a preset's own look: Look field changes.
VARIANTS = {
    "outline": {"look.outline": {"width": 1.5}},
    "naive": {"look.alpha": "naive"},
    "front": {"look.alpha": "front"},
    "layered": {"look.alpha": "layered"},
    "layered_outline": {"look.alpha": "layered", "look.outline": True},
    "samples1": {"look.samples": 1},
    "samples2": {"look.samples": 2},
    "smooth": {"look.shape": "smooth", "look.shape_amount": 0.5},
    "per_vertex": {"look.per_vertex": True},
    "transparent_bg": {"look.background": [0.2, 0.3, 0.4, 0.0]},
}
#: (preset, variant) pairs beyond every preset as shipped.
EXTRA = [
    ("classic_toon", "outline"),
    ("hologram", "naive"),
    ("hologram", "front"),
    ("hologram", "layered"),
    ("hologram", "layered_outline"),
    ("xtoon_lod", "samples1"),
    ("xtoon_lod", "samples2"),
    ("xtoon_lod", "smooth"),
    ("xtoon_lod", "per_vertex"),
    ("xtoon_lod", "transparent_bg"),
    ("hatching_tam", "outline"),
]


def _digest(arr) -> str:
    return hashlib.sha256(np.ascontiguousarray(arr, dtype=np.float32).tobytes()).hexdigest()[:24]


def _frame_digests(frame) -> dict[str, str]:
    out = {"color": _digest(frame.color)}
    for name in sorted(frame.aovs):
        out[name] = _digest(frame.aovs[name])
    return out


def _gbuffer(frame):
    """G-buffer passes from a render's AOVs: world normal, planar depth, uv, coverage."""
    from tonekit.renderer import GBuffer

    cam = frame.info["camera"]
    view = cam.view_matrix()
    normal = frame.aovs["normal"] @ view[:3, :3]  # view -> world (orthonormal rotation)
    return GBuffer(
        normal=normal,
        depth=frame.aovs["depth"],
        uv=frame.aovs["uv"],
        coverage=frame.aovs["coverage"],
    )


def cases() -> list[tuple[str, str, dict]]:
    from tonekit.presets import preset_names

    out = [(name, "", {}) for name in preset_names()]
    out += [(p, v, VARIANTS[v]) for p, v in EXTRA]
    return out


def run(*, size=SIZE, only: list[str] | None = None) -> dict[str, dict]:
    from tonekit.renderer import Renderer, RendererError

    from tonekit.presets import load_preset
    from tonekit.scene import load_scene

    results: dict[str, dict] = {}
    with Renderer(size=size) as r:
        for preset, variant, changes in cases():
            key = preset + (f"+{variant}" if variant else "")
            if only and key not in only:
                continue
            chosen = load_preset(preset)
            if changes:
                chosen = chosen.override(changes)
            scene = load_scene(chosen, size=size)
            s = scene.settings
            frames = sorted({0, len(s.times) - 1})
            entry: dict[str, object] = {}
            for k in frames:
                lights = list(s.lights[k])
                t = s.times[k] - s.times[0] + scene.time
                common = dict(camera=scene.camera, lights=lights, look=s.look, time=t)
                full = r.render(scene.meshes, s.texture, aovs=True, **common)
                entry[f"render{k}"] = _frame_digests(full)
                entry[f"render{k}_noaov"] = _frame_digests(
                    r.render(scene.meshes, s.texture, aovs=False, **common)
                )
                for aovs in (True, False):
                    try:
                        f = r.shade(
                            _gbuffer(full), s.texture, aovs=aovs, bounds=scene.bounds, **common
                        )
                    except RendererError as exc:  # looks that passes cannot shade
                        entry[f"shade{k}"] = f"refused: {str(exc)[:60]}"
                        break
                    entry[f"shade{k}" + ("" if aovs else "_noaov")] = _frame_digests(f)
            results[key] = entry
            print(key, "ok", file=sys.stderr)
    return results


def compare(a: dict, b: dict) -> int:
    bad = 0
    for key in sorted(set(a) | set(b)):
        if a.get(key) != b.get(key):
            bad += 1
            ea, eb = a.get(key, {}), b.get(key, {})
            diffs = [k for k in sorted(set(ea) | set(eb)) if ea.get(k) != eb.get(k)]
            print(f"DIFFERENT {key}: {', '.join(diffs)}")
    n = sum(1 for e in a.values() for v in e.values() if isinstance(v, dict) for _ in v)
    print(f"{len(a)} cases, {n} arrays compared: {bad} case(s) differ")
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, help="write the digests here (JSON)")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    ap.add_argument("--only", nargs="*", help="case names (preset or preset+variant)")
    args = ap.parse_args(argv)
    if args.compare:
        a, b = (json.loads(p.read_text()) for p in args.compare)
        return compare(a, b)
    data = run(only=args.only)
    text = json.dumps(data, indent=1, sort_keys=True) + "\n"
    if args.output:
        args.output.write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
