"""Several objects in one frame: each its own program and tone texture, one depth buffer,
alpha modes across objects, outlines between objects, the AOVs ``object`` and ``shadow``,
batches of objects that share a look."""

from __future__ import annotations

import numpy as np
import pytest
from renderer_helpers import quad, solid_tone, uv_sphere
from tonekit.renderer import Camera, Drawable, FrameSettings, Light, Look, RendererError
from tonekit.renderer.plan import PlanPart, ToneShape, scene_plan, shadow_slots

SIZE = (64, 64)
CAM = Camera(eye=(0, 0, 4), target=(0, 0, 0), fov=40, near=0.5, far=10)
LIGHT = [Light.directional((0.0, 0.0, 1.0))]
FLAT = FrameSettings(samples=1, background=(0.0, 0.0, 0.0, 1.0))
RED, GREEN, BLUE = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0)


@pytest.fixture(scope="module")
def r():
    from tonekit.renderer import Renderer

    try:
        renderer = Renderer(size=SIZE)
    except RendererError as exc:
        pytest.skip(f"no OpenGL context: {exc}")
    yield renderer
    renderer.release()


def _d(mesh, rgba, *, look=None, obj=0, name=None, **kw):
    return Drawable(
        (mesh,), solid_tone(rgba), look or Look(), object=obj, name=name or mesh.name, **kw
    )


def test_each_object_is_drawn_with_its_own_tone_texture_in_one_depth_buffer(r):
    front = quad(0.5, half=0.5, name="front")  # nearer, smaller
    back = quad(0.0, half=1.0, name="back")
    f = r.render_scene(
        [_d(front, RED, obj=0), _d(back, GREEN, obj=1)], camera=CAM, lights=LIGHT, frame=FLAT
    )
    obj = f.aovs["object"]
    c = f.color[..., :3]
    assert (obj == 0).sum() > 100 and (obj == 1).sum() > 100 and (obj == -1).sum() > 100
    assert np.abs(c[obj == 0] - [1, 0, 0]).max() < 1e-6
    assert np.abs(c[obj == 1] - [0, 1, 0]).max() < 1e-6
    # drawn in the other order the nearer one still hides the farther: one depth buffer
    g = r.render_scene(
        [_d(back, GREEN, obj=1), _d(front, RED, obj=0)], camera=CAM, lights=LIGHT, frame=FLAT
    )
    np.testing.assert_array_equal(g.aovs["object"], obj)
    np.testing.assert_array_equal(g.color, f.color)


def test_front_alpha_blends_only_the_nearest_surface_across_objects(r):
    """Two half-transparent quads over an opaque one: with ``front`` the nearer quad hides
    the farther one (only the nearest surface is blended over what is behind), with
    ``naive`` the farther one shows through."""
    a = quad(0.5, half=0.5, name="a")
    b = quad(0.25, half=0.9, name="b")  # behind all of a
    wall = quad(0.0, half=1.5, name="wall")
    out = {}
    for mode in ("front", "naive"):
        look = Look(alpha=mode)
        ds = [
            _d(b, (0, 1, 0, 0.5), look=look, obj=1),
            _d(a, (1, 0, 0, 0.5), look=look, obj=0),
            _d(wall, (0, 0, 1, 1), obj=2),
        ]
        out[mode] = r.render_scene(ds, camera=CAM, lights=LIGHT, frame=FLAT)
    both = out["front"].aovs["object"] == 0
    assert both.sum() > 200
    front = out["front"].color[both]
    naive = out["naive"].color[both]
    assert front[:, 1].max() < 1e-3  # no green: the farther quad is hidden
    assert front[:, 0].min() > 0.5 and front[:, 2].min() > 0.5  # red over the blue wall
    assert naive[:, 1].min() > 0.2  # naive: the green one shows through (drawn first)


