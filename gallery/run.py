"""Render every figure, measure its signature, write the outputs."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from tonekit.analysis import AnalysisError

from . import report
from .render import ModelCache, frame_count, render_scene
from .scene import SceneError, load_scene, scene_names
from .signatures import SIGNATURES
from .table1 import load_table_spec, measure_table1, table1_markdown

#: Default image side. The whole gallery (15 figures, 77 frames, Table 1) took 10 s at
#: 512 px on a 2-core llvmpipe machine shared with other jobs: far under a minute.
DEFAULT_SIZE = 512


@dataclass
class GallerySummary:
    out: Path
    results: list
    seconds: float
    table1: dict | None

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)

    def text(self) -> str:
        lines = []
        for r in self.results:
            flag = "pass" if r.passed else "FAIL"
            failed = [c["metric"] for c in r.checks if not c["passed"]]
            tail = f"  (failed: {', '.join(failed)})" if failed else ""
            if r.error:
                tail = f"  (error: {r.error})"
            lines.append(f"{r.scene.id}  {flag}  {r.seconds:5.2f} s  {r.scene.title}{tail}")
        n = sum(r.passed for r in self.results)
        lines.append(
            f"{n}/{len(self.results)} figures pass; {self.seconds:.1f} s; outputs in {self.out}"
        )
        return "\n".join(lines)


def _select(only) -> list[str]:
    names = scene_names()
    if not only:
        return names
    from tonekit.schema import unknown

    picked = []
    for name in only:
        if name not in names:
            raise SceneError("--only: " + unknown("figure", name, names))
        picked.append(name)
    return picked


def run_gallery(
    *,
    out="out/gallery",
    only=None,
    size: int | None = None,
    table1: bool = True,
    progress: bool = True,
) -> GallerySummary:
    """Reproduce the figures into ``out``; returns a summary (``.passed``, ``.text()``)."""
    from renderer import Renderer

    t_start = time.perf_counter()
    size = DEFAULT_SIZE if size is None else int(size)
    if size < 16:
        raise SceneError(f"size: expected at least 16 pixels, got {size}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scenes = [load_scene(n) for n in _select(only)]
    scenes.sort(key=lambda s: (s.order, s.id))
    table_spec = load_table_spec() if table1 else None
    total = sum(frame_count(s) for s in scenes)
    bar = _progress(total, progress)
    models = ModelCache()
    results = []
    table = None
    try:
        with Renderer(size=(size, size)) as r:
            device = _device(r)
            for scene in scenes:
                bar.set_description(scene.id)
                res = report.FigureResult(scene=scene)
                t0 = time.perf_counter()
                renders = render_scene(scene, r, models, on_frame=lambda: bar.update(1))
                try:
                    res.metrics = SIGNATURES[scene.signature](renders, **scene.signature_params)
                except AnalysisError as exc:  # e.g. an empty region at a tiny size: a failure
                    res.error = f"{scene.signature}: {exc}"
                res.seconds = time.perf_counter() - t0
                res.checks = report.check_expectations(scene, res.metrics)
                report.write_figure_files(res, renders, out)
                results.append(res)
            render_seconds = time.perf_counter() - t_start
            if table_spec is not None:
                bar.set_description("table1")
                table = measure_table1(r, models, spec=table_spec)
    finally:
        bar.close()
    meta = {
        "size": size,
        "device": device,
        "render_seconds": round(render_seconds, 3),
        "figures_run": [s.id for s in scenes],
    }
    if table is not None:
        report.write_text(out / "table1.md", table1_markdown(table, device=device))
    meta["total_seconds"] = round(time.perf_counter() - t_start, 3)
    report.write_metrics(out / "metrics.json", results, meta, table)
    report.write_index(out / "index.html", results, meta, table)
    return GallerySummary(
        out=out, results=results, seconds=time.perf_counter() - t_start, table1=table
    )


def _device(r) -> str:
    info = r.gl_info  # a property of Renderer (the GL strings of its context)
    return f"{info.get('GL_RENDERER', 'unknown GL')} ({info.get('GL_VERSION', '')})".strip()


class _NoBar:
    def update(self, n=1):
        pass

    def set_description(self, text):
        pass

    def close(self):
        pass


def _progress(total: int, enabled: bool):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="frame", leave=False, dynamic_ncols=True)
