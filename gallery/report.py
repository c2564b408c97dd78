"""Gallery outputs: figure images and textures, ``metrics.json``, ``table1.md``, ``index.html``."""

from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from string import Template

import numpy as np

from tonekit import io

TEMPLATE = Path(__file__).parent / "template.html"
#: Frames shown side by side in the PNG strip of an animated figure.
STRIP_FRAMES = 6


@dataclass
class FigureResult:
    """What one figure produced: files, values and checks."""

    scene: object  # gallery.scene.Scene
    images: list[dict] = field(default_factory=list)  # {"file", "label", "animated"}
    texture: str | None = None
    metrics: dict = field(default_factory=dict)
    checks: list[dict] = field(default_factory=list)
    seconds: float = 0.0
    error: str | None = None

    @property
    def passed(self) -> bool:
        return self.error is None and all(c["passed"] for c in self.checks)

    def to_json(self) -> dict:
        s = self.scene
        return {
            "title": s.title,
            "paper": s.paper,
            "preset": s.preset,
            "model": s.model,
            "caption": s.caption,
            "notes": s.notes,
            "images": self.images,
            "texture": self.texture,
            "seconds": round(self.seconds, 3),
            "metrics": {k: _num(v) for k, v in self.metrics.items()},
            "checks": self.checks,
            "passed": self.passed,
            "error": self.error,
        }


def _num(v):
    v = float(v)
    return None if math.isnan(v) or math.isinf(v) else round(v, 6)


def check_expectations(scene, metrics: dict) -> list[dict]:
    """Each ``[[expect]]`` of the scene against the measured values."""
    out = []
    for e in scene.expect:
        value = metrics.get(e.metric)
        entry = {
            "metric": e.metric,
            "value": None if value is None else _num(value),
            "expect": e.describe(),
            "why": e.why,
        }
        if value is None:
            entry["passed"] = False
            entry["problem"] = f"the signature did not return {e.metric!r}"
        else:
            entry["passed"] = e.check(float(value))
        out.append(entry)
    return out


def _opaque(color: np.ndarray, background) -> np.ndarray:
    """Colour over an opaque backdrop (the look's background, white if it is transparent)."""
    bg = np.asarray(background, np.float32)
    back = bg[:3] if bg[3] > 0 else np.ones(3, np.float32)
    a = color[..., 3:4]
    return (color[..., :3] * a + back * (1.0 - a)).astype(np.float32)


def write_figure_files(result: FigureResult, renders: dict, out: Path) -> None:
    """Write the figure's images (PNG or GIF + PNG strip) and its tone texture (PNG)."""
    fid = result.scene.id
    shown = [r for r in renders.values() if r.spec.show]
    single = len(shown) == 1
    for r in shown:
        stem = fid if single else f"{fid}_{r.spec.name}"
        label = r.spec.label or r.spec.name
        if len(r.frames) > 1:
            bg = r.settings.look.background
            frames = np.stack([_opaque(f.color, bg) for f in r.frames])
            io.write_frames(out / f"{stem}.gif", frames, fps=r.settings.fps)
            pick = np.linspace(0, len(frames) - 1, min(STRIP_FRAMES, len(frames))).round()
            strip = np.concatenate([frames[int(i)] for i in pick], axis=1)
            io.write_image(out / f"{stem}_strip.png", strip)
            result.images.append(
                {
                    "file": f"{stem}.gif",
                    "strip": f"{stem}_strip.png",
                    "label": label,
                    "animated": True,
                    "frames": len(frames),
                }
            )
        else:
            io.write_image(out / f"{stem}.png", r.frame.color)
            result.images.append({"file": f"{stem}.png", "label": label, "animated": False})
    main = next(iter(renders.values()))
    tex = main.texture if main.texture.ndim == 3 else main.texture[0]
    io.write_image(out / f"{fid}_texture.png", tex)
    result.texture = f"{fid}_texture.png"


def write_metrics(path: Path, results: list[FigureResult], meta: dict, table1) -> None:
    doc = dict(meta)
    doc["passed"] = all(r.passed for r in results)
    doc["figures"] = {r.scene.id: r.to_json() for r in results}
    if table1 is not None:
        doc["table1"] = {k: v for k, v in table1.items() if k != "rows"} | {
            "rows": [row.__dict__ for row in table1["rows"]]
        }
    with io.atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def write_text(path: Path, text: str) -> None:
    with io.atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")


