"""The gallery end to end at the CI size: every figure's signature accepts the figure and
rejects its negative controls; the outputs are the renders and the page shows them.

One run of the whole gallery at 256 px (figures, their negative controls and Table 1) is
shared by the tests of this module. Below that size, the texture-space effects (hologram
noise, stipple dots, hatching strokes) fall under a pixel and their signatures fade: the
hologram's high-frequency ratio is 1.3 at 128 px, 2.1 at 256 px, 3.7 at 512 px
(expected: >= 2).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tonekit.gallery import load_scene, run_gallery, scene_names

pytestmark = pytest.mark.gl

CI_SIZE = 256
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def gallery_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("gallery")
    summary = run_gallery(out=out, size=CI_SIZE, table1=True, progress=False)
    return out, summary


@pytest.fixture(scope="module")
def results(gallery_out):
    return {r.scene.id: r for r in gallery_out[1].results}


@pytest.mark.parametrize("fid", scene_names())
def test_signature_accepts_the_figure_and_rejects_its_controls(results, fid):
    r = results[fid]
    failed = [c for c in r.checks if not c["passed"]]
    assert r.error is None and not failed, (r.error, failed)
    assert r.controls, f"{fid} has no negative control"
    for c in r.controls:
        key = c.check(c.control.rejected_by)
        assert c.error is None, (c.control.name, c.error)
        assert key is not None and key["value"] is not None, (c.control.name, c.checks)
        assert not key["passed"], (
            f"{fid}: negative control {c.control.name!r} is not rejected: "
            f"{key['metric']} = {key['value']} meets {key['expect']}"
        )
        assert c.rejected
    assert r.passed


def test_summary_and_metrics_json_agree_with_the_results(gallery_out, results):
    out, summary = gallery_out
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["size"] == CI_SIZE and doc["passed"] is summary.passed is True
    assert sorted(doc["figures"]) == scene_names()
    for fid, fig in doc["figures"].items():
        r = results[fid]
        assert {c["metric"]: c["value"] for c in fig["checks"]} == {
            c["metric"]: c["value"] for c in r.checks
        }
        assert [c["name"] for c in fig["controls"]] == [c.name for c in r.scene.controls]
        for c, res in zip(fig["controls"], r.controls, strict=True):
            assert c["rejected"] is True and c["rejected_by"] in c["failed"]
            key = next(x for x in c["checks"] if x["metric"] == c["rejected_by"])
            assert key["value"] == res.check(c["rejected_by"])["value"]
    n = sum(len(r.controls) for r in summary.results)
    assert f"{n}/{n} negative controls rejected" in summary.text()


def _model_share(path: Path, background) -> float:
    """Share of pixels that are not the flat backdrop of the image."""
    from tonekit import io

    img = io.read_image(path)
    bg = np.asarray(background, np.float32)
    if bg[3] == 0.0:  # transparent backdrop: the model is what has alpha
        return float((img[..., 3] > 0.02).mean())
    return float((np.abs(img[..., :3] - bg[:3]).max(axis=-1) > 0.02).mean())


def test_images_show_the_model_and_controls_differ_from_the_figure(gallery_out, results):
    from tonekit import io
    from tonekit.presets import load_preset

    out, _ = gallery_out
    for fid, r in results.items():
        if r.scene.world:  # a scene file of several objects: its own background
            from tonekit.scenes import load_scene_file

            bg = load_scene_file(r.scene.world).render.background
        else:
            bg = load_preset(r.scene.preset_ref()).look().background
        # a scene that shades passes renders at the passes' size, and shows their beauty pass
        size = (192, 256) if r.scene.passes else (CI_SIZE, CI_SIZE)
        shaded = [img for img in r.images if not img["file"].endswith("_beauty.png")]
        for img in r.images:
            if img.get("animated"):
                continue
            assert io.read_image(out / img["file"]).shape[:2] == size
            if not r.scene.passes:
                assert 0.03 < _model_share(out / img["file"], bg) < 0.97, (fid, img["file"])
        for c in r.controls:
            assert len(c.images) == len(shaded), (fid, c.control.name)
            change = []
            for img, real in zip(c.images, shaded, strict=True):
                a = io.read_image(out / img["file"])
                b = io.read_image(out / (real["strip"] if real.get("animated") else real["file"]))
                assert a.shape == b.shape
                change.append(float(np.abs(a - b).mean()))
            # a control is a different picture of the same scene (in the render it changes)
            assert max(change) > 1e-3, (fid, c.control.name, change)


def test_animations_have_the_preset_frame_count_and_move(gallery_out, results):
    from tonekit.gallery.render import scene_preset

    from tonekit import io

    out, _ = gallery_out
    for fid in ("fig19", "fig20", "tam_light"):
        frames = io.read_frames(out / f"{fid}.gif")
        assert frames.shape[0] == scene_preset(results[fid].scene).frames
        assert frames.shape[1:3] == (CI_SIZE, CI_SIZE)
        change = [np.abs(frames[k + 1] - frames[k]).mean() for k in range(len(frames) - 1)]
        assert min(change) > 0.0, f"{fid}: two consecutive frames are identical"


def test_texture_thumbnails_are_not_empty(gallery_out, results):
    from tonekit import io

    out, _ = gallery_out
    for fid, r in results.items():
        tex = io.read_image(out / r.texture)
        visible = tex[..., 3] > 0.05
        assert visible.mean() > 0.05, f"{fid}: texture thumbnail is (almost) transparent"
        assert tex[..., :4][visible].std() > 0.02, f"{fid}: texture thumbnail is one flat colour"
    # the dissolve starts fully clear: its thumbnail is a later frame, half covered
    assert results["fig19"].texture_frame not in (None, 0)
    alpha = io.read_image(out / results["fig19"].texture)[..., 3]
    assert 0.2 < (alpha > 0.5).mean() < 0.8


def test_index_html_is_offline_links_full_size_images_and_reports_controls(gallery_out, results):
    out, _ = gallery_out
    html = (out / "index.html").read_text()
    assert "http://" not in html and "https://" not in html and "<link" not in html
    refs = re.findall(r'(?:src|href)="([^"#]+)"', html)
    assert refs
    for ref in refs:
        assert not ref.startswith("/"), ref
        assert (out / ref).is_file(), ref
    # every thumbnail is a link to its full-size file
    imgs = re.findall(r'<a href="([^"]+)"><img [^>]*src="([^"]+)"', html)
    assert len(imgs) == html.count("<img "), "an image without a link to its file"
    assert all(href == src for href, src in imgs)
    for fid in scene_names():
        assert f'id="{fid}"' in html
    n = sum(len(r.controls) for r in results.values())
    assert html.count("negative control rejected: yes") == n + len(results)  # + per figure
    assert "negative control rejected: NO" not in html
    assert "light_direction_normal" in html  # the Eq. 2 reading is stated


def test_table1_marks_significant_rows_far_from_the_paper(gallery_out):
    from tonekit.gallery.table1 import load_table_spec

    out, summary = gallery_out
    rows = summary.table1["rows"]
    assert [r.name for r in rows] == [m["name"] for m in load_table_spec()["methods"]]
    assert rows[0].significant is None and all(r.fps_median > 0 for r in rows)
    doc = json.loads((out / "metrics.json").read_text())["table1"]["rows"]
    text = (out / "table1.md").read_text()
    body = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(body) == len(rows) + 1  # header + one line per method
    for row, j, line in zip(rows, doc, body[1:], strict=True):
        if row.significant is not None:
            assert row.diff_q1 <= row.diff_percent <= row.diff_q3
            assert j["significant"] == (row.diff_q1 > 0 or row.diff_q3 < 0)
        assert j["flagged"] == row.flagged
        assert line.startswith(f"| **{row.name}** |") == row.flagged
        assert line.rstrip().endswith(f"| {row.verdict()} |")


def test_a_control_that_changes_nothing_that_matters_fails_the_figure(tmp_path):
    """The gallery does not just report controls: one its signature accepts fails the run."""
    from tonekit.gallery.render import ModelCache
    from tonekit.gallery.run import run_scene
    from tonekit.renderer import Renderer

    text = (ROOT / "gallery" / "scenes" / "fig09.toml").read_text()
    text += """
