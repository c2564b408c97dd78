"""The render plan: its structure for every kind of look, and the executor that runs it.

Byte-for-byte equality of the frames with the renderer before the plan is checked by
``scripts/frame_digests.py`` (digests of every preset, before and after).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from renderer_helpers import quad, solid_tone, uv_sphere
from tonekit.renderer import Look, Renderer
from tonekit.renderer.look import ALPHA_MODES
from tonekit.renderer.plan import (
    BLEND_OVER,
    SPECS,
    Draw,
    FromRule,
    Pass,
    PerMesh,
    State,
    Target,
    ToneShape,
    Value,
    render_plan,
    shade_plan,
)
from tonekit.renderer.programs import define_set

LOOKS = [
    Look(),
    Look(detail_source="depth"),
    Look(detail_source="depth", params={"z_min": 2.0, "r": 3.0}),
    Look(detail_source="focus", alpha="front"),
    Look(alpha="naive", blend=True),
    Look(alpha="layered", outline=True),
    Look(shape="ellipsoid", shape_detail=True),
    Look(x_source="lambert_sum", samples=1),
    Look(pattern_space="object"),
]
TONES = {"object": ToneShape(tam=(6, 1), tam_size=(64, 64))}


def _plans():
    for look in LOOKS:
        tone = TONES.get(look.pattern_space, ToneShape())
        for aovs in (True, False):
            yield look, render_plan(look, tone, aovs=aovs)
            yield look, render_plan(look, tone, aovs=aovs, export=True)


def test_passes_of_each_alpha_mode():
    names = {a: [p.name for p in render_plan(Look(alpha=a)).passes] for a in ALPHA_MODES}
    assert names == {
        "opaque": ["aov", "color", "output"],
        "naive": ["aov", "color", "output"],
        "front": ["aov", "depth", "color", "output"],
        "layered": ["aov", "color", "output"],
    }
    front = render_plan(Look(alpha="front"), aovs=False)
    depth, color = front.passes[:2]
    assert not depth.state.color_write and depth.state.clear_depth == 1.0
    assert color.state == State(depth_test="lequal", depth_write=False, blend=BLEND_OVER)
    assert (depth.targets, depth.depth) == (color.targets, color.depth)  # the same buffers
    layered = render_plan(Look(alpha="layered"), aovs=False)
    assert layered.passes[0].targets == ("color", "oit_weight") and layered.passes[0].depth is None
    assert [p.name for p in render_plan(Look(), aovs=False).passes] == ["color", "output"]


def test_every_sampled_target_is_written_by_an_earlier_pass():
    for look, plan in _plans():
        written: set[str] = set()
        for p in plan.passes:
            for res in p.samples():
                assert res in written or res in plan.inputs, (look, p.name, res)
            written |= set(p.targets) | ({p.depth} if p.depth else set())
        assert plan.output in written
        assert set(plan.targets) == written  # every target is drawn into


def test_every_uniform_of_every_program_has_a_source():
    """A draw holds exactly the uniforms its program's contract names: each a value, a
    rule output, a per-mesh value or a texture; and every rule output is a rule's."""
    for look, plan in _plans():
        for p in plan.passes:
            for d in p.draws:
                spec = SPECS[d.fragment](define_set(d.defines))
                names = spec.required | spec.optional
                assert set(d.uniforms) | set(d.textures) == names, (look, d.program)
                for name, src in d.uniforms.items():
                    if isinstance(src, FromRule):
                        call = plan.rules[src.call]
                        from tonekit.renderer.rules import RULES

                        assert name in RULES[call.rule].sets
                    else:
                        assert isinstance(src, (Value, PerMesh))


def test_a_fixed_parameter_is_a_value_and_an_automatic_one_a_rule():
    auto = render_plan(Look(detail_source="depth", params={"z_min": 2.0}))
    assert auto.rules["depth_range"].args == {"z_min": 2.0, "z_max": None, "r": None}
    fixed = render_plan(Look(detail_source="depth", params={"z_min": 2.0, "z_max": 8.0}))
    assert "depth_range" not in fixed.rules
    color = next(p for p in fixed.passes if p.name == "color").draws[0]
    assert color.uniforms["u_z_min"] == Value(2.0)
    assert color.uniforms["u_log_r"] == Value(pytest.approx(np.log(4.0)))