# ------------------------------------------------------------------ html
def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _figure_html(r: FigureResult) -> str:
    s = r.scene
    badge = "pass" if r.passed else "fail"
    parts = [
        f'<div class="fig" id="{_e(s.id)}">',
        f'<h2>{_e(s.id)}: {_e(s.title)}<span class="badge {badge}">'
        f"{'PASS' if r.passed else 'FAIL'}</span></h2>",
        f'<div class="ref">{_e(s.paper)} &middot; preset <code>{_e(s.preset)}</code> '
        f"&middot; {_e(s.model or 'preset model')} &middot; {r.seconds:.2f} s</div>",
        '<div class="row">',
    ]
    for img in r.images:
        parts.append("<figure>")
        parts.append(
            f'<img class="render checker" src="{_e(img["file"])}" alt="{_e(img["label"])}">'
        )
        extra = f" ({img['frames']} frames)" if img.get("animated") else ""
        parts.append(f"<figcaption>{_e(img['label'])}{_e(extra)}</figcaption></figure>")
    if r.texture:
        parts.append("<figure>")
        parts.append(f'<img class="tex checker" src="{_e(r.texture)}" alt="tone texture">')
        parts.append(
            "<figcaption>tone texture: x (unlit &rarr; lit) across, detail D "
            "(1 at the top &rarr; 0 at the bottom) down</figcaption></figure>"
        )
    parts.append("</div>")
    for img in r.images:
        if img.get("strip"):
            parts.append(
                f'<figure><img class="checker" style="max-width:100%" '
                f'src="{_e(img["strip"])}" alt="frames"><figcaption>'
                f"{_e(img['label'])}: evenly spaced frames</figcaption></figure>"
            )
    parts.append(f'<p class="caption"><b>Paper:</b> {_e(s.caption)}</p>')
    if s.notes:
        parts.append(f'<p class="notes"><b>Here:</b> {_e(s.notes)}</p>')
    if r.error:
        parts.append(f'<p class="fail">error: {_e(r.error)}</p>')
    parts.append(
        "<table><tr><th>signature value</th><th>measured</th><th>expected</th>"
        "<th></th><th>meaning</th></tr>"
    )
    for c in r.checks:
        cls = "pass" if c["passed"] else "fail"
        val = "n/a" if c["value"] is None else f"{c['value']:.4g}"
        parts.append(
            f'<tr><td><code>{_e(c["metric"])}</code></td><td class="num">{val}</td>'
            f'<td>{_e(c["expect"])}</td><td class="{cls}">'
            f"{'pass' if c['passed'] else 'FAIL'}</td>"
            f'<td class="why">{_e(c["why"])}</td></tr>'
        )
    checked = {c["metric"] for c in r.checks}
    other = {k: v for k, v in r.metrics.items() if k not in checked}
    if other:
        vals = ", ".join(f"{_e(k)} = {float(v):.4g}" for k, v in other.items())
        parts.append(f'<tr><td colspan="5" class="why">also measured: {vals}</td></tr>')
    parts.append("</table></div>")
    return "\n".join(parts)


def _table1_html(table1) -> str:
    if table1 is None:
        return "<p>Not measured in this run (<code>--no-table1</code>).</p>"
    w, h = table1["size"]
    rows = [
        "<table><tr><th>Method</th><th>FPS (median)</th><th>FPS (max)</th>"
        "<th>% difference</th><th>IQR</th><th>paper FPS</th><th>paper % difference</th></tr>"
    ]
    for r in table1["rows"]:
        diff = "-" if r.diff_percent is None else f"{r.diff_percent:+.2f}"
        iqr = "-" if r.diff_iqr is None else f"{r.diff_iqr:.2f}"
        pf = "-" if r.paper_fps is None else f"{r.paper_fps:g}"
        pd = "-" if r.paper_diff is None else f"{r.paper_diff:+.2f}"
        rows.append(
            f'<tr><td>{_e(r.name)}</td><td class="num">{r.fps_median:.1f}</td>'
            f'<td class="num">{r.fps_max:.1f}</td><td class="num">{diff}</td>'
            f'<td class="num">{iqr}</td>'
            f'<td class="num">{pf}</td><td class="num">{pd}</td></tr>'
        )
    rows.append("</table>")
    rows.append(
        f'<p class="notes">{w}x{h} on {_e(table1["model"])}, {table1["rounds"]} '
        f"interleaved rounds of {table1['frames_per_round']} frames per method, GPU work "
        "only; % difference = median of the per-round paired ratio, IQR its spread. "
        'See <a href="table1.md">table1.md</a>.</p>'
    )
    return "\n".join(rows)


def write_index(path: Path, results: list[FigureResult], meta: dict, table1) -> None:
    passed = sum(r.passed for r in results)
    summary = (
        f"{passed} of {len(results)} figures pass their documented signature. "
        f'Numbers: <a href="metrics.json">metrics.json</a>.'
    )
    info = (
        f"{meta['size']}x{meta['size']} px &middot; {_e(meta['device'])} &middot; "
        f"rendered in {meta['render_seconds']:.1f} s"
    )
    text = Template(TEMPLATE.read_text(encoding="utf-8")).substitute(
        meta=info,
        summary=summary,
        figures="\n".join(_figure_html(r) for r in results),
        table1=_table1_html(table1),
    )
    write_text(path, text)