[[controls]]
name = "recoloured"
label = "only the colours change: the alpha is still about 0.5"
overrides = { "texture.params.light" = [0.9, 0.6, 0.6] }
rejected_by = "alpha_mean"
"""
    path = tmp_path / "fig09.toml"
    path.write_text(text)
    scene = load_scene(path)
    with Renderer(size=(64, 64)) as r:
        res = run_scene(scene, r, ModelCache(), tmp_path)
    assert res.accepted
    opaque, recoloured = res.controls
    assert opaque.rejected and not recoloured.rejected
    assert not res.passed
    assert (tmp_path / "fig09_control_recoloured.png").is_file()


def test_cli_only_one_figure(tmp_path):
    from click.testing import CliRunner

    from tonekit.cli import cli

    out = tmp_path / "tmp"
    res = CliRunner().invoke(
        cli,
        ["gallery", "--only", "fig01", "--size", "64", "--out", str(out), "--quiet", "--no-table1"],
    )
    assert res.exit_code == 0, res.output
    assert "fig01  pass" in res.output and "1/1 negative controls rejected" in res.output
    doc = json.loads((out / "metrics.json").read_text())
    assert list(doc["figures"]) == ["fig01"]


def test_cli_unknown_figure_is_a_clean_error(tmp_path):
    from click.testing import CliRunner

    from tonekit.cli import cli

    res = CliRunner().invoke(cli, ["gallery", "--only", "fig1", "--out", str(tmp_path)])
    assert res.exit_code == 2  # an unknown name on the command line is bad usage
    assert "unknown figure 'fig1'; did you mean" in res.output and "Traceback" not in res.output
    assert not any(tmp_path.iterdir())  # refused before any work


def test_reproduce_script_runs(tmp_path):
    out = tmp_path / "g"
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "gallery" / "reproduce.py"),
            "--only",
            "fig13",
            "--size",
            "64",
            "--out",
            str(out),
            "--quiet",
            "--no-table1",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "metrics.json").read_text())
    assert list(doc["figures"]) == ["fig13"] and doc["passed"] is True
