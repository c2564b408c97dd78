"""`tonekit render --preset`: the preset drives the render, given options override it."""

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import io
from tonekit.cli import cli

pytestmark = pytest.mark.gl


def _run(*args):
    return CliRunner().invoke(cli, ["render", *map(str, args)])


def test_preset_renders_its_own_model_and_texture(tmp_path):
    out, aov = tmp_path / "h.png", tmp_path / "h.exr"
    res = _run("--preset", "half_transparent", "--size", "48x48", "-o", out, "--aov", aov)
    assert res.exit_code == 0, res.output
    assert io.read_image(out).shape == (48, 48, 4)
    ch = io.read_channels(aov)
    covered = ch["coverage"] > 0.5
    assert covered.any()
    # the preset's look (transparency at half detail) survives the CLI: mean alpha ~ 0.5
    assert 0.3 < ch["alpha"][covered].mean() < 0.7


def test_given_options_override_the_preset(tmp_path):
    base, over = tmp_path / "a.exr", tmp_path / "b.exr"
    _run("--preset", "classic_toon", "--size", "40x40", "-o", tmp_path / "a.png", "--aov", base)
    res = _run(
        "--preset",
        "classic_toon",
        "--size",
        "40x40",
        "-o",
        tmp_path / "b.png",
        "--aov",
        over,
        "--detail",
        "constant",
        "--param",
        "c=0.25",
    )
    assert res.exit_code == 0, res.output
    d = io.read_channels(over)["D"]
    cov = io.read_channels(over)["coverage"] > 0.5
    np.testing.assert_allclose(d[cov], 0.25, atol=1e-6)
    # an option the user did not give keeps the preset's value: same x AOV
    np.testing.assert_allclose(io.read_channels(base)["x"], io.read_channels(over)["x"], atol=1e-6)


