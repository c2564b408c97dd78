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
    out["__root__"] = root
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


#: How much farther from the model the user's camera is than the export's.
FARTHER = 1.8


def _moved_camera(scene, factor: float):
    """The scene's camera moved ``factor`` times farther from its target (the model's
    centre), along the same line: tonekit's camera there, with tonekit's automatic clip
    planes (what the page computes for a scene.json camera without near / far)."""
    from tonekit.scene import frame_camera

    cam = scene.camera
    eye = np.asarray(cam.target) + factor * (np.asarray(cam.eye) - np.asarray(cam.target))
    return frame_camera(scene.bounds, scene.size, eye=tuple(eye), target=cam.target,
                        up=cam.up, fov=cam.fov)  # fmt: skip


def test_page_with_its_camera_moved_farther_matches_tonekit_there(browser, served):
    """A user's own camera 1.8 times farther away, with no near / far in scene.json: the
    page refits the automatic depth range and the clip planes by tonekit's rules, so it
    draws what ``tonekit render`` draws at that camera."""
    import dataclasses
    import json

    from tonekit.export import export_scene

    root, base = served
    scene = scene_for("depth_lod", size=SIZE)
    folder = export_scene(scene, root / "moved", target="threejs", bundle_three=True)
    moved = _moved_camera(scene, FARTHER)
    data = json.loads((folder / "scene.json").read_text())
    data["camera"]["eye"] = list(moved.eye)
    del data["camera"]["near"], data["camera"]["far"]
    (folder / "scene.json").write_text(json.dumps(data))
    page, log = preview.open_page(browser, f"{base}/moved/index.html", scene.size)
    try:
        assert page.title() == "tonekit:ready" and not log.errors, log.errors
        image = preview.canvas_image(page)
        clip = page.evaluate("[window.tonekit.camera().near, window.tonekit.camera().far]")
        used = page.evaluate("window.tonekit.look.lastResults.depth_range")
    finally:
        page.close()
    np.testing.assert_allclose(clip, (moved.near, moved.far), rtol=1e-6)
    there = dataclasses.replace(scene, camera=moved)
    ref, coverage = reference(there)
    stats = difference(image, ref, interior(coverage))
    side_by_side(ARTIFACTS / "threejs_moved_camera.png", image, ref)
    record(ARTIFACTS / "threejs_stats.json", "moved_camera_1.8x", stats)
    from tonekit.renderer.plan import FrameContext
    from tonekit.renderer.rules import RULES

    ctx = FrameContext(moved, scene.bounds, tuple(scene.settings.lights[0]), scene.time, SIZE)
    want = RULES["depth_range"](ctx, z_min=None, z_max=None, r=None)
    np.testing.assert_allclose([used["u_z_min"], used["u_log_r"]],
                               [want["u_z_min"], want["u_log_r"]], rtol=1e-9)  # fmt: skip
    assert stats["mean"] <= MEAN_MAX, stats
    assert coverage.sum() < 0.6 * reference(scene)[1].sum()  # it is another frame: smaller


def test_page_with_a_torus_knot_of_another_size_spans_the_full_detail_range(browser, served):
    """The model swapped for a three.js TorusKnotGeometry of another size, farther away: the
    automatic depth range follows the knot's own bounds, so D spans the detail range over
    it and the page draws what tonekit draws of the same knot (with the export's frozen
    range, fitted to Spot, D would sit at its floor)."""
    import dataclasses
    import json

    from tonekit.renderer import Mesh, Renderer

    from tonekit.export import export_scene
    from tonekit.scene import render_scene

    root, base = served
    scene = scene_for("depth_lod", size=SIZE)
    folder = export_scene(scene, root / "knot", target="threejs", bundle_three=True)
    data = json.loads((folder / "scene.json").read_text())
    del data["camera"]["near"], data["camera"]["far"]  # clip planes fitted to the knot
    (folder / "scene.json").write_text(json.dumps(data))
    page, log = preview.open_page(browser, f"{base}/knot/index.html", scene.size)
    try:
        assert page.title() == "tonekit:ready" and not log.errors, log.errors
        got = page.evaluate(
            """() => {
                const { THREE, look, world } = window.tonekit;
                world.clear();
                look.meshes = [];
                // 2.4 times Spot's size, 3 units behind it: about as large on screen
                const knot = new THREE.Mesh(new THREE.TorusKnotGeometry(1.2, 0.38, 200, 32));
                const c = look.lastContext;
                const target = window.tonekit.camera().target;
                knot.position.fromArray(target.map((t, i) => t + 3.0 * c.forward[i]));
                const group = new THREE.Group();
                group.add(knot);
                world.add(group);
                look.apply(group);
                window.tonekit.draw();
                knot.updateMatrixWorld();
                const g = knot.geometry;
                const pos = g.getAttribute("position").clone().applyMatrix4(knot.matrixWorld);
                return { clip: [window.tonekit.camera().near, window.tonekit.camera().far],
                         positions: Array.from(pos.array), normals: Array.from(
                         g.getAttribute("normal").array), indices: Array.from(g.index.array),
                         range: look.lastResults.depth_range, bounds: look.lastContext.bounds };
            }"""
        )
        image = preview.canvas_image(page)
    finally:
        page.close()
    assert not log.errors, log.errors
    knot = Mesh(
        positions=np.reshape(got["positions"], (-1, 3)),
        normals=np.reshape(got["normals"], (-1, 3)),
        indices=np.reshape(got["indices"], (-1, 3)),
    )
    np.testing.assert_allclose(got["bounds"], [knot.positions.min(0), knot.positions.max(0)],
                               rtol=1e-6, atol=1e-6)  # fmt: skip
    from tonekit.scene import frame_camera

    bounds = np.array(got["bounds"])
    cam = scene.camera
    camera = frame_camera(bounds, SIZE, eye=cam.eye, target=cam.target, up=cam.up, fov=cam.fov)
    there = dataclasses.replace(scene, meshes=[knot], bounds=bounds, camera=camera)
    np.testing.assert_allclose(got["clip"], (camera.near, camera.far), rtol=1e-6)
    with Renderer(size=SIZE) as r:
        f = render_scene(r, there, aovs=True)
    cov = f.aovs["coverage"] > 0.5
    stats = difference(image, f.color, interior(cov))
    side_by_side(ARTIFACTS / "threejs_torus_knot.png", image, f.color)
    np.testing.assert_allclose([got["range"]["u_z_min"], got["range"]["u_log_r"]],
                               [f.info["params"]["z_min"], np.log(f.info["params"]["r"])],
                               rtol=1e-6)  # fmt: skip
    look = json.loads((root / "knot" / "look.json").read_text())
    z = f.aovs["depth"][cov]
    frozen = np.clip(1.0 - np.log(z / look["uniforms"]["u_z_min"]["value"])
                     / look["uniforms"]["u_log_r"]["value"], 0.0, 1.0)  # fmt: skip
    live = f.aovs["D"][cov]
    record(ARTIFACTS / "threejs_stats.json", "torus_knot",
           {**stats, "D_min": float(live.min()), "D_max": float(live.max()),
            "frozen_clamped": float(np.mean((frozen <= 0.0) | (frozen >= 1.0)))})  # fmt: skip
    assert stats["mean"] <= MEAN_MAX, stats
    # tonekit's rule: D = 1 at the knot's nearest bounding-box corner, 0 at the farthest;
    # its surface runs over most of that range, clamped nowhere.
    assert live.max() > 0.7 and live.min() < 0.3, (live.min(), live.max())
    assert np.mean((live <= 0.0) | (live >= 1.0)) == 0.0
    assert np.mean((frozen <= 0.0) | (frozen >= 1.0)) > 0.5  # the frozen range: clamped


