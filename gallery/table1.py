"""Table 1 of the paper on this machine: FPS of each method against base X-Toon.

The methods are data (``scenes/table1.toml``: preset overrides of the base
X-Toon preset). Frames are timed interleaved: every round draws each method
a few times, in turn, so slow drifts of a shared machine hit every method
alike; the FPS of a method is the median over rounds (and the best round).
Only the GPU work is timed (``Renderer.draw`` then ``ctx.finish()``, no read-back).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tonekit import tomlfile
from tonekit.presets import load_preset
from tonekit.schema import REQUIRED, Key, check_table, vector_key

from .render import ModelCache, scene_camera
from .scene import SCENE_DIR, SceneError

_METHOD = {
    "name": Key("str", REQUIRED, "row label"),
    "overrides": Key("free", {}, "overrides of the base preset"),
    "paper_fps": Key("float", None, "FPS (avg) in the paper"),
    "paper_diff": Key("float", None, "% difference in the paper"),
}
_SCHEMA = {
    "table": Key(
        "table",
        REQUIRED,
        keys={
            "base_preset": Key("str", REQUIRED, "the original X-Toon preset"),
            "model": Key("str", "builtin:spot", "model"),
            "rounds": Key("int", 7, "interleaved rounds", low=1, high=100),
            "frames": Key("int", 3, "frames per method per round", low=1, high=100),
            "samples": Key("int", 1, "MSAA samples (the paper's XNA shader: none)", low=1, high=16),
            "aovs": Key("bool", False, "also draw the AOV pass"),
        },
    ),
    "camera": Key(
        "table",
        {},
        keys={
            "direction": vector_key((0.3, 0.2, 1.0)),
            "fov": Key("float", 40.0, low=1.0, high=170.0),
            "margin": Key("float", 1.1, low=0.1, high=20.0),
            "distance": Key("float", 1.0, low=0.05, high=100.0),
            "up": vector_key((0.0, 1.0, 0.0)),
        },
    ),
    "methods": Key("tables", REQUIRED, keys=_METHOD),
}


@dataclass(frozen=True)
class Row:
    """One method. The spread is the interquartile range [q1, q3] of the per-round paired
    % differences: ``significant`` when 0 lies outside it (the method is measurably
    faster or slower than base X-Toon here), ``far_from_paper`` when the paper's
    % difference lies outside it. None for the base row (and without a paper value)."""

    name: str
    fps_median: float
    fps_max: float
    diff_percent: float | None  # vs the first row: median over rounds of the paired ratio
    diff_iqr: float | None  # interquartile range of that per-round % difference
    paper_fps: float | None
    paper_diff: float | None
    diff_q1: float | None = None
    diff_q3: float | None = None

    @property
    def significant(self) -> bool | None:
        if self.diff_q1 is None:
            return None
        return self.diff_q1 > 0.0 or self.diff_q3 < 0.0

    @property
    def far_from_paper(self) -> bool | None:
        if self.diff_q1 is None or self.paper_diff is None:
            return None
        return not self.diff_q1 <= self.paper_diff <= self.diff_q3

    @property
    def flagged(self) -> bool:
        """Significant here and far from the paper's figure."""
        return bool(self.significant and self.far_from_paper)

    def verdict(self) -> str:
        if self.significant is None:
            return "-"
        words = ["significant" if self.significant else "within the spread"]
        if self.far_from_paper:
            words.append("far from the paper")
        return ", ".join(words)

    def to_json(self) -> dict:
        return dict(
            self.__dict__,
            significant=self.significant,
            far_from_paper=self.far_from_paper,
            flagged=self.flagged,
        )


def load_table_spec(path: Path | None = None) -> dict:
    path = path or SCENE_DIR / "table1.toml"
    data = tomlfile.load(path, what="table spec", error=SceneError)
    spec = check_table(data, _SCHEMA, str(path), error=SceneError)
    if not spec["methods"]:
        raise SceneError(f"{path}: methods: at least one method is needed")
    return spec


