"""Bad preset files give one clear PresetError naming the key (no GL needed)."""

from __future__ import annotations

import numpy as np
import pytest

from tonekit.errors import TonekitError, user_error_types
from tonekit.presets import Preset, PresetError, load_preset
from tonekit.schema import closest

GOOD = """
[preset]
summary = "test preset"

[texture]
generator = "cel"
shape = [8, 32]
[texture.params]
levels = 3

[look]
x_source = "lambert"
detail_source = "constant"
params = { c = 1.0 }

[[lights]]
kind = "directional"
direction = [0.0, 0.0, 1.0]
"""


def error_of(text: str, **kw) -> str:
    with pytest.raises(PresetError) as info:
        Preset.from_text(text, name="t", **kw)
    return str(info.value)


def test_the_good_text_loads():
    p = Preset.from_text(GOOD, name="t")
    assert p.summary == "test preset"
    assert p.texture["params"]["levels"] == 3
    assert p.texture["params"]["softness"] == 0.0  # generator defaults filled in


def test_preset_error_is_a_user_error():
    assert issubclass(PresetError, TonekitError)
    assert issubclass(PresetError, user_error_types())


@pytest.mark.parametrize(
    ("old", "new", "path", "suggestion"),
    [
        ("detail_source", "detial", "look.detial", "detail_source"),
        ("x_source", "x_sorce", "look.x_sorce", "x_source"),
        ("[look]", "[lok]", "lok", "look"),
        ("levels = 3", "level = 3", "texture.params.level", "levels"),
        ("params = { c = 1.0 }", "params = { cc = 1.0 }", "look.params.cc", "c"),
        ('kind = "directional"', 'knd = "directional"', "lights[0].knd", "kind"),
    ],
)
def test_unknown_key_names_the_path_and_suggests(old, new, path, suggestion):
    msg = error_of(GOOD.replace(old, new))
    assert f"{path}:" in msg
    assert f"did you mean {suggestion!r}" in msg


@pytest.mark.parametrize(
    ("old", "new", "path", "expected"),
    [
        ("levels = 3", 'levels = "three"', "texture.params.levels", "expected an integer"),
        ('x_source = "lambert"', "x_source = 3", "look.x_source", "3"),
        ("[look]", "[look]\nblend = 1", "look.blend", "expected true or false"),
        (
            "direction = [0.0, 0.0, 1.0]",
            "direction = [0.0, 1.0]",
            "lights[0].direction",
            "list of 3 numbers",
        ),
        ("shape = [8, 32]", "shape = [8]", "texture.shape", "[height, width]"),
    ],
)
def test_wrong_type(old, new, path, expected):
    msg = error_of(GOOD.replace(old, new))
    assert f"{path}:" in msg and expected in msg


@pytest.mark.parametrize(
    ("old", "new", "path"),
    [
        ("levels = 3", "levels = 1", "texture.params.levels"),
        ("c = 1.0", "c = 1.5", "look.params.c"),
        ("[look]", "[animation]\nframes = 0\n[look]", "animation.frames"),
        ("[look]", "[look]\nsamples = 99", "look.samples"),
        ("[[lights]]", "[[lights]]\nintensity = -1.0", "lights[0].intensity"),
    ],
)
def test_out_of_range(old, new, path):
    msg = error_of(GOOD.replace(old, new))
    assert f"{path}:" in msg and "expected" in msg


def test_bad_choice_suggests():
    msg = error_of(GOOD.replace('"lambert"', '"lambart"'))
    assert "look.x_source" in msg and "did you mean 'lambert'" in msg


def test_unknown_generator_suggests():
    msg = error_of(GOOD.replace('"cel"', '"cell"'))
    assert "texture.generator" in msg and "did you mean 'cel'" in msg


def test_bad_toml_syntax_gives_the_line():
    msg = error_of(GOOD.replace("levels = 3", "levels = "))
    assert "invalid TOML" in msg and "line 9" in msg


def test_missing_texture_file(tmp_path):
    text = GOOD.replace('generator = "cel"', 'file = "missing.png"').replace(
        "[texture.params]\nlevels = 3\n", ""
    )
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(PresetError, match=r"texture.file: no such file .*missing.png"):
        load_preset(path)


def test_texture_file_relative_to_the_preset(tmp_path):
    from tonekit import io

    ramp = np.tile(np.linspace(0, 1, 16, dtype=np.float32)[None, :, None], (4, 1, 3))
    (tmp_path / "tex").mkdir()
    io.write_image(tmp_path / "tex" / "ramp.png", ramp)
    text = GOOD.replace('generator = "cel"', 'file = "tex/ramp.png"').replace(
        "[texture.params]\nlevels = 3\n", ""
    )
    path = tmp_path / "p.toml"
    path.write_text(text)
    tex = load_preset(path).make_texture()
    assert tex.shape == (4, 16, 4)
    np.testing.assert_allclose(tex[0, :, 0], np.linspace(0, 1, 16), atol=1 / 255)


def test_generator_and_file_are_exclusive():
    assert "exactly one of 'generator' or 'file'" in error_of(
        GOOD.replace('generator = "cel"', 'generator = "cel"\nfile = "x.png"')
    )
    text = GOOD.replace('generator = "cel"\n', "").replace("[texture.params]\nlevels = 3\n", "")
    assert "exactly one" in error_of(text)


def test_param_not_used_by_the_detail_source():
    msg = error_of(GOOD.replace("params = { c = 1.0 }", "params = { z_min = 2.0 }"))
    assert "look.params.z_min" in msg and "detail_source 'constant'" in msg


def test_light_kind_and_vector_must_agree():
    msg = error_of(GOOD.replace("direction = [0.0, 0.0, 1.0]", "position = [1.0, 2.0, 3.0]"))
    assert "lights[0].direction: missing" in msg
    msg = error_of(GOOD.replace("direction = [0.0, 0.0, 1.0]", "direction = [0.0, 0.0, 0.0]"))
    assert "zero vector" in msg


def test_frames_need_an_animated_generator():
    msg = error_of(GOOD.replace("shape = [8, 32]", "shape = [8, 32]\nframes = 4"))
    assert "texture.frames" in msg and "not animated" in msg


def test_missing_required_table():
    msg = error_of(GOOD.replace('[preset]\nsummary = "test preset"\n', ""))
    assert "preset: missing required key" in msg


def test_unknown_preset_name_suggests():
    with pytest.raises(PresetError, match="did you mean 'hologram'"):
        load_preset("hologramm")


def test_missing_preset_file():
    with pytest.raises(PresetError, match="preset file not found"):
        load_preset("no/such/file.toml")


def test_override_is_validated_like_a_file():
    p = Preset.from_text(GOOD, name="t")
    with pytest.raises(PresetError, match="look.alpha"):
        p.override({"look.alpha": "nope"})
    with pytest.raises(PresetError, match="did you mean 'blend'"):
        p.override({"look.blnd": True})


def test_presets_never_execute_code(tmp_path):
    # A preset is parsed with tomllib only: Python in a string stays a string and fails
    # validation instead of running.
    marker = tmp_path / "ran"
    text = GOOD.replace('"test preset"', f"\"__import__('os').mkdir('{marker}')\"")
    p = Preset.from_text(text, name="t")
    assert not marker.exists()
    assert p.summary.startswith("__import__")


def test_closest_matches_word_prefixes():
    assert closest("detial", ["x_source", "detail_source", "alpha"]) == "detail_source"
    assert closest("zzzz", ["x_source", "alpha"]) is None
