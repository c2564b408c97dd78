"""The studio page in a real browser: Playwright driving Debian's chromium (``-m browser``).

Loads the page, moves a slider, waits until the texture preview and the 3D view have changed,
asks for tonekit's render of the view, saves a preset, and finds no console errors. The
screenshot is kept as ``out/test-artifacts/studio.png``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parents[3] / "out" / "test-artifacts"
READY = (
    "() => document.querySelector('.view-frame.front')?.contentDocument?.title === 'tonekit:ready'"
)


@pytest.fixture(scope="module")
def chromium():
    pytest.importorskip("playwright.sync_api")
    from tonekit.export import preview
    from tonekit.three_cache import ThreeError, three_dir

    if not preview.CHROMIUM.is_file():
        pytest.skip(f"no chromium at {preview.CHROMIUM} (Debian: apt-get install chromium)")
    try:
        three_dir()  # the 3D view needs it; installed with npm on first use
    except ThreeError as exc:
        pytest.skip(f"three.js is not available: {exc}")
    with preview.chromium() as browser:
        yield browser


def _wait_until(check, *, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = check()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


def test_author_see_on_a_model_and_save(chromium, live, workspace):
    page = chromium.new_page(viewport={"width": 1600, "height": 1000})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
    page.goto(live + "/")

    # the texture preview and the 3D view of the default preset
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    page.wait_for_function(READY, timeout=60_000)
    page.wait_for_timeout(300)
    before_src = page.get_attribute("#texture-img", "src")
    before_png = page.locator("#texture-img").screenshot()
    before_view = page.locator("#view-box").screenshot()
    key = page.evaluate("() => document.querySelector('.view-frame.front').src")

    # move a slider (the first one: the cel generator's band count) with the keyboard
    slider = page.locator("#params input[type=range]").first
    name = slider.evaluate("e => e.closest('.field').dataset.param")
    value = page.locator("#params input[type=number]").first.input_value()
    slider.focus()
    for _ in range(3):
        page.keyboard.press("ArrowRight")
    assert page.locator("#params input[type=number]").first.input_value() != value

    # the texture image changes...
    page.wait_for_function(
        "src => { const i = document.querySelector('#texture-img');"
        " return i.src !== src && i.complete && i.naturalWidth > 0; }",
        arg=before_src,
    )
    assert page.locator("#texture-img").screenshot() != before_png
    # ...and the 3D canvas redraws with the new look
    page.wait_for_function(
        "src => { const f = document.querySelector('.view-frame.front');"
        " return f.src !== src && f.contentDocument?.title === 'tonekit:ready'; }",
        arg=key,
        timeout=60_000,
    )
    _wait_until(
        lambda: page.locator("#view-box").screenshot() != before_view,
        timeout=20,
        what="the 3D view to change",
    )
    redraws = page.evaluate(
        "() => document.querySelector('.view-frame.front').contentWindow.tonekit.redraws"
    )
    assert redraws >= 1

    # tonekit's own render of the same view, beside it
    page.click("#render-btn")
    page.wait_for_selector("#render-img:not([hidden])", timeout=60_000)
    page.wait_for_function("() => document.querySelector('#render-img').naturalWidth > 0")

    # save the state as a preset in the workspace
    page.fill("#save-name", "from_the_browser")
    page.fill("#save-summary", "cel bands, edited in the studio")
    page.click("#save-btn")
    page.wait_for_function(
        "() => document.querySelector('#status').textContent.startsWith('saved')"
    )
    saved = workspace / "presets" / "from_the_browser.toml"
    assert saved.is_file()
    from tonekit.presets import load_preset

    preset = load_preset(saved)
    assert preset.summary == "cel bands, edited in the studio"
    assert preset.texture["generator"] == "cel"
    assert preset.texture["params"][name] != int(value)  # the slider's value, not the default

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "studio.png"))

    # The Look's cross-field rules come from the server (GET /api/look/fields "rules"): the
    # shape amount is a field only with a shape, and leaves the state with it.
    def look_row(name):
        return page.locator(f"#look .field[data-param={name}]")

    def state_look():
        return page.evaluate("() => window.tonekitStudio.state.look")

    assert look_row("shape_amount").count() == 0
    look_row("shape").locator("select").select_option("sphere")
    page.wait_for_selector("#look .field[data-param=shape_amount]")
    assert look_row("shape_detail").count() == 1
    look_row("shape").locator("select").select_option("none")
    page.wait_for_function("() => !document.querySelector('#look [data-param=shape_amount]')")
    assert "shape_amount" not in state_look() and "shape_detail" not in state_look()
    # A pattern space samples a tonal art map: its mark size shows, and the art map's
    # levels and detail rows get their widgets (and ranges) from the generator registry.
    from tonekit.generators import TAM_DETAIL_ROWS, TAM_LEVELS

    page.select_option("#generator", "hatching")
    assert look_row("pattern_scale").count() == 0 and page.locator("#tam-row").is_hidden()
    look_row("pattern_space").locator("select").select_option("object")
    page.wait_for_selector("#look .field[data-param=pattern_scale]")
    levels = page.locator("#tam-row .field[data-param=levels] input[type=number]")
    rows = page.locator("#tam-row .field[data-param=detail_rows] input[type=number]")
    assert levels.get_attribute("max") == str(TAM_LEVELS.high)
    assert levels.get_attribute("min") == str(TAM_LEVELS.low)
    assert rows.get_attribute("max") == str(TAM_DETAIL_ROWS.high)
    assert page.locator('[data-download="tam_tiff"]').text_content() == (
        f"TAM TIFF ({TAM_LEVELS.default} levels)"
    )
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    page.wait_for_function(READY, timeout=60_000)

    # another preset on another model: the view frames that model afresh (the camera of
    # the view before is not carried over to a model of another size)
    shown = page.evaluate("() => document.querySelector('.view-frame.front').src")
    page.select_option("#preset-select", "shipped:hologram")
    page.wait_for_function(
        "src => { const f = document.querySelector('.view-frame.front');"
        " return f.src !== src && f.contentDocument?.title === 'tonekit:ready'; }",
        arg=shown,
        timeout=60_000,
    )
    # (the view may be re-exported once more while the texture settles: read it when ready)
    seen = _wait_until(
        lambda: page.evaluate(
            """() => {
                const f = document.querySelector('.view-frame.front');
                const w = f && f.contentWindow;
                if (!w || !w.tonekit || f.contentDocument.title !== 'tonekit:ready') return null;
                const c = w.document.querySelector('canvas');
                return [w.tonekit.camera().eye, [c.width, c.height]];
            }"""
        ),
        timeout=30,
        what="the hologram's view",
    )
    from tonekit.presets import load_preset as _load
    from tonekit.scene import load_scene

    framed = load_scene(_load("hologram"), size=tuple(seen[1])).camera
    # framed as `tonekit render` frames the hologram's bunny at the view's size
    np.testing.assert_allclose(seen[0], framed.eye, rtol=1e-5, atol=1e-7)
    assert errors == [], errors
    page.close()


SCENE = """\
[camera]
eye = [0.0, 3.2, 3.6]
target = [0.0, 0.4, 0.0]