def measure_table1(renderer, models: ModelCache, *, spec: dict | None = None) -> dict:
    """Time every method; returns ``{"rows": [Row...], "size": ..., "seconds": ...}``."""
    spec = spec or load_table_spec()
    t = spec["table"]
    base = load_preset(t["base_preset"]).override({"look.samples": t["samples"]})
    model, bounds = models.get(t["model"])
    camera = scene_camera(spec["camera"], bounds)
    jobs = []
    for m in spec["methods"]:
        preset = base.override(m["overrides"]) if m["overrides"] else base
        s = preset.render_settings(camera=camera, bounds=bounds)
        jobs.append((m, s))
    t0 = time.perf_counter()

    def draw(s):
        renderer.draw(
            model,
            s.texture,
            camera=camera,
            lights=list(s.lights[0]),
            look=s.look,
            time=s.times[0],
            aovs=t["aovs"],
        )

    def finish():
        with renderer.ctx:  # the renderer's context must be current to wait on it
            renderer.ctx.finish()

    for _, s in jobs:  # compile and upload outside the timing
        draw(s)
    finish()
    fps = np.zeros((t["rounds"], len(jobs)))
    for k in range(t["rounds"]):
        # Rotate the order every round: no method always runs first, which biases timings.
        for j in [(k + i) % len(jobs) for i in range(len(jobs))]:
            s = jobs[j][1]
            start = time.perf_counter()
            for _ in range(t["frames"]):
                draw(s)
            finish()
            fps[k, j] = t["frames"] / (time.perf_counter() - start)
    med = np.median(fps, axis=0)
    # Paired by round: each round's method/base ratio cancels the machine's slow drift.
    ratio = 100.0 * (fps / fps[:, :1] - 1.0)
    rows = []
    for j, (m, _) in enumerate(jobs):
        diff = iqr = q1 = q3 = None
        if j:
            q1, q2, q3 = (float(q) for q in np.percentile(ratio[:, j], [25, 50, 75]))
            diff, iqr = q2, q3 - q1
        rows.append(
            Row(
                m["name"],
                float(med[j]),
                float(fps[:, j].max()),
                diff,
                iqr,
                m["paper_fps"],
                m["paper_diff"],
                q1,
                q3,
            )
        )
    return {
        "rows": rows,
        "size": list(renderer.size),
        "rounds": t["rounds"],
        "frames_per_round": t["frames"],
        "model": t["model"],
        "samples": t["samples"],
        "seconds": time.perf_counter() - t0,
    }


def table1_markdown(result: dict, *, device: str) -> str:
    w, h = result["size"]
    lines = [
        "# Table 1 on this machine",
        "",
        f"Frames per second of each technique compared to the original X-Toon shading, "
        f"{w}x{h} on {result['model']}, MSAA {result['samples']}x, measured on {device}: "
        f"{result['rounds']} interleaved rounds of {result['frames_per_round']} frames per "
        f"method, GPU work only (draw + finish, no read-back). FPS: median and best round; "
        f"% difference: median over rounds of the paired ratio to Original X-Toon, with its "
        f"interquartile range (IQR) as the spread. A shared CPU machine is noisy: a difference "
        f"is marked significant only when 0 lies outside its IQR, and far from the paper when "
        f"the paper's % difference lies outside it too; **bold** rows are both.",
        "",
        "| Method | FPS (median) | FPS (max) | % difference | IQR | paper FPS (avg) "
        "| paper % difference | verdict |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in result["rows"]:
        diff = "-" if r.diff_percent is None else f"{r.diff_percent:+.2f}"
        iqr = "-" if r.diff_iqr is None else f"{r.diff_iqr:.2f}"
        pf = "-" if r.paper_fps is None else f"{r.paper_fps:g}"
        pd = "-" if r.paper_diff is None else f"{r.paper_diff:+.2f}"
        name = f"**{r.name}**" if r.flagged else r.name
        lines.append(
            f"| {name} | {r.fps_median:.1f} | {r.fps_max:.1f} | {diff} | {iqr} | {pf} | {pd} "
            f"| {r.verdict()} |"
        )
    lines += ["", f"Measured in {result['seconds']:.1f} s.", ""]
    return "\n".join(lines)