def test_layered_alpha_is_order_independent_across_objects_and_lies_over_opaque_ones(r):
    a = quad(0.5, half=0.5, name="a")
    b = quad(0.25, half=0.9, name="b")  # behind all of a
    wall = quad(0.0, half=1.5, name="wall")
    look = Look(alpha="layered")
    la, lb = _d(a, (1, 0, 0, 0.5), look=look, obj=0), _d(b, (0, 1, 0, 0.5), look=look, obj=1)
    w = _d(wall, (0, 0, 1, 1), obj=2)
    f1 = r.render_scene([la, lb, w], camera=CAM, lights=LIGHT, frame=FLAT)
    f2 = r.render_scene([w, lb, la], camera=CAM, lights=LIGHT, frame=FLAT)
    both = f1.aovs["object"] == 0
    np.testing.assert_allclose(f1.color[both], f2.color[both], atol=1e-5)
    c = f1.color[both]
    assert c[:, 0].min() > 0.2 and c[:, 1].min() > 0.2 and c[:, 2].min() > 0.1
    # a layered quad behind the opaque wall is hidden by it
    hidden = _d(quad(-0.5, half=0.6, name="behind"), (1, 0, 0, 0.5), look=look, obj=3)
    f3 = r.render_scene([w, hidden], camera=CAM, lights=LIGHT, frame=FLAT)
    assert np.abs(f3.color[..., :3][f3.aovs["object"] == 2] - [0, 0, 1]).max() < 1e-6


def test_outline_follows_the_edges_between_objects():
    """Two quads side by side at one depth, one normal: one object has no line between
    them, two objects have one."""
    from tonekit.renderer import Mesh, Renderer

    left = quad(0.0, half=0.5, name="left")
    left.positions = left.positions + np.float32([-0.5, 0, 0])
    right = quad(0.0, half=0.5, name="right")
    right.positions = right.positions + np.float32([0.5, 0, 0])
    frame = FrameSettings(samples=1, outline={"width": 1.0}, background=(0, 0, 0, 1))
    white = (1, 1, 1, 1)
    one = Mesh(
        positions=np.concatenate([left.positions, right.positions]),
        normals=np.concatenate([left.normals, right.normals]),
        indices=np.concatenate([left.indices, right.indices + len(left.positions)]),
        name="one",
    )
    with Renderer(size=SIZE) as r:
        joined = r.render_scene([_d(one, white)], camera=CAM, lights=LIGHT, frame=frame)
        split = r.render_scene(
            [_d(left, white, obj=0), _d(right, white, obj=1)], camera=CAM, lights=LIGHT, frame=frame
        )
    middle = slice(24, 40), slice(30, 34)  # rows and the columns around x = 0
    assert joined.color[middle][..., 0].min() > 0.99  # no line inside one object
    assert split.color[middle][..., 0].min() < 0.01  # a line where the objects meet


def test_objects_that_share_a_look_are_one_batch_and_draw_the_same_pixels(r):
    tone = solid_tone((0.8, 0.4, 0.2, 1.0))
    meshes = [
        uv_sphere(24, 12, radius=0.3, centre=(x, 0, 0), name=f"s{i}")
        for i, x in enumerate((-0.8, 0.0, 0.8))
    ]
    shared = [Drawable((m,), tone, Look(), object=i, name=m.name) for i, m in enumerate(meshes)]
    f = r.render_scene(shared, camera=CAM, lights=LIGHT)
    assert f.info["batches"] == [["s0", "s1", "s2"]]
    own = [Drawable((m,), tone.copy(), Look(), object=i, name=m.name) for i, m in enumerate(meshes)]
    g = r.render_scene(own, camera=CAM, lights=LIGHT)
    assert g.info["batches"] == [["s0"], ["s1"], ["s2"]]
    np.testing.assert_array_equal(f.color, g.color)
    np.testing.assert_array_equal(f.aovs["object"], g.aovs["object"])
    assert set(np.unique(f.aovs["object"])) == {-1, 0, 1, 2}
    # a shape abstraction of each object's own bounds is never batched
    look = Look(shape="sphere")
    h = r.render_scene(
        [Drawable((m,), tone, look, object=i, name=m.name) for i, m in enumerate(meshes)],
        camera=CAM,
        lights=LIGHT,
    )
    assert h.info["batches"] == [["s0"], ["s1"], ["s2"]]


