"""The gallery end to end at the CI size: every figure's signature holds, outputs are complete.

One run of the whole gallery at 256 px is shared by the tests of this module (about 4 s).
Below that, the texture-space effects (hologram noise, stipple dots, hatching strokes) fall
under a pixel and their signatures fade: the hologram's high-frequency ratio is 1.3 at
128 px, 2.1 at 256 px, 3.7 at 512 px (expected: >= 2).
"""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from gallery import load_scene, run_gallery, scene_names

pytestmark = pytest.mark.gl

CI_SIZE = 256
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def gallery_out(tmp_path_factory):
    from renderer import RendererError

    out = tmp_path_factory.mktemp("gallery")
    try:
        summary = run_gallery(out=out, size=CI_SIZE, table1=True, progress=False)
    except RendererError as exc:
        pytest.skip(f"no OpenGL context: {exc}")
    return out, summary


def test_every_signature_holds_at_ci_size(gallery_out):
    _, summary = gallery_out
    failed = {
        r.scene.id: [c for c in r.checks if not c["passed"]] or r.error
        for r in summary.results
        if not r.passed
    }
    assert not failed, failed


def test_metrics_json(gallery_out):
    out, _ = gallery_out
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["size"] == CI_SIZE and doc["passed"] is True
    assert sorted(doc["figures"]) == scene_names()
    fig11 = doc["figures"]["fig11"]
    assert fig11["metrics"]["leak_fraction_naive"] > fig11["metrics"]["leak_fraction_front"]
    for fid, fig in doc["figures"].items():
        assert fig["checks"], fid
        for c in fig["checks"]:
            assert {"metric", "value", "expect", "passed", "why"} <= set(c)
    rows = doc["table1"]["rows"]
    assert rows[0]["name"] == "Original X-Toon" and rows[0]["diff_percent"] is None
    assert all(r["fps_median"] > 0 for r in rows)


def test_images_textures_and_animations_are_written(gallery_out):
    from tonekit import io

    out, summary = gallery_out
    for r in summary.results:
        assert (out / r.texture).is_file()
        for img in r.images:
            assert (out / img["file"]).is_file(), img
    assert (out / "fig08_off.png").is_file() and (out / "fig08_on.png").is_file()
    assert (out / "fig11_naive.png").is_file() and (out / "fig11_front.png").is_file()
    frames = io.read_frames(out / "fig19.gif")
    assert frames.shape[0] == 24 and frames.shape[1:3] == (CI_SIZE, CI_SIZE)
    assert io.read_image(out / "fig01.png").shape == (CI_SIZE, CI_SIZE, 4)


def test_index_html_is_offline(gallery_out):
    out, _ = gallery_out
    html = (out / "index.html").read_text()
    assert "http://" not in html and "https://" not in html and "<link" not in html
    refs = re.findall(r'(?:src|href)="([^"#]+)"', html)
    assert refs
    for ref in refs:
        assert not ref.startswith("/"), ref
        assert (out / ref).is_file(), ref
    for fid in scene_names():
        assert f'id="{fid}"' in html
    assert "light_direction_normal" in html  # the Eq. 2 reading is stated


def test_table1_markdown(gallery_out):
    out, _ = gallery_out
    text = (out / "table1.md").read_text()
    for name in ("Original X-Toon", "Light Direction", "Angle", "Texture Blending", "Transparency"):
        assert name in text
    assert "| % difference |" in text.replace("% difference | IQR", "% difference |")


def test_a_signature_fails_without_its_effect(tmp_path):
    """The checks can fail: fig08 with blending off in both renders, fig11 without leakage."""
    from gallery.render import ModelCache, render_scene
    from gallery.report import check_expectations
    from gallery.signatures import SIGNATURES
    from renderer import Renderer

    models = ModelCache()
    with Renderer(size=(96, 96)) as r:
        s = load_scene("fig08")
        s = dataclasses.replace(s, overrides={"look.blend": False})
        m = SIGNATURES[s.signature](render_scene(s, r, models), **s.signature_params)
        failed = {c["metric"] for c in check_expectations(s, m) if not c["passed"]}
        assert {"chroma_ratio_on", "rho_lum_model_on"} <= failed
        s = load_scene("fig11")
        renders = [
            dataclasses.replace(x, overrides={"look.alpha": "front"}) if x.name == "naive" else x
            for x in s.renders
        ]
        s = dataclasses.replace(s, renders=tuple(renders))
        m = SIGNATURES[s.signature](render_scene(s, r, models), **s.signature_params)
        failed = {c["metric"] for c in check_expectations(s, m) if not c["passed"]}
        assert failed == {"leak_fraction_naive"}


def test_cli_only_one_figure(tmp_path):
    from click.testing import CliRunner

    from tonekit.cli import cli

    out = tmp_path / "tmp"
    res = CliRunner().invoke(
        cli,
        ["gallery", "--only", "fig01", "--size", "64", "--out", str(out), "--quiet", "--no-table1"],
    )
    assert res.exit_code == 0, res.output
    assert "fig01  pass" in res.output
    doc = json.loads((out / "metrics.json").read_text())
    assert list(doc["figures"]) == ["fig01"]
    assert (out / "index.html").is_file() and (out / "fig01.png").is_file()


def test_cli_unknown_figure_is_a_clean_error(tmp_path):
    from click.testing import CliRunner

    from tonekit.cli import cli

    res = CliRunner().invoke(cli, ["gallery", "--only", "fig1", "--out", str(tmp_path)])
    assert res.exit_code == 1
    assert "unknown figure 'fig1'" in res.output and "Traceback" not in res.output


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
    assert (out / "metrics.json").is_file() and (out / "fig13.png").is_file()
