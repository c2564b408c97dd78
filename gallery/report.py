"""Gallery outputs: figure images and textures, ``metrics.json``, ``table1.md``, ``index.html``."""

from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from string import Template

import cv2
import numpy as np

from tonekit import io

TEMPLATE = Path(__file__).parent / "template.html"
#: Frames shown side by side in the PNG strip of an animated figure.
STRIP_FRAMES = 6


@dataclass
class ControlResult:
    """A negative control of a figure: its render measured by the figure's signature."""

    control: object  # tonekit.gallery.scene.Control
    images: list[dict] = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    checks: list[dict] = field(default_factory=list)
    seconds: float = 0.0
    error: str | None = None

    @property
    def rejected(self) -> bool:
        """The expectation the control names was measured and failed."""
        return self.error is None and any(
            c["metric"] == self.control.rejected_by and c["value"] is not None and not c["passed"]
            for c in self.checks
        )

    def check(self, metric: str) -> dict | None:
        return next((c for c in self.checks if c["metric"] == metric), None)

    def to_json(self) -> dict:
        c = self.control
        return {
            "name": c.name,
            "label": c.label,
            "rejected_by": c.rejected_by,
            "why": c.why,
            "rejected": self.rejected,
            "failed": [x["metric"] for x in self.checks if not x["passed"]],
            "images": self.images,
            "seconds": round(self.seconds, 3),
            "metrics": {k: _num(v) for k, v in self.metrics.items()},
            "checks": self.checks,
            "error": self.error,
        }


