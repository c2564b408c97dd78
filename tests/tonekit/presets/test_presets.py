"""Shipped presets: they load, make their textures, resolve lights, and render."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tonekit.presets import Preset, PresetError, load_preset, preset_names

REQUIRED = [
    "classic_toon", "xtoon_lod", "xtoon_aerial", "xtoon_backlight", "xtoon_plastic",
    "xtoon_metal", "distance_fade", "angle_fade", "light_direction", "texture_blend",
    "half_transparent", "hologram", "inverse_lighting", "self_shadow", "stipple", "hatching",
    "dissolve", "metallic_sheen",
]  # fmt: skip

BOUNDS = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])


@pytest.fixture(scope="module")
def camera():
    from tonekit.renderer import Camera

    return Camera.frame(BOUNDS, direction=(0.3, 0.2, 1.0))


@pytest.fixture(scope="module")
def renderer():
    from tonekit.renderer import Renderer, RendererError

    try:
        r = Renderer(size=(48, 48))
    except RendererError as exc:
        pytest.skip(f"no OpenGL context: {exc}")
    yield r
    r.release()


def test_every_required_preset_ships():
    missing = set(REQUIRED) - set(preset_names())
    assert not missing


@pytest.mark.parametrize("name", preset_names())
def test_preset_loads_and_describes_itself(name):
    p = load_preset(name)
    assert p.name == name and p.summary and p.description
    json.dumps(p.to_dict())  # resolved values are JSON-friendly
    assert p.look().x_source == p.look_spec["x_source"]


@pytest.mark.gl
@pytest.mark.parametrize("name", preset_names())
def test_preset_renders_small(name, renderer):
    from tonekit.renderer import Camera, load_model, model_bounds

    p = load_preset(name)
    model = load_model(p.model)
    bounds = model_bounds(model)
    camera = Camera.frame(bounds, direction=(0.3, 0.2, 1.0))
    s = p.render_settings(camera=camera, bounds=bounds, shape=(16, 64))
    for k in sorted({0, s.frames - 1}):
        fr = renderer.render(
            model, s.texture, camera=camera, lights=list(s.lights[k]), look=s.look, time=s.times[k]
        )
        assert fr.color.shape == (48, 48, 4)
        assert np.isfinite(fr.color).all()
        assert fr.aovs["coverage"].sum() > 20, "the model should be in view"


def test_texture_is_deterministic_and_sized():
    p = load_preset("hologram")
    a = p.make_texture((8, 32), seed=3)
    b = p.make_texture((8, 32), seed=3)
    c = p.make_texture((8, 32), seed=4)
    assert a.shape == (8, 32, 4) and a.dtype == np.float32
    assert a.tobytes() == b.tobytes()
    assert a.tobytes() != c.tobytes()


def test_animated_texture_and_times():
    p = load_preset("dissolve")
    tex = p.make_texture((8, 32))
    assert tex.shape == (p.texture["frames"], 8, 32, 4)
    # the animation plays the texture's frames once, evenly: the last frame is one step
    # short of the first again, so a looping GIF has no jump
    times = np.array([p.time(k) for k in range(p.frames)])
    assert times[0] == 0.0
    np.testing.assert_allclose(np.diff(times), tex.shape[0] / p.frames)
    assert times[-1] + tex.shape[0] / p.frames == pytest.approx(tex.shape[0])


def test_lights_in_camera_and_view_space(camera):
    from tonekit.presets._lights import world_lights

    anim = {"frames": 1, "lights": None}
    specs = [
        {"kind": "directional", "direction": (0.0, 0.0, 1.0), "space": "camera",
         "intensity": 1.0},
        {"kind": "point", "position": (1.0, 0.0, 0.0), "space": "view", "intensity": 1.0},
        {"kind": "point", "position": (0.0, 2.0, 0.0), "space": "model", "intensity": 1.0},
    ]  # fmt: skip
    key, right, above = world_lights(specs, animation=anim, frame=0, camera=camera, bounds=BOUNDS)
    # camera +z points back at the viewer: the opposite of the look-at vector
    np.testing.assert_allclose(key.vector, -np.asarray(camera.forward), atol=1e-12)
    s, _, _ = camera.basis()
    radius = np.sqrt(3.0)
    np.testing.assert_allclose(right.vector, s * radius, atol=1e-12)  # centre is the origin
    np.testing.assert_allclose(above.vector, (0.0, 2.0 * radius, 0.0), atol=1e-12)
    with pytest.raises(PresetError, match="needs a camera"):
        world_lights(specs, animation=anim, frame=0, bounds=BOUNDS)


def test_light_animation_rotates_the_key_light(camera):
    p = load_preset("metallic_sheen")
    a = np.asarray(p.lights(0, camera=camera, bounds=BOUNDS)[0].vector)
    b = np.asarray(p.lights(12, camera=camera, bounds=BOUNDS)[0].vector)
    fill0 = p.lights(0, camera=camera, bounds=BOUNDS)[1].vector
    fill1 = p.lights(12, camera=camera, bounds=BOUNDS)[1].vector
    # the key light turned about the view's up axis by the preset's angle between the two
    # frames, measured on the light vectors themselves (the centre is the origin)
    _, up, _ = camera.basis()
    a, b = a - (a @ up) * up, b - (b @ up) * up
    cos = a @ b / (np.linalg.norm(a) * np.linalg.norm(b))
    turned = abs(p.light_angle(12) - p.light_angle(0))
    assert turned > 10.0
    assert np.degrees(np.arccos(cos)) == pytest.approx(turned, abs=1e-6)
    np.testing.assert_allclose(fill0, fill1)  # only the key light moves
    with pytest.raises(PresetError, match="frame"):
        p.lights(24, camera=camera, bounds=BOUNDS)


def test_render_settings_per_frame(camera):
    s = load_preset("metallic_sheen").render_settings(camera=camera, bounds=BOUNDS, shape=(8, 32))
    assert s.animated and s.frames == len(s.lights) == len(s.times) > 1
    keys = np.array([li[0].vector for li in s.lights])
    assert len(np.unique(keys.round(9), axis=0)) == s.frames  # a new key light every frame
    still = load_preset("classic_toon").render_settings(camera=camera, bounds=BOUNDS)
    assert still.frames == 1 and not still.animated


def test_override_semantics():
    p = load_preset("xtoon_lod")
    q = p.override({"look": {"alpha": "front"}, "texture.params.levels": 4})
    assert q.look().alpha == "front" and q.look().detail_source == "depth"  # merged
    assert q.texture["params"]["levels"] == 4 and q.texture["params"]["mode"] == "bands"
    r = p.override({"look.detail_source": "angle", "look.params": {}})  # {} clears
    assert r.look().detail_source == "angle" and dict(r.look().params) == {}
    lights = [{"kind": "point", "position": [1, 2, 3]}]
    assert len(p.override({"lights": lights}).light_specs) == 1  # arrays are replaced
    assert p.look().alpha == "opaque"  # the original is untouched (frozen)
    with pytest.raises(AttributeError):
        p.name = "x"


def test_auto_params_are_left_to_the_renderer():
    look = load_preset("distance_fade").look()
    assert "z_min" not in look.params and "z_max" not in look.params


def test_look_changes_are_checked_by_the_renderer():
    with pytest.raises(PresetError, match="look:"):
        load_preset("classic_toon").look(alpha="sideways")


def test_from_text_round_trip():
    p = load_preset("classic_toon")
    q = Preset.from_text(p.source, name="copy")
    assert q.to_dict()["look"] == p.to_dict()["look"]


def test_a_texture_over_the_memory_budget_is_refused_before_it_is_made():
    from tonekit.budget import BudgetError

    huge = load_preset("dissolve").override({"animation.frames": 1024, "texture.frames": 1024,
                                              "texture.shape": [8192, 8192]})  # fmt: skip
    with pytest.raises(BudgetError, match=r"1024 frames x 8192 x 8192 x 4 float32 needs 1\.0 TiB"):
        huge.make_texture()
    small = load_preset("classic_toon")
    with pytest.raises(BudgetError, match="over the memory budget of 1.0 KiB"):
        small.make_texture(max_memory="1K")