def test_set_changes_the_presets_generator(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    _run("--preset", "classic_toon", "--size", "40x40", "-o", a)
    res = _run("--preset", "classic_toon", "--size", "40x40", "-o", b, "--set", "levels=6")
    assert res.exit_code == 0, res.output
    assert a.read_bytes() != b.read_bytes()


def test_animated_preset_writes_every_frame(tmp_path):
    out = tmp_path / "m.tif"
    res = _run("--preset", "metallic_sheen", "--size", "32x32", "--frames", 3, "-o", out)
    assert res.exit_code == 0, res.output
    seq = io.read_frames(out)
    assert seq.shape[:3] == (3, 32, 32)
    assert np.abs(seq[0] - seq[1]).max() > 0  # the lights move


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--preset", "hologramm", "-o", "x.png"], "did you mean 'hologram'"),
        (["--preset", "classic_toon", "--set", "levls=3", "-o", "x.png"], "did you mean 'levels'"),
        (
            ["builtin:sphere", "--preset", "hologram", "--outline-width", "2", "-o", "x.png"],
            "--outline-width: the preset draws no outline; add --outline",
        ),
        (["builtin:sphere", "--outline-width", "0", "--outline", "-o", "x.png"], "--outline-width"),
        (
            ["builtin:sphere", "--detail", "depth", "--param", "r=0.5", "-o", "x.png"],
            "Invalid value for --param: expected a value in (1, inf], got 0.5",
        ),
        (
            ["builtin:sphere", "--detail", "depth", "--param", "zmin=1", "-o", "x.png"],
            "did you mean 'z_min'",
        ),
        (["builtin:sphere", "--background", "2,0,0", "-o", "x.png"], "--background"),
        (
            ["builtin:sphere", "--shape-amount", "0.5", "-o", "x.png"],
            "--shape-amount: 0.5 needs a shape",
        ),
        (
            ["builtin:sphere", "--no-outline", "--outline-width", "2", "-o", "x.png"],
            "cannot be combined with --no-outline",
        ),
        (["builtin:sphere", "--eye", "0,0,3", "--view", "0,0,1", "-o", "x.png"], "not both"),
    ],
)
def test_preset_user_errors(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    res = _run(*args)
    assert res.exit_code != 0
    assert needle in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1, res.output
    assert not list(tmp_path.iterdir())


def test_builtins_are_framed_from_their_front_by_default(tmp_path):
    """Spot faces -z: without --eye/--view the CLI uses the built-in's front view."""
    from tonekit.renderer.models import builtin_view

    assert builtin_view("builtin:spot") == (-1.0, 0.4, -1.0)
    assert builtin_view("builtin:sphere") is None and builtin_view("cow.obj") is None
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert _run("builtin:spot", "--size", "32x32", "-o", a).exit_code == 0
    assert _run("builtin:spot", "--size", "32x32", "--view=-1,0.4,-1", "-o", b).exit_code == 0
    assert a.read_bytes() == b.read_bytes()


def _preset(preset=None, frames=None, **given):
    """The preset `tonekit render` would use for these options (the rest not given): the
    command's parsed values, read into its typed request."""
    from tonekit.cli._preset_options import PresetRequest, resolve_preset
    from tonekit.cli.render import render

    params = {p.name: (() if p.multiple else None) for p in render.params}
    params.update(preset=preset)
    for p in render.params:  # as click converts them (an outline colour's text to RGB)
        if p.name in given:
            value = given[p.name]
            params[p.name] = p.type.convert(value, p, None) if isinstance(value, str) else value
    return resolve_preset(PresetRequest.from_params(params, frames=frames))


def test_without_a_preset_the_default_preset_renders(tmp_path):
    """One path to the settings: no --preset is --preset default, byte for byte."""
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert _run("builtin:sphere", "--size", "32x32", "-o", a).exit_code == 0
    res = _run("builtin:sphere", "--preset", "default", "--size", "32x32", "-o", b)
    assert res.exit_code == 0, res.output
    assert a.read_bytes() == b.read_bytes()
    assert _preset().look() == _preset("default").look()


def test_each_option_overrides_one_field_of_the_preset():
    from tonekit.renderer import Outline

    base = _preset("texture_blend").look()
    assert base.blend
    assert _preset("texture_blend", look__blend=False).look() == base.replace(blend=False)
    assert _preset("hologram", look__alpha="naive").look() == _preset("hologram").look().replace(
        alpha="naive"
    )
    # --outline-width with --outline: a 2 px outline; with the preset's own outline: its
    # other fields are kept.
    assert _preset("hologram", look__outline=True, outline__width=2.0).look().outline == (
        Outline(width=2.0)
    )
    with_outline = _preset("hologram", look__outline=True, outline__color="0.5,0,0")
    kept = with_outline.override({"look.outline.width": 3.0})
    assert kept.look().outline == Outline(width=3.0, color=(0.5, 0.0, 0.0))
    assert _preset("hologram", look__outline=False).look().outline is None
    p = _preset("xtoon_lod", look__params=("r=3",), texture_size=(64, 16), seed=5)
    assert p.look().params["r"] == 3.0 and p.texture["shape"] == (16, 64)
    assert p.texture["seed"] == 5


def test_empty_table_override_clears_to_the_default():
    """The bug: {"look.outline": {}} used to turn a 1 px outline on; {} clears."""
    from tonekit.presets import load_preset

    on = load_preset("hologram").override({"look.outline": {"width": 2.0}})
    assert on.look().outline is not None and on.look().outline.width == 2.0
    assert on.override({"look.outline": {}}).look().outline is None
    assert load_preset("hologram").override({"look.outline": {}}).look().outline is None


def test_render_help_lists_every_look_field_from_the_table():
    from tonekit.renderer.look import LOOK_FIELDS, OUTLINE_FIELDS

    res = CliRunner().invoke(cli, ["render", "--help"], terminal_width=200)
    assert res.exit_code == 0
    for f in (*LOOK_FIELDS, *OUTLINE_FIELDS):
        assert f.option in res.output, f.option
        if f.kind in ("bool", "table"):
            assert f"--no-{f.option[2:]}" in res.output
    assert "light_direction_normal" in res.output and "highlight_model" in res.output


def test_another_detail_source_starts_from_its_own_parameters():
    """--detail drops the preset's detail parameters (they belong to its source); --param
    still sets the new source's, and a shape's parameters stay."""
    look = _preset("classic_toon", look__detail_source="orientation").look()
    assert look.detail_source == "orientation" and look.params == {}
    look = _preset("xtoon_lod", look__detail_source="focus", look__params=("r=3",)).look()
    assert look.params == {"r": 3.0}
    same = _preset("xtoon_lod", look__detail_source="depth").look()
    assert same == _preset("xtoon_lod").look()  # the preset's own source: parameters kept
    moved = _preset("xtoon_lod", look__shape="smooth", look__detail_source="orientation",
                    look__params=("smooth_iterations=4", "r=2")).look()  # fmt: skip
    assert moved.params == {"smooth_iterations": 4, "r": 2.0}
