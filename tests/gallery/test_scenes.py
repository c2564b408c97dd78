"""Gallery scene files: every figure is there, valid, and points at real presets and metrics."""

from __future__ import annotations

import math

import pytest

from gallery import load_scene, scene_names
from gallery.scene import Expectation, SceneError
from gallery.signatures import SIGNATURES
from gallery.table1 import load_table_spec
from tonekit.presets import load_preset

FIGURES = ["fig01", "fig03", "fig04", "fig07", "fig08", "fig09", "fig11", "fig12", "fig13",
           "fig14", "fig16", "fig17", "fig18", "fig19", "fig20"]  # fmt: skip


def test_every_paper_figure_has_a_scene():
    assert scene_names() == FIGURES


@pytest.mark.parametrize("fid", FIGURES)
def test_scene_is_valid(fid):
    s = load_scene(fid)
    assert s.id == fid and s.caption and s.paper and s.expect
    assert s.signature in SIGNATURES
    preset = load_preset(s.preset_ref())
    for spec in s.renders:  # overrides validate against the preset schema
        preset.override(s.overrides).override(spec.overrides)
    for e in s.expect:
        assert e.min is not None or e.max is not None
        assert e.why, f"{fid}: expectation of {e.metric} must say what it means"


def test_figures_that_need_two_renders_have_them():
    assert [r.name for r in load_scene("fig08").renders] == ["off", "on"]
    assert {"naive", "front"} <= {r.name for r in load_scene("fig11").renders}
    assert {"main", "key", "moved"} <= {r.name for r in load_scene("fig07").renders}


def test_eq2_reading_is_documented():
    notes = load_scene("fig07").notes
    assert "light_direction_normal" in notes and "light_direction_key" in notes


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


def test_table1_spec():
    spec = load_table_spec()
    names = [m["name"] for m in spec["methods"]]
    assert names[0] == "Original X-Toon" and len(names) == 5
    base = load_preset(spec["table"]["base_preset"])
    for m in spec["methods"]:
        base.override(m["overrides"])  # every method is a valid variant of the base