def test_a_page_opened_from_a_file_says_how_to_serve_its_folder(browser, exported):
    folder = _root(exported) / "classic_toon"
    page = browser.new_page()
    try:
        page.goto((folder / "index.html").as_uri())
        page.wait_for_function("document.title === 'tonekit:error'", timeout=30_000)
        page.wait_for_selector("#tonekit-file-url")
        text = page.inner_text("body")
    finally:
        page.close()
    assert "python3 -m http.server --directory" in text and "http://localhost:8000/" in text
    assert str(folder) in text  # the folder to serve, spelt out


def _root(exported) -> Path:
    return exported["__root__"]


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


# ----------------------------------------------------------------------------- scenes
@pytest.fixture(scope="module")
def exported_scenes(served):
    """scene name -> (loaded scene, page URL): each export checks' scene, for three.js."""
    from export_helpers import SCENES, loaded_scene

    from tonekit.export import export_scene

    root, base = served
    out = {}
    for name in SCENES:
        loaded = loaded_scene(name)
        export_scene(loaded, root / f"scene_{name}", target="threejs", bundle_three=True)
        out[name] = (loaded, f"{base}/scene_{name}/index.html")
    return out


@pytest.mark.parametrize("name", ["spot_bunny", "point_front"])
def test_a_scene_in_chromium_matches_tonekit_render(browser, exported_scenes, name):
    """Every object with its own material (program, tone texture or art map, transform),
    the plan's shadow passes writing the shadow maps that the next passes sample, their
    uniforms the plan's rules evaluated live by look.js from three.js's lights and the
    meshes' bounds: the page draws tonekit's frame of the scene."""
    from export_helpers import scene_reference

    loaded, url = exported_scenes[name]
    page, log = preview.open_page(browser, url, loaded.size)
    try:
        assert page.title() == "tonekit:ready", page.inner_text("body")
        assert not log.errors, log.errors
        image = preview.canvas_image(page)
        live = page.evaluate("""() => {
            const look = window.tonekit.look;
            return { results: look.lastResults, parts: look.parts,
                     meshes: look.meshes.map((m) => m.userData.tonekitPart) };
        }""")
    finally:
        page.close()
    ref, coverage = scene_reference(loaded)
    stats = difference(image, ref, interior(coverage))
    side_by_side(ARTIFACTS / f"threejs_scene_{name}.png", image, ref)
    record(ARTIFACTS / "threejs_stats.json", f"scene_{name}", stats)
    # the shadow views look.js computed are tonekit's, from three.js's own lights and bounds
    from tonekit.export.content import content_of

    content = content_of(loaded)
    want = content.rule_values()
    for key in ("shadows", "camera"):
        for uniform, value in want[key].items():
            np.testing.assert_allclose(live["results"][key][uniform], value, rtol=1e-4,
                                       atol=1e-5, err_msg=f"{key}.{uniform}")  # fmt: skip
    assert set(live["parts"]) == {p.name for p in content.parts}
    assert len(live["meshes"]) == sum(len(o.meshes) for o in content.objects)
    assert stats["mean"] <= MEAN_MAX and stats["p99"] <= P99_MAX, stats
