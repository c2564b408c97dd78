"""Gallery scene files: every figure is there, valid, and points at real presets and metrics;
every figure has a negative control; the pure-NumPy helpers of the gallery (Table 1's
verdicts, the texture thumbnail's frame, the mesh's own normals) do what they say."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from tonekit.gallery import load_scene, scene_names
from tonekit.gallery.report import showcase_frame
from tonekit.gallery.scene import Expectation, SceneError
from tonekit.gallery.signatures import SIGNATURES
from tonekit.gallery.table1 import Row, load_table_spec

from tonekit.presets import load_preset

FIGURES = ["fig01", "fig03", "fig04", "fig07", "fig08", "fig09", "fig11", "fig12", "fig13",
           "fig14", "fig16", "fig17", "fig18", "fig19", "fig20"]  # fmt: skip


def test_every_paper_figure_has_a_scene():
    assert [n for n in scene_names() if n.startswith("fig")] == FIGURES
    assert "shade_blender" in scene_names()  # beyond the paper: tonekit shade


@pytest.mark.parametrize("fid", FIGURES)
def test_scene_is_valid(fid):
    s = load_scene(fid)
    assert s.id == fid and s.caption and s.paper and s.expect
    assert s.signature in SIGNATURES
    preset = load_preset(s.preset_ref()).override(s.overrides)
    for spec in s.renders:  # overrides validate against the preset schema
        preset.override(spec.overrides)
    for e in s.expect:
        assert e.min is not None or e.max is not None
        assert e.why, f"{fid}: expectation of {e.metric} must say what it means"


@pytest.mark.parametrize("fid", FIGURES)
def test_every_figure_has_a_negative_control_that_changes_its_renders(fid):
    s = load_scene(fid)
    assert s.controls, f"{fid}: no [[controls]]"
    base = load_preset(s.preset_ref()).override(s.overrides)
    for c in s.controls:
        assert c.rejected_by in {e.metric for e in s.expect}
        changed = False
        for spec in s.renders:
            real = base.override(spec.overrides)
            wrong = real
            for o in c.overrides_for(spec.name):
                wrong = wrong.override(o)  # the control's overrides are valid preset keys
            changed |= wrong.to_dict() != real.to_dict()
        assert changed, f"{fid}: control {c.name!r} leaves every render as it is"


def test_eq2_reading_is_documented_and_is_the_one_rendered():
    s = load_scene("fig07")
    used = re.search(r"Reading used: (\w+)", s.notes).group(1)
    assert used == load_preset(s.preset_ref()).look().x_source == "light_direction_normal"
    assert "light_direction_key" in s.notes
    # the signature checks each render against the reading the scene names for it
    key = next(r for r in s.renders if r.name == "key")
    assert s.signature_params["readings"] == {"key": key.overrides["look.x_source"]}


def test_expectation_checks():
    e = Expectation("m", min=-1.0, max=0.5, why="")
    assert e.check(0.0) and e.check(0.5) and e.check(-1.0)
    assert not e.check(0.51) and not e.check(-2.0)
    assert not e.check(math.nan) and not e.check(None)
    assert Expectation("m", None, -0.7, "").describe() == "<= -0.7"


def write(tmp_path, text):
    path = tmp_path / "figX.toml"
    path.write_text(text)
    return path


SCENE = """
[figure]
paper = "p"
title = "t"
caption = "c"
[scene]
preset = "classic_toon"
signature = "tone_levels"
[[expect]]
metric = "tone_levels"
min = 1
"""


def test_scene_errors_name_the_key(tmp_path):
    load_scene(write(tmp_path, SCENE))  # the base text is valid
    with pytest.raises(SceneError, match=r"scene.signatur.*did you mean 'signature'"):
        load_scene(write(tmp_path, SCENE.replace("signature =", "signatur =")))
    with pytest.raises(SceneError, match=r"scene.signature: unknown signature 'tone_level'"):
        load_scene(write(tmp_path, SCENE.replace('"tone_levels"', '"tone_level"', 1)))
    with pytest.raises(SceneError, match=r"expect\[0\]: give min, max or both"):
        load_scene(write(tmp_path, SCENE.replace("min = 1", "")))
    with pytest.raises(SceneError, match="invalid TOML"):
        load_scene(write(tmp_path, SCENE + "\n[[expect]\n"))
    with pytest.raises(SceneError, match="did you mean 'fig12'"):
        load_scene("fig121")
    bad_pct = SCENE.replace("[scene]\n", "[scene]\ndepth_percentiles = [90.0, 10.0]\n", 1)
    with pytest.raises(SceneError, match=r"scene.depth_percentiles: expected \[low, high\]"):
        load_scene(write(tmp_path, bad_pct))


CONTROL = """
[[controls]]
name = "wrong"
label = "l"
overrides = { "look.blend" = true }
rejected_by = "tone_levels"
"""


def test_control_errors_name_the_key(tmp_path):
    s = load_scene(write(tmp_path, SCENE + CONTROL))
    (c,) = s.controls
    assert c.overrides_for("main") == [{"look.blend": True}] and c.rejected_by == "tone_levels"
    bad = {
        r"controls\[0\].rejected_by: unknown expect metric 'tone_level'; did you mean "
        r"'tone_levels'": CONTROL.replace('= "tone_levels"', '= "tone_level"'),
        r"controls\[0\].renders: unknown render 'mian'; did you mean 'main'": CONTROL.replace(
            "overrides =", 'renders = { mian = { "look.blend" = true } }\noverrides ='
        ),
        r"controls\[0\].renders.main: expected a table of overrides": CONTROL.replace(
            "overrides =", "renders = { main = 1 }\noverrides ="
        ),
        r"controls\[0\].name: expected letters, digits": CONTROL.replace('"wrong"', '"a/b"'),
        r"controls\[0\]: give overrides or renders": CONTROL.replace(
            'overrides = { "look.blend" = true }', ""
        ),
        r"controls\[0\].rejected_by: missing required key": CONTROL.replace(
            'rejected_by = "tone_levels"', ""
        ),
        r"controls: names must be unique": CONTROL + CONTROL,
    }
    for match, control in bad.items():
        with pytest.raises(SceneError, match=match):
            load_scene(write(tmp_path, SCENE + control))


def test_table1_methods_are_the_base_and_real_variants_of_it():
    spec = load_table_spec()
    first, *others = spec["methods"]
    assert not first["overrides"] and first["paper_diff"] is None  # the base itself
    base = load_preset(spec["table"]["base_preset"])
    seen = [base.to_dict()]
    for m in others:
        variant = base.override(m["overrides"]).to_dict()
        assert variant not in seen, f"{m['name']}: the same render as another row"
        beyond_paper = m["name"].startswith("TAM ")  # issue 10's rows: the paper has none
        assert (m["paper_diff"] is None) == (m["paper_fps"] is None) == beyond_paper, m["name"]
        seen.append(variant)
    assert sum(m["name"].startswith("TAM ") for m in others) == 3  # uv, object, screen


def _row(q1, q3, paper):
    return Row("m", 100.0, 110.0, 0.5 * (q1 + q3), q3 - q1, None, paper, q1, q3)


def test_table1_verdicts():
    assert Row("base", 100.0, 110.0, None, None, 1348.0, None).verdict() == "-"
    inside = _row(-1.0, 2.0, paper=0.5)  # 0 and the paper inside the spread
    assert not inside.significant and not inside.far_from_paper and not inside.flagged
    assert inside.verdict() == "within the spread"
    slower = _row(-30.0, -20.0, paper=-1.85)
    assert slower.significant and slower.far_from_paper and slower.flagged
    assert slower.verdict() == "significant, far from the paper"
    as_paper = _row(-3.0, -1.0, paper=-1.85)  # measurably slower, as the paper says
    assert as_paper.significant and not as_paper.far_from_paper and not as_paper.flagged
    noisy = _row(-5.0, 40.0, paper=20.0)
    assert not noisy.significant and not noisy.flagged
    assert _row(1.0, 2.0, paper=None).far_from_paper is None


def test_showcase_frame_skips_a_blank_first_frame():
    frames = np.zeros((4, 8, 8, 4), np.float32)
    frames[2, :, :4, 3] = 1.0  # half covered
    frames[2, :, :4, :3] = 0.7
    frames[3, ..., 3] = 1.0  # fully covered, flat
    assert showcase_frame(frames) == 2
    assert showcase_frame(frames[0]) == 0  # a still texture is itself


TAM_FIGURES = ["tam_bunny", "tam_spot", "tam_bracket", "tam_light"]


@pytest.mark.parametrize("fid", TAM_FIGURES)
def test_tam_scenes_are_beyond_the_paper_on_other_models(fid):
    from tonekit.gallery.render import scene_preset

    s = load_scene(fid)
    assert fid in scene_names() and s.order >= 40 and s.signature == "tam_marks"
    assert not (s.model or scene_preset(s).model).endswith("ant")
    for spec in s.renders:  # every render's preset and overrides validate
        scene_preset(s, spec.preset).override(spec.overrides)
    for e in s.expect:
        assert e.why, f"{fid}: expectation of {e.metric} must say what it means"
    assert s.controls


def test_tam_presets_and_models_of_the_figures():
    from tonekit.gallery.render import scene_preset

    bunny = load_scene("tam_bunny")
    looks = {
        r.name: scene_preset(bunny, r.preset).override(r.overrides).look() for r in bunny.renders
    }
    assert looks["hatching"].pattern_space == looks["stipple"].pattern_space == "object"
    assert looks["tone"].pattern_space == "tone"  # X-Toon's lookup, for comparison
    assert load_scene("tam_bracket").crease == 45.0
    assert scene_preset(load_scene("tam_light")).frames == 12
    spot = load_scene("tam_spot")
    assert [r.orbit for r in spot.renders] == [0.0, 3.0]


def test_orbit_camera_turns_the_eye_about_the_target():
    from tonekit.gallery.render import orbit_camera
    from tonekit.renderer import Camera

    cam = Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0))
    assert orbit_camera(cam, 0.0) is cam
    turned = orbit_camera(cam, 90.0)
    assert np.allclose(turned.eye, (3.0, 0.0, 0.0), atol=1e-9)
    assert turned.target == cam.target and turned.fov == cam.fov


def test_projection_inverts_world_positions():
    from tonekit.gallery.geometry import world_positions
    from tonekit.gallery.signatures import project
    from tonekit.renderer import Camera

    cam = Camera(eye=(0.3, 0.2, 3.0), target=(0.0, 0.1, 0.0), up=(0.0, 1.0, 0.0), fov=40.0)

    class F:
        aovs = {"depth": np.full((6, 8), 2.5, np.float32)}

    p = world_positions(F, cam)
    col, row, z = project(p, cam, (8, 6))
    rows, cols = np.mgrid[0:6, 0:8]
    assert np.allclose(col, cols, atol=1e-4) and np.allclose(row, rows, atol=1e-4)
    assert np.allclose(z, 2.5, atol=1e-4)


def test_orbit_is_refused_on_passes(tmp_path):
    text = (Path(__file__).resolve().parents[2] / "gallery/scenes/shade_blender.toml").read_text()
    text = text.replace('name = "cel_depth"', 'name = "cel_depth"\norbit = 2.0')
    path = tmp_path / "scenes" / "x.toml"
    path.parent.mkdir()
    path.write_text(
        text.replace("../data/", str(Path(__file__).resolve().parents[2] / "gallery/data") + "/")
    )
    with pytest.raises(SceneError, match="renders.orbit"):
        load_scene(path)


def test_a_world_figure_names_a_scene_file_instead_of_a_preset(tmp_path):
    s = load_scene("scene_shadows")
    assert s.world.endswith("spot_bunny.toml") and not s.preset and s.controls
    world = SCENE.replace('preset = "classic_toon"', 'world = "w.toml"')
    with pytest.raises(SceneError, match=r"scene.world: no such file 'w.toml'"):
        load_scene(write(tmp_path, world))
    with pytest.raises(SceneError, match="give preset .* or world .*, not both"):
        load_scene(write(tmp_path, world.replace("[scene]\n", '[scene]\npreset = "hatching"\n')))
    with pytest.raises(SceneError, match="not neither"):
        load_scene(write(tmp_path, SCENE.replace('preset = "classic_toon"\n', "")))
    (tmp_path / "w.toml").write_text('[[objects]]\nname = "a"\nmodel = "builtin:sphere"\n')
    load_scene(write(tmp_path, world))
    with pytest.raises(SceneError, match="scene.model: a world's scene file sets its own"):
        load_scene(write(tmp_path, world.replace("[scene]\n", '[scene]\nmodel = "x.obj"\n')))


def test_a_world_figures_controls_are_scene_file_overrides_that_change_it():
    from tonekit.gallery.render import world_file

    s = load_scene("scene_shadows")
    for spec in s.renders:
        real = world_file(s, spec)
        for c in s.controls:
            wrong = world_file(s, spec, c)  # valid dotted keys of the scene file
            assert wrong.to_data() != real.to_data(), c.name
    one = world_file(s, s.renders[0], next(c for c in s.controls if c.name == "one_look"))
    assert {o.preset.name for o in one.objects} == {"classic_toon"}
