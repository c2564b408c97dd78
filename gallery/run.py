"""Render every figure, measure its signature, write the outputs."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from tonekit.renderer import Renderer

from tonekit._bars import bar
from tonekit.analysis import AnalysisError
from tonekit.progress import enabled as progress_enabled
from tonekit.schema import unknown

from . import report
from .render import ModelCache, TextureCache, frame_count, prepare_scene, render_scene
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
            kept = [c.control.name for c in r.controls if not c.rejected]
            if kept:
                tail += f"  (negative control not rejected: {', '.join(kept)})"
            lines.append(f"{r.scene.id}  {flag}  {r.seconds:5.2f} s  {r.scene.title}{tail}")
        n = sum(r.passed for r in self.results)
        controls = [c for r in self.results for c in r.controls]
        lines.append(
            f"{n}/{len(self.results)} figures pass; "
            f"{sum(c.rejected for c in controls)}/{len(controls)} negative controls rejected; "
            f"{self.seconds:.1f} s; outputs in {self.out}"
        )
        return "\n".join(lines)


def _select(only) -> list[str]:
    names = scene_names()
    if not only:
        return names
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
                results.append(run_scene(scene, r, models, out, tick=lambda: bar.update(1)))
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


def _measure(scene, renders, res) -> None:
    """The scene's signature of ``renders`` into ``res`` (metrics, checks, error)."""
    try:
        res.metrics = SIGNATURES[scene.signature](renders, **scene.signature_params)
    except AnalysisError as exc:  # e.g. an empty region at a tiny size: a failure
        res.error = f"{scene.signature}: {exc}"
    res.checks = report.check_expectations(scene, res.metrics)


def run_scene(scene, renderer, models, out: Path, *, tick=None) -> report.FigureResult:
    """Render, measure and write one figure (a loaded :class:`Scene`, shipped or not) into
    ``out``, then each of its negative controls; ``tick`` is called after every frame."""
    res = report.FigureResult(scene=scene)
    t0 = time.perf_counter()
    prepared = prepare_scene(scene, renderer, models)
    textures = TextureCache()
    common = dict(prepared=prepared, textures=textures, on_frame=tick)
    renders = render_scene(scene, renderer, models, **common)
    _measure(scene, renders, res)
    res.seconds = time.perf_counter() - t0
    report.write_figure_files(res, renders, out)
    del renders  # an animation's frames and AOVs are large: one scene's renders at a time
    for control in scene.controls:
        c = report.ControlResult(control=control)
        t1 = time.perf_counter()
        renders = render_scene(scene, renderer, models, control=control, **common)
        _measure(scene, renders, c)
        c.seconds = time.perf_counter() - t1
        report.write_control_files(c, scene.id, renders, out)
        del renders
        res.controls.append(c)
    return res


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
    """A bar only where tonekit draws one (stderr a terminal, not quiet), like every command."""
    if not enabled or not progress_enabled():
        return _NoBar()
    return bar(total=total, desc="", unit="frame", dynamic_ncols=True)