def test_a_frame_of_one_drawable_draws_what_render_draws(r):
    """render() is the one-object frame: its look's background, samples and outline."""
    sphere = uv_sphere(48, 24, radius=0.8)
    look = Look(detail_source="depth", outline=True, samples=1, background=(0.2, 0.3, 0.4, 1))
    tone = np.random.default_rng(0).random((8, 16, 4)).astype(np.float32)
    tone[..., 3] = 1
    a = r.render(sphere, tone, camera=CAM, lights=LIGHT, look=look)
    frame = FrameSettings(background=look.background, samples=1, outline=look.outline)
    b = r.render_scene(
        [Drawable((sphere,), tone, look, name="sphere")], camera=CAM, lights=LIGHT, frame=frame
    )
    np.testing.assert_allclose(a.color, b.color, atol=1e-6)
    for name in a.aovs:
        np.testing.assert_allclose(a.aovs[name], b.aovs[name], atol=1e-6)
    assert set(b.aovs) - set(a.aovs) == {"object", "shadow"}


def test_the_shadow_aov_is_one_where_nothing_blocks_and_zero_where_there_is_nothing(r):
    sphere = uv_sphere(48, 24, radius=0.8)
    f = r.render_scene([_d(sphere, RED)], camera=CAM, lights=LIGHT)
    on = f.aovs["coverage"] > 0
    assert (f.aovs["shadow"][on] == 1).all() and (f.aovs["shadow"][~on] == 0).all()
    assert (f.aovs["object"][~on] == -1).all()


def test_bad_drawables_are_refused_by_name(r):
    sphere = uv_sphere(8, 4)
    with pytest.raises(RendererError, match="unique"):
        r.render_scene([_d(sphere, RED, name="a"), _d(sphere, GREEN, name="a")])
    with pytest.raises(RendererError, match="non-empty list"):
        r.render_scene([])
    with pytest.raises(RendererError, match="look must be a tonekit.renderer.Look"):
        Drawable((sphere,), solid_tone(RED), "look")


def _parts(*looks):
    return [PlanPart(f"p{i}", look, ToneShape()) for i, look in enumerate(looks)]


def test_scene_plan_passes_of_mixed_alpha_modes():
    frame = FrameSettings()
    names = lambda plan: [p.name for p in plan.passes]  # noqa: E731
    same = scene_plan(_parts(Look(alpha="front"), Look(alpha="front", blend=True)), frame)
    assert names(same) == ["aov", "depth", "color", "output"]
    assert [d.program for d in same.passes[2].draws] == ["look.p0", "look.p1"]
    mixed = scene_plan(
        _parts(Look(), Look(alpha="front"), Look(alpha="naive"), Look(alpha="layered")), frame
    )
    assert names(mixed) == [
        "aov",
        "color",
        "depth",
        "color_front",
        "color_naive",
        "color_layered",
        "output",
    ]
    out = mixed.passes[-1].draws[0]
    assert out.textures["u_under"] == "color" and out.textures["u_color"] == "oit_accum"
    assert set(mixed.inputs) == {"tone.p0", "tone.p1", "tone.p2", "tone.p3"}
    assert mixed.aovs["object"] == ("aov_d", 0, 1)


def test_scene_plan_shadow_passes_and_their_rule():
    lights = [
        Light.directional((0, 1, 0), shadows=True),
        Light.point((0, 3, 0), shadows=True),
        Light.directional((1, 1, 0)),
    ]
    slots = shadow_slots(lights, 512)
    plan = scene_plan(_parts(Look(), Look(x_source="lambert_sum")), FrameSettings(), shadows=slots)
    names = [p.name for p in plan.passes]
    assert names[:7] == ["shadow0", *(f"shadow1_{f}" for f in range(6))]
    assert plan.targets["shadow1"].size == (768, 512) and plan.targets["shadow0"].size == (512,) * 2
    assert plan.rules["shadows"].args == {"slots": ((0, 512), (1, 256))}
    views = [p.draws[0].uniforms["u_view_proj"] for p in plan.passes[:7]]
    assert [v.index for v in views] == list(range(7))
    assert [p.state.viewport for p in plan.passes[1:7]][3] == (0, 256, 256, 256)
    color = next(p for p in plan.passes if p.name == "color")
    # lambert reads the key light's slot, lambert_sum every slot
    assert color.draws[0].textures.get("u_shadow_map0") == "shadow0"
    assert color.draws[1].textures.get("u_shadow_map1") == "shadow1"
    import json

    json.dumps(plan.to_data())  # plain data