@dataclass
class FigureResult:
    """What one figure produced: files, values, checks and its negative controls."""

    scene: object  # tonekit.gallery.scene.Scene
    images: list[dict] = field(default_factory=list)  # {"file", "label", "animated"}
    texture: str | None = None
    texture_frame: int | None = None  # the frame shown, for an animated texture
    texture_tam: bool = False  # the texture is a tonal art map (a sheet of its levels)
    metrics: dict = field(default_factory=dict)
    checks: list[dict] = field(default_factory=list)
    controls: list[ControlResult] = field(default_factory=list)
    seconds: float = 0.0
    error: str | None = None

    @property
    def accepted(self) -> bool:
        """The figure's own render meets every expectation."""
        return self.error is None and all(c["passed"] for c in self.checks)

    @property
    def controls_rejected(self) -> bool:
        return all(c.rejected for c in self.controls)

    @property
    def passed(self) -> bool:
        """Accepted, and every negative control rejected (the checks can tell)."""
        return self.accepted and self.controls_rejected

    def to_json(self) -> dict:
        s = self.scene
        return {
            "title": s.title,
            "paper": s.paper,
            "preset": s.preset,
            "model": s.model,
            "world": s.world,
            "caption": s.caption,
            "notes": s.notes,
            "images": self.images,
            "texture": self.texture,
            "texture_frame": self.texture_frame,
            "seconds": round(self.seconds, 3),
            "metrics": {k: _num(v) for k, v in self.metrics.items()},
            "checks": self.checks,
            "accepted": self.accepted,
            "controls": [c.to_json() for c in self.controls],
            "controls_rejected": self.controls_rejected,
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


def _write_renders(renders: dict, stem: str, out: Path, *, gif: bool) -> list[dict]:
    """Write the shown renders as ``stem.png`` (one) or ``stem_NAME.png``; an animated
    render as ``.gif`` (when ``gif``) plus a ``_strip.png`` of evenly spaced frames."""
    shown = [r for r in renders.values() if r.spec.show]
    images = []
    for r in shown:
        name = stem if len(shown) == 1 else f"{stem}_{r.spec.name}"
        label = r.spec.label or r.spec.name
        if len(r.frames) > 1:
            bg = r.settings.look.background
            frames = np.stack([_opaque(f.color, bg) for f in r.frames])
            pick = np.linspace(0, len(frames) - 1, min(STRIP_FRAMES, len(frames))).round()
            strip = np.concatenate([frames[int(i)] for i in pick], axis=1)
            io.write_image(out / f"{name}_strip.png", strip)
            entry = {
                "file": f"{name}_strip.png",
                "strip": f"{name}_strip.png",
                "label": label,
                "animated": True,
                "frames": len(frames),
            }
            if gif:
                io.write_frames(out / f"{name}.gif", frames, fps=r.settings.fps)
                entry["file"] = f"{name}.gif"
            images.append(entry)
        else:
            io.write_image(out / f"{name}.png", r.frame.color)
            images.append({"file": f"{name}.png", "label": label, "animated": False})
    return images


def showcase_frame(texture: np.ndarray) -> int:
    """The frame of an animated tone texture to show: the one with the most structure
    (largest spread of alpha and of visible luma). A dissolve starts fully clear, so its
    first frame is blank; a still texture is frame 0."""
    if texture.ndim == 3:
        return 0
    alpha = texture[..., 3]
    luma = texture[..., :3] @ np.asarray([0.2126, 0.7152, 0.0722], np.float32)
    spread = alpha.std(axis=(1, 2)) + (luma * alpha).std(axis=(1, 2))
    return int(np.argmax(spread))


def world_sheet(loaded, width: int = 256) -> np.ndarray:
    """The textures of a scene's objects, one above the other in ``[[objects]]`` order, each
    ``width`` wide (an art map as :func:`tam_sheet`, an animated texture's first frame)."""

    rows = []
    for obj in loaded.objects:
        tex = obj.parts[0].texture
        img = tam_sheet(tex) if hasattr(tex, "mips") else np.asarray(tex)
        img = img if img.ndim == 3 else img[0]
        h = max(8, round(img.shape[0] * width / img.shape[1]))
        rows.append(cv2.resize(np.ascontiguousarray(img, np.float32), (width, h)))
    return np.clip(np.concatenate(rows, axis=0), 0.0, 1.0)


def tam_sheet(tam) -> np.ndarray:
    """A tonal art map as one image: its finest levels side by side, darkest (x = 0) on the
    left as in a tone texture, and its detail rows down (row 0, full detail, at the top)."""
    full = tam.mips[0]  # (V, L, H, W, 4)
    rows = [np.concatenate(list(row[::-1]), axis=1) for row in full]
    return np.concatenate(rows, axis=0)


def write_figure_files(result: FigureResult, renders: dict, out: Path) -> None:
    """Write the figure's images (PNG or GIF + PNG strip) and its tone texture (PNG)."""
    fid = result.scene.id
    result.images = _write_renders(renders, fid, out, gif=True)
    main = next(iter(renders.values()))
    if main.texture is None:  # a world: each object's look, side by side
        io.write_image(out / f"{fid}_texture.png", world_sheet(main.extra["loaded"]))
        result.texture = f"{fid}_texture.png"
        return
    if hasattr(main.texture, "mips"):  # a tonal art map (tonekit.renderer.TonalArtMap)
        io.write_image(out / f"{fid}_texture.png", tam_sheet(main.texture))
        result.texture = f"{fid}_texture.png"
        result.texture_tam = True
        return
    k = showcase_frame(main.texture)
    tex = main.texture if main.texture.ndim == 3 else main.texture[k]
    io.write_image(out / f"{fid}_texture.png", tex)
    result.texture = f"{fid}_texture.png"
    result.texture_frame = k if main.texture.ndim == 4 else None


def write_control_files(result: ControlResult, fid: str, renders: dict, out: Path) -> None:
    """Write a negative control's images: ``FIG_control_NAME[_RENDER].png`` (strips when
    animated)."""
    result.images = _write_renders(renders, f"{fid}_control_{result.control.name}", out, gif=False)


def write_metrics(path: Path, results: list[FigureResult], meta: dict, table1) -> None:
    doc = dict(meta)
    doc["passed"] = all(r.passed for r in results)
    doc["figures"] = {r.scene.id: r.to_json() for r in results}
    if table1 is not None:
        doc["table1"] = {k: v for k, v in table1.items() if k != "rows"} | {
            "rows": [row.to_json() for row in table1["rows"]]
        }
    with io.atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def write_text(path: Path, text: str) -> None:
    with io.atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")


# ------------------------------------------------------------------ html
def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _thumb(img: dict, cls: str = "render") -> str:
    """A thumbnail that links to the full-size file."""
    extra = f" ({img['frames']} frames)" if img.get("animated") else ""
    return (
        f'<figure><a href="{_e(img["file"])}"><img class="{cls} checker" '
        f'src="{_e(img["file"])}" alt="{_e(img["label"])}"></a>'
        f"<figcaption>{_e(img['label'])}{_e(extra)}</figcaption></figure>"
    )


def _strips(images: list[dict]) -> list[str]:
    out = []
    for img in images:
        if img.get("strip") and img["strip"] != img["file"]:
            out.append(
                f'<figure><a href="{_e(img["strip"])}"><img class="strip checker" '
                f'src="{_e(img["strip"])}" alt="frames"></a><figcaption>'
                f"{_e(img['label'])}: evenly spaced frames</figcaption></figure>"
            )
    return out


def _value(c: dict) -> str:
    return "n/a" if c["value"] is None else f"{c['value']:.4g}"


def _checks_table(checks: list[dict], metrics: dict, *, highlight: str | None = None) -> str:
    parts = [
        "<table><tr><th>signature value</th><th>measured</th><th>expected</th>"
        "<th></th><th>meaning</th></tr>"
    ]
    for c in checks:
        cls = "pass" if c["passed"] else "fail"
        mark = ' class="key"' if c["metric"] == highlight else ""
        parts.append(
            f'<tr{mark}><td><code>{_e(c["metric"])}</code></td><td class="num">{_value(c)}</td>'
            f'<td>{_e(c["expect"])}</td><td class="{cls}">'
            f"{'pass' if c['passed'] else 'FAIL'}</td>"
            f'<td class="why">{_e(c["why"])}</td></tr>'
        )
    checked = {c["metric"] for c in checks}
    other = {k: v for k, v in metrics.items() if k not in checked}
    if other:
        vals = ", ".join(f"{_e(k)} = {float(v):.4g}" for k, v in other.items())
        parts.append(f'<tr><td colspan="5" class="why">also measured: {vals}</td></tr>')
    parts.append("</table>")
    return "\n".join(parts)


def _control_html(fid: str, c: ControlResult) -> str:
    ctl = c.control
    yes = c.rejected
    parts = [
        f'<div class="control" id="{_e(fid)}-control-{_e(ctl.name)}">',
        f"<h3>Negative control: {_e(ctl.label)} "
        f'<span class="badge {"pass" if yes else "fail"}">negative control rejected: '
        f"{'yes' if yes else 'NO'}</span></h3>",
        '<div class="row">',
        *[_thumb(img, "render small") for img in c.images],
        "</div>",
    ]
    key = c.check(ctl.rejected_by)
    if c.error:
        parts.append(f'<p class="fail">error: {_e(c.error)}</p>')
    elif key is not None:
        verdict = "rejects it" if yes else "does NOT reject it"
        parts.append(
            f"<p><code>{_e(ctl.rejected_by)}</code> = {_value(key)} (expected "
            f"{_e(key['expect'])}) {verdict}. {_e(ctl.why[:1].upper() + ctl.why[1:])}</p>"
        )
    parts.append(_checks_table(c.checks, c.metrics, highlight=ctl.rejected_by))
    parts.append("</div>")
    return "\n".join(parts)


def _figure_html(r: FigureResult) -> str:
    s = r.scene
    badge = "pass" if r.passed else "fail"
    ctl = ""
    if r.controls:
        ctl = (
            f'<span class="badge {"pass" if r.controls_rejected else "fail"}">'
            f"negative control rejected: {'yes' if r.controls_rejected else 'NO'}</span>"
        )
    parts = [
        f'<div class="fig" id="{_e(s.id)}">',
        f'<h2><a class="anchor" href="#{_e(s.id)}" title="link to this figure">{_e(s.id)}</a>: '
        f'{_e(s.title)}<span class="badge {badge}">'
        f"{'PASS' if r.passed else 'FAIL'}</span>{ctl}{_BACK}</h2>",
        f'<div class="ref">{_e(s.paper)} &middot; '
        + (
            f"scene <code>{_e(Path(s.world).name)}</code>"
            if s.world
            else f"preset <code>{_e(s.preset)}</code> &middot; {_e(s.model or 'preset model')}"
        )
        + f" &middot; {r.seconds:.2f} s</div>",
        '<div class="row">',
        *[_thumb(img) for img in r.images],
    ]
    if r.texture:
        which = "" if r.texture_frame is None else f" (frame {r.texture_frame} of the animation)"
        if r.texture_tam:
            which = " (a tonal art map: one tile per tone level, sampled on the surface)"
        parts.append(
            f'<figure><a href="{_e(r.texture)}"><img class="tex checker" '
            f'src="{_e(r.texture)}" alt="tone texture"></a>'
            f"<figcaption>tone texture{_e(which)}: x (unlit &rarr; lit) across, detail D "
            "(1 at the top &rarr; 0 at the bottom) down</figcaption></figure>"
        )
    parts.append("</div>")
    parts.extend(_strips(r.images))
    parts.append(f'<p class="caption"><b>Paper:</b> {_e(s.caption)}</p>')
    if s.notes:
        parts.append(f'<p class="notes"><b>Here:</b> {_e(s.notes)}</p>')
    if r.error:
        parts.append(f'<p class="fail">error: {_e(r.error)}</p>')
    parts.append(_checks_table(r.checks, r.metrics))
    parts.extend(_control_html(s.id, c) for c in r.controls)
    parts.append("</div>")
    return "\n".join(parts)


#: The link from every section back to the table of contents.
_BACK = '<a class="back" href="#contents" title="back to the contents">contents &uarr;</a>'
#: The heading of the Table 1 section, also its entry in the contents.
TABLE1_TITLE = "Table 1: frames per second of each method vs base X-Toon"


def _toc_html(results: list[FigureResult]) -> str:
    """The table of contents: one link per figure (its anchor), in page order, then Table 1."""
    items = []
    for r in results:
        s, badge = r.scene, "pass" if r.passed else "fail"
        items.append(
            f'<li><a href="#{_e(s.id)}"><span class="fid">{_e(s.id)}</span> {_e(s.title)}'
            f'<span class="badge {badge}">{"PASS" if r.passed else "FAIL"}</span></a></li>'
        )
    items.append(f'<li><a href="#table1">{_e(TABLE1_TITLE)}</a></li>')
    return (
        '<nav class="toc" id="contents" aria-label="contents"><h2>Contents</h2>\n<ol>\n'
        + "\n".join(items)
        + "\n</ol></nav>"
    )


def _table1_html(table1) -> str:
    if table1 is None:
        return "<p>Not measured in this run (<code>--no-table1</code>).</p>"
    w, h = table1["size"]
    rows = [
        "<table><tr><th>Method</th><th>FPS (median)</th><th>FPS (max)</th>"
        "<th>% difference</th><th>IQR</th><th>paper FPS</th><th>paper % difference</th>"
        "<th>verdict</th></tr>"
    ]
    for r in table1["rows"]:
        diff = "-" if r.diff_percent is None else f"{r.diff_percent:+.2f}"
        iqr = "-" if r.diff_iqr is None else f"{r.diff_iqr:.2f}"
        pf = "-" if r.paper_fps is None else f"{r.paper_fps:g}"
        pd = "-" if r.paper_diff is None else f"{r.paper_diff:+.2f}"
        cls = ' class="flag"' if r.flagged else ""
        rows.append(
            f'<tr{cls}><td>{_e(r.name)}</td><td class="num">{r.fps_median:.1f}</td>'
            f'<td class="num">{r.fps_max:.1f}</td><td class="num">{diff}</td>'
            f'<td class="num">{iqr}</td>'
            f'<td class="num">{pf}</td><td class="num">{pd}</td>'
            f"<td>{_e(r.verdict())}</td></tr>"
        )
    rows.append("</table>")
    rows.append(
        f'<p class="notes">{w}x{h} on {_e(table1["model"])}, {table1["rounds"]} '
        f"interleaved rounds of {table1['frames_per_round']} frames per method, GPU work "
        "only; % difference = median of the per-round paired ratio, IQR its spread. "
        "<i>Significant</i>: 0 lies outside the IQR of the per-round differences; "
        "<i>far from the paper</i>: so does the paper's % difference. Highlighted rows are "
        "both. Table 1 is a timing table, not a figure: it has no expectation, so no "
        'negative control. See <a href="table1.md">table1.md</a>.</p>'
    )
    return "\n".join(rows)


def write_index(path: Path, results: list[FigureResult], meta: dict, table1) -> None:
    accepted = sum(r.accepted for r in results)
    controls = [c for r in results for c in r.controls]
    rejected = sum(c.rejected for c in controls)
    summary = (
        f"{accepted} of {len(results)} figures meet their documented signature; "
        f"{rejected} of {len(controls)} negative controls (deliberately wrong renders of the "
        f"same scenes) are rejected by it. "
        f'Numbers: <a href="metrics.json">metrics.json</a>.'
    )
    info = (
        f"{meta['size']}x{meta['size']} px &middot; {_e(meta['device'])} &middot; "
        f"rendered in {meta['render_seconds']:.1f} s"
    )
    text = Template(TEMPLATE.read_text(encoding="utf-8")).substitute(
        meta=info,
        summary=summary,
        toc=_toc_html(results),
        table1_title=_e(TABLE1_TITLE),
        back=_BACK,
        figures="\n".join(_figure_html(r) for r in results),
        table1=_table1_html(table1),
    )
    write_text(path, text)