def test_plan_data_is_plain_json():
    for _look, plan in _plans():
        data = json.loads(json.dumps(plan.to_data()))
        assert data["passes"][-1]["name"] == "output"
        assert set(data["targets"]) == set(plan.targets)


def test_shade_plan_writes_the_frame_itself_without_an_outline():
    direct = shade_plan(Look(), aovs=False)
    assert [p.name for p in direct.passes] == ["gbuffer"]
    assert direct.passes[0].targets == ("output",)
    lined = shade_plan(Look(outline=True), aovs=False)
    assert [p.name for p in lined.passes] == ["gbuffer", "output"]
    assert lined.passes[1].draws[0].textures["u_color"] == "shaded"


@pytest.mark.gl
@pytest.mark.parametrize(
    ("look", "resolves"),
    [
        (Look(), 1),
        (Look(alpha="front"), 1),
        (Look(alpha="layered"), 2),  # the accumulation and the weight, both sampled
        (Look(samples=1), 0),  # single-sample: the output pass samples the target itself
        (Look(alpha="layered", samples=1), 0),
    ],
)
def test_a_multisampled_target_is_resolved_once_a_frame_and_only_when_sampled(look, resolves):
    with Renderer(size=(24, 16)) as r:
        calls = []
        blit = r.ctx.copy_framebuffer

        def counted(dst, src):
            calls.append(src)
            blit(dst, src)

        r.ctx.copy_framebuffer = counted
        for _ in range(3):
            r.render(uv_sphere(12, 6), solid_tone((0.5, 0.5, 0.5, 0.6)), look=look)
        assert len(calls) == 3 * resolves


@pytest.mark.gl
def test_the_aovs_are_views_of_one_read_per_target():
    with Renderer(size=(20, 12)) as r:
        f = r.render(uv_sphere(12, 6), solid_tone((0.5, 0.5, 0.5, 1.0)), look=Look())
    assert f.color.flags["C_CONTIGUOUS"] and f.color.shape == (12, 20, 4)
    assert f.aovs["x"].base is f.aovs["D"].base is f.aovs["coverage"].base
    assert f.aovs["normal"].base is f.aovs["depth"].base
    assert f.aovs["uv"].shape == (12, 20, 2)
    cov = f.aovs["coverage"]
    assert cov[0, 0] == 0.0 and cov[6, 10] == 1.0  # row 0 is the top: background corner


@pytest.mark.gl
def test_a_plan_with_a_pass_of_its_own_runs_on_the_executor_as_it_is():
    """A pass that samples what the plan's last pass wrote (as a shadow pass's map is
    sampled by the colour pass): a new target and a new pass, no executor change."""
    look = Look(samples=1)
    mesh = quad(0.0, half=0.7)
    tone = solid_tone((0.8, 0.4, 0.2, 1.0))
    with Renderer(size=(16, 16)) as r:
        plain = r.render(mesh, tone, look=look, aovs=False)
        plan = render_plan(look, ToneShape(), aovs=False)
        again = Draw("output", "fullscreen.vert.glsl", "composite.frag.glsl", {}, {},
                     {"u_color": "output"}, geometry="fullscreen")  # fmt: skip
        extra = Pass("again", ("again",), None, State(), (again,))
        plan = dataclasses.replace(
            plan,
            targets={**plan.targets, "again": Target()},
            passes=(*plan.passes, extra),
            output="again",
        )
        import tonekit.renderer.renderer as executor

        original = executor.render_plan
        executor.render_plan = lambda *a, **k: plan  # the render's own plan, extended
        try:
            twice = r.render(mesh, tone, look=look, aovs=False)
        finally:
            executor.render_plan = original
    # the output pass applied to its own output: sRGB encoding of the (straight) frame
    c = plain.color.astype(np.float64)
    a = np.clip(c[..., 3:], 0, 1)
    rgb = np.where(a > 0, c[..., :3] / np.where(a > 0, a, 1), 0)
    want = np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * np.power(rgb, 1 / 2.4) - 0.055)
    np.testing.assert_allclose(twice.color[..., :3], want, atol=2e-6)
    assert np.abs(twice.color - plain.color).max() > 0.05  # the extra pass did something
