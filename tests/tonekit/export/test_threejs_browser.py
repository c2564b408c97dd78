"""The three.js target in a real browser: Debian's chromium, headless, software WebGL 2.

Each look is exported with three.js bundled (so the page loads nothing from outside the
local server), opened at the exported size, and its canvas compared with tonekit's own
render of the same scene. Run alone with ``pytest -m browser``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from export_helpers import (  # noqa: E402
    LOOKS,
    MEAN_MAX,
    P99_MAX,
    difference,
    interior,
    record,
    reference,
    scene_for,
    side_by_side,
)

from tonekit.export import preview  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.gl]

ARTIFACTS = Path(__file__).resolve().parents[3] / "out" / "test-artifacts" / "export"
SIZE = (256, 256)


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """(root folder, base URL) of a local HTTP server."""
    root = tmp_path_factory.mktemp("threejs")
    with preview.serve(root) as base:
        yield root, base


@pytest.fixture(scope="module")
def browser():
    pytest.importorskip("playwright.sync_api", reason="pip install '.[browser]'")
    if not preview.CHROMIUM.exists():
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    with preview.chromium() as b:
        yield b


@pytest.fixture(scope="module")
def exported(served):
    from tonekit.export import export_scene

    root, base = served
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    out = {}
    for name in LOOKS:
        scene = scene_for(name, size=SIZE)
        export_scene(scene, root / name, target="threejs", bundle_three=True)
        out[name] = (scene, f"{base}/{name}/index.html")
    return out


@pytest.mark.parametrize("name", list(LOOKS))
def test_threejs_page_draws_tonekits_frame(browser, exported, served, name):
    scene, url = exported[name]
    page, log = preview.open_page(browser, url, scene.size)
    try:
        assert page.title() == "tonekit:ready", page.inner_text("body")
        assert not log.errors, log.errors
        assert not log.failed, log.failed
        local = (served[1], "blob:" + served[1], "data:")  # GLTFLoader's embedded images
        outside = [u for u in log.requests if not u.startswith(local)]
        assert not outside, f"the bundled page loaded from outside: {outside}"
        # The canvas is the page: no margin, no scrollbars.
        box = page.locator("canvas").bounding_box()
        assert (box["x"], box["y"], box["width"], box["height"]) == (0, 0, *scene.size)
        scroll = page.evaluate("[document.documentElement.scrollWidth, "
                               "document.documentElement.scrollHeight]")  # fmt: skip
        assert tuple(scroll) == scene.size
        image = preview.canvas_image(page)
    finally:
        page.close()
    ref, coverage = reference(scene)
    stats = difference(image, ref, interior(coverage))
    side_by_side(ARTIFACTS / f"threejs_{name}.png", image, ref)
    record(ARTIFACTS / "threejs_stats.json", name, stats)
    assert stats["mean"] <= MEAN_MAX and stats["p99"] <= P99_MAX, stats


def test_js_light_uniforms_match_look_json(browser, exported):
    """look.js's setLights computes the light uniforms tonekit wrote (one rule, two
    languages: this keeps them equal)."""
    scene, url = exported["light_direction"]
    page, _ = preview.open_page(browser, url, scene.size)
    try:
        got = page.evaluate(
            """async () => {
                const { lightUniforms } = await import("./look.js");
                const s = await (await fetch("scene.json")).json();
                return lightUniforms(s.lights);
            }"""
        )
        look = page.evaluate("async () => (await (await fetch('look.json')).json()).uniforms")
    finally:
        page.close()
    for name in ("u_ld_sum", "u_ld_count"):
        np.testing.assert_allclose(got[name], look[name]["value"], rtol=1e-6, atol=1e-9)
    assert got["u_key_light"][3] == 1.0  # point lights: w = 1


def test_js_oit_depth_matches_look_json(browser, exported):
    """look.js follows the camera with layered alpha's depth range by the rule tonekit
    wrote it with (renderer/uniforms.py)."""
    scene, url = exported["hologram_layered"]
    page, _ = preview.open_page(browser, url, scene.size)
    try:
        got, want = page.evaluate(
            """async () => {
                const { oitDepth } = await import("./look.js");
                const look = await (await fetch("look.json")).json();
                const u = look.uniforms;
                return [oitDepth(look.bounds, u.u_eye.value, u.u_forward.value),
                        u.u_oit_depth.value];
            }"""
        )
    finally:
        page.close()
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_interactive_page_redraws_when_the_key_light_moves(browser, exported):
    scene, url = exported["classic_toon"]
    page, log = preview.open_page(browser, url + "?interactive=1", scene.size)
    try:
        before = page.evaluate("window.tonekit.redraws")
        first = preview.canvas_image(page)
        page.keyboard.down("Shift")
        page.mouse.move(30, 30)
        page.mouse.down()
        page.mouse.move(220, 200, steps=4)
        page.mouse.up()
        page.keyboard.up("Shift")
        page.wait_for_function(f"window.tonekit.redraws > {before}")
        second = preview.canvas_image(page)
        key = np.array(page.evaluate("window.tonekit.lights()[0].vector"))
        cam = page.evaluate("window.tonekit.camera()")
    finally:
        page.close()
    assert not log.errors, log.errors
    assert np.abs(first - second).max() > 0.1, "moving the key light changed nothing"
    f = np.subtract(cam["target"], cam["eye"])
    right = np.cross(f, cam["up"])
    up = np.cross(right, f)
    # the light followed the pointer to the lower right of the view
    assert key @ right > 0 and key @ up < 0, (key, right, up)