[render]
size = [320, 240]

[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "classic_toon"
translate = [0.0, 1.0, 0.0]
scale = 0.6

[[objects]]
name = "ground"
model = "builtin:plane"
preset = "classic_toon"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 2.0

[objects.look]
x_source = "half_lambert"

[[lights]]
direction = [-0.4, 1.0, 0.3]
shadows = true
"""


def test_open_a_scene_pick_an_object_edit_its_look_render_and_save(chromium, live, workspace):
    """The scene menu opens a scene file of the workspace and lists its objects; picking one
    puts its look in the Look panel (the same controls); the 3D view is the scene's three.js
    export; an edit there re-renders the scene with tonekit; Save scene writes the edit into
    that object's [objects.look]; closing the scene brings the preset's view back."""
    from tonekit.scenes import load_scene_file

    (workspace / "scenes").mkdir()
    path = workspace / "scenes" / "two.toml"
    path.write_text(SCENE)
    page = chromium.new_page(viewport={"width": 1600, "height": 1000})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
    page.goto(live + "/")
    page.wait_for_selector("#scene-select option[value='scenes/two.toml']", state="attached")
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    page.select_option("#scene-select", "scenes/two.toml")

    # its objects, the first picked; the scene rendered by tonekit in the render view
    page.wait_for_selector("#scene-objects .object.current", timeout=30_000)
    assert page.locator("#scene-objects .object").all_text_contents() == ["ball", "ground"]
    page.wait_for_selector("#render-img:not([hidden])", timeout=60_000)
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    first = page.locator("#render-img").screenshot()
    # the 3D view is the scene's three.js export: its objects, each with its own part
    page.wait_for_function(READY, timeout=60_000)
    parts = page.evaluate(
        "() => document.querySelector('.view-frame.front').contentWindow.tonekit.look.parts"
    )
    assert set(parts) == {"ball", "ground"}, parts
    # the preset's texture panel and model menu are set aside while the scene is open
    assert "off" in page.get_attribute("#texture-panel", "class")
    assert page.locator("#model").is_disabled()

    # pick the ground: the Look panel holds its look (its own x_source over its preset's)
    page.click("#scene-objects .object[data-object=ground]")
    x_row = page.locator("#look .field[data-param=x_source] select")
    assert x_row.input_value() == "half_lambert"
    x_row.select_option("lambert")
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    _wait_until(
        lambda: page.locator("#render-img").screenshot() != first,
        timeout=30,
        what="the scene render to change",
    )
    page.click("#scene-save-btn")
    page.wait_for_function(
        "() => document.querySelector('#status').textContent.startsWith('saved')",
        timeout=30_000,
    )
    saved = load_scene_file(path, root=workspace)
    raw = saved.to_data()["objects"]
    assert "look" not in raw[1]  # lambert is classic_toon's own: nothing of its own is left
    assert saved.objects[1].preset.look().x_source == "lambert"
    assert "look" not in raw[0]
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    page.wait_for_function(READY, timeout=60_000)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "studio_scene.png"))
    # no scene: the preset's look on its model again, in the Look panel and the 3D view
    page.select_option("#scene-select", "")
    page.wait_for_function("() => window.tonekitStudio.settled()", timeout=60_000)
    page.wait_for_function(READY, timeout=60_000)
    assert page.locator("#scene-bar").is_hidden()
    assert "off" not in page.get_attribute("#texture-panel", "class")
    parts = page.evaluate(
        "() => document.querySelector('.view-frame.front').contentWindow.tonekit.look.parts"
    )
    assert set(parts) == {"model"}, parts
    assert errors == [], errors
    page.close()
