"""Scene files: the schema (every error names its key path), the paths a scene names (one
resolution, confined to a root), transforms, glTF node transforms and per-material looks,
and the loaded scene's drawables."""

from __future__ import annotations

import math
import os
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tonekit.scenes import (
    OutsideRootError,
    SceneError,
    SceneFile,
    euler_xyz,
    load_scene_file,
    resolve_path,
)

BASE = """
[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "classic_toon"
translate = [0.0, 1.0, 0.0]
scale = 0.5

[[objects]]
name = "ground"
model = "builtin:plane"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 2.0

[[lights]]
direction = [-0.5, 1.0, 0.3]
shadows = true
"""


def scene(text: str = BASE, **kw) -> SceneFile:
    return SceneFile.from_text(textwrap.dedent(text), **kw)


def test_a_scene_file_reads_objects_lights_and_defaults():
    s = scene()
    assert [o.name for o in s.objects] == ["ball", "ground"]
    assert [o.index for o in s.objects] == [0, 1]
    assert s.objects[1].preset.name == "default"  # no preset: the default one
    assert s.light_specs[0]["shadows"] is True and s.light_specs[0]["shadow_softness"] == 1.0
    assert s.render.size == (512, 512) and s.render.samples == 4 and s.render.outline is None
    assert s.camera is None and s.frames == 1
    lights = s.lights(0)
    assert lights[0].shadows and lights[0].kind == "directional"


@pytest.mark.parametrize(
    ("change", "key", "words"),
    [
        (
            "[[objects]]\nname = 'x'\nmodel = 'builtin:torus'\nprest = 'hologram'\n",
            "objects[2].prest",
            "did you mean 'preset'",
        ),
        (
            "[[objects]]\nname = 'x'\nmodel = 'builtin:torus'\npreset = 'holgram'\n",
            "objects[2].preset",
            "did you mean 'hologram'",
        ),
        (
            "[[objects]]\nname = 'x'\nmodel = 'builtin:torus'\n[objects.look]\nalpah = 'front'\n",
            "objects[2].look.alpah",
            "did you mean 'alpha'",
        ),
        (
            "[[objects]]\nname = 'x'\nmodel = 'builtin:torus'\n"
            "[objects.look]\nalpha = 'sometimes'\n",
            "objects[2].look.alpha",
            "opaque",
        ),
        (
            "[[objects]]\nname = 'x'\nmodel = 'builtin:torus'\nscale = -1.0\n",
            "objects[2].scale",
            "-1",
        ),
        ("[[objects]]\nname = 'ball'\nmodel = 'builtin:torus'\n", "objects[2].name", "unique"),
        ("[[objects]]\nname = 'a/b'\nmodel = 'builtin:torus'\n", "objects[2].name", "letters"),
        (
            "[[objects]]\nname = 'x'\nmodel = 'builtin:torus'\nrotate_deg = [1, 2]\n",
            "objects[2].rotate_deg",
            "3",
        ),
        ("[render]\nsize = [0, 10]\n", "render.size", "0"),
        ("[render]\nsamples = 3\n", "render.samples", "3"),
        ("[render]\noutline = { widht = 2 }\n", "render.outline.widht", "width"),
        (
            "[[lights]]\ndirection = [0, 1, 0]\nshadow_softness = 99.0\n",
            "lights[1].shadow_softness",
            "99",
        ),
        ("[camera]\nfov_y_deg = 500\n", "camera.fov_y_deg", "500"),
        ("[scnee]\n", "scnee", "did you mean 'scene'"),
    ],
)
def test_every_error_names_its_key_path(change, key, words):
    with pytest.raises(SceneError) as info:
        scene(BASE + "\n" + change)
    got = info.value.key
    assert got == key or got.startswith(key + "["), str(info.value)  # render.size[0]
    assert got in str(info.value) and words in str(info.value), str(info.value)


def test_more_than_four_shadow_casting_lights_are_refused():
    lights = "".join(f"[[lights]]\ndirection = [{i}, 1, 0]\nshadows = true\n" for i in range(4))
    with pytest.raises(SceneError, match=r"lights\[4\].shadows: 5 lights cast shadows"):
        scene(BASE + lights)


def test_a_scene_needs_objects():
    with pytest.raises(SceneError, match="objects"):
        scene("[scene]\nsummary = 'empty'\n")


def test_paths_are_relative_to_the_scene_file(tmp_path):
    (tmp_path / "models").mkdir()
    import trimesh
    from tonekit.renderer import load_model

    trimesh.creation.box((1, 1, 1)).export(tmp_path / "models" / "box.obj")
    preset = tmp_path / "looks" / "mine.toml"
    preset.parent.mkdir()
    preset.write_text(
        (Path(__file__).parents[3] / "tonekit/presets/data/hologram.toml").read_text()
    )
    f = tmp_path / "scenes" / "s.toml"
    f.parent.mkdir()
    f.write_text(
        "[[objects]]\nname = 'box'\nmodel = '../models/box.obj'\npreset = '../looks/mine.toml'\n"
    )
    s = load_scene_file(f)
    assert s.objects[0].model == str((tmp_path / "models" / "box.obj").resolve())
    assert s.objects[0].preset.path == preset.resolve()
    assert len(load_model(s.objects[0].model)) == 1
    loaded = s.load(size=(16, 16))
    assert loaded.drawables[0].look.detail_source == "depth"  # hologram's


def test_a_root_confines_every_path_the_scene_names(tmp_path):
    work = tmp_path / "work"
    (work / "models").mkdir(parents=True)
    outside = tmp_path / "secret"
    outside.mkdir()
    import trimesh

    trimesh.creation.box((1, 1, 1)).export(outside / "box.obj")
    trimesh.creation.box((1, 1, 1)).export(work / "models" / "box.obj")
    os.symlink(outside / "box.obj", work / "models" / "link.obj")
    scene_path = work / "s.toml"

    def write(model, preset="classic_toon"):
        scene_path.write_text(f"[[objects]]\nname = 'o'\nmodel = '{model}'\npreset = '{preset}'\n")

    write("models/box.obj")
    assert load_scene_file(scene_path, root=work).objects[0].model.endswith("box.obj")
    for model in ("../secret/box.obj", str(outside / "box.obj"), "models/link.obj"):
        write(model)
        with pytest.raises(OutsideRootError) as info:
            load_scene_file(scene_path, root=work)
        assert info.value.key == "objects[0].model" and info.value.path == model
        assert "outside the folder" in str(info.value)
        load_scene_file(scene_path)  # without a root the same file loads
    # a preset file outside, and a preset inside whose texture file is outside
    (outside / "p.toml").write_text("[preset]\nsummary = 's'\n[texture]\ngenerator = 'cel'\n")
    write("models/box.obj", "../secret/p.toml")
    with pytest.raises(OutsideRootError, match=r"objects\[0\].preset"):
        load_scene_file(scene_path, root=work)
    from tonekit import io

    io.write_image(outside / "tone.png", np.ones((4, 8, 4), np.float32))
    (work / "p.toml").write_text(
        f"[preset]\nsummary = 's'\n[texture]\nfile = '{outside}/tone.png'\n"
    )
    write("models/box.obj", "p.toml")
    with pytest.raises(OutsideRootError, match=r"texture.file"):
        load_scene_file(scene_path, root=work)
    # the scene file itself
    with pytest.raises(OutsideRootError):
        load_scene_file(outside / ".." / "work" / ".." / "secret" / "p.toml", root=work)


def test_resolve_path_is_the_one_resolution(tmp_path):
    assert resolve_path("a/../b.obj", base=tmp_path, key="k") == (tmp_path / "b.obj").resolve()
    assert resolve_path("b.obj", base=tmp_path, root=tmp_path, key="k").parent == tmp_path.resolve()
    with pytest.raises(OutsideRootError, match="k: '../x' is outside"):
        resolve_path("../x", base=tmp_path, root=tmp_path, key="k")


def test_the_transform_scales_then_rotates_xyz_then_translates():
    r = euler_xyz((90, 0, 0))  # about x: y -> z
    np.testing.assert_allclose(r @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    r = euler_xyz((90, 90, 0))  # x first, then the world y: (0, 1, 0) -> (0, 0, 1) -> (1, 0, 0)
    np.testing.assert_allclose(r @ [0, 1, 0], [1, 0, 0], atol=1e-12)
    s = scene(
        "[[objects]]\nname = 'o'\nmodel = 'builtin:sphere'\ntranslate = [1, 2, 3]\n"
        "rotate_deg = [0, 90, 0]\nscale = 2.0\n"
    )
    m = s.objects[0].transform
    np.testing.assert_allclose(m @ [1, 0, 0, 1], [1, 2, 1, 1], atol=1e-12)  # (2,0,0) -> (0,0,-2)
    loaded = s.load(size=(16, 16))
    np.testing.assert_allclose(loaded.bounds, [[-1, 0, 1], [3, 4, 5]], atol=1e-5)
    world = loaded.objects[0].meshes[0]
    np.testing.assert_allclose(np.linalg.norm(world.normals, axis=1), 1.0, atol=1e-5)


def _two_material_gltf(path: Path) -> None:
    import trimesh
    from trimesh.visual import TextureVisuals
    from trimesh.visual.material import PBRMaterial

    body = trimesh.creation.box((1, 1, 1))
    body.visual = TextureVisuals(material=PBRMaterial(name="Body", baseColorFactor=[255] * 4))
    wheel = trimesh.creation.icosphere(2, 0.4)
    wheel.visual = TextureVisuals(material=PBRMaterial(name="Wheel", baseColorFactor=[255] * 4))
    s = trimesh.Scene()
    s.add_geometry(
        body, node_name="body", transform=trimesh.transformations.translation_matrix([0, 0.5, 0])
    )
    s.add_geometry(
        wheel,
        node_name="wheel",
        transform=trimesh.transformations.translation_matrix([1.5, 0.4, 0]),
    )
    s.export(path)


def test_a_gltf_keeps_its_node_transforms_and_its_materials_take_their_own_looks(tmp_path):
    _two_material_gltf(tmp_path / "car.glb")
    text = """
    [[objects]]
    name = "car"
    model = "car.glb"
    preset = "classic_toon"
    translate = [0.0, 0.0, 2.0]
    [objects.materials."Wheel"]
    preset = "hatching_tam"
    [objects.materials."Body"]
    look = { x_source = "half_lambert" }
    """
    (tmp_path / "s.toml").write_text(textwrap.dedent(text))
    loaded = load_scene_file(tmp_path / "s.toml").load(size=(32, 32))
    names = [d.name for d in loaded.drawables]
    assert names == ["car/Wheel", "car/Body"]
    wheel, body = loaded.drawables
    assert wheel.look.pattern_space != "tone" and body.look.x_source == "half_lambert"
    assert {d.object for d in loaded.drawables} == {0}
    # node transforms kept, then the object's own
    np.testing.assert_allclose(body.bounds, [[-0.5, 0, 1.5], [0.5, 1, 2.5]], atol=1e-5)
    np.testing.assert_allclose(wheel.bounds.mean(axis=0), [1.5, 0.4, 2.0], atol=1e-5)
    part = loaded.objects[0].parts[1]
    assert part.material == "Body" and part.model_meshes[0].bounds[0][2] == pytest.approx(-0.5)


def test_a_material_the_model_does_not_have_is_refused_with_the_closest(tmp_path):
    _two_material_gltf(tmp_path / "car.glb")
    (tmp_path / "s.toml").write_text(
        "[[objects]]\nname = 'car'\nmodel = 'car.glb'\n"
        "[objects.materials.Wheels]\npreset = 'hologram'\n"
    )
    s = load_scene_file(tmp_path / "s.toml")
    with pytest.raises(SceneError) as info:
        s.load(size=(16, 16))
    assert info.value.key == "objects[0].materials.Wheels"
    assert "did you mean 'Wheel'" in str(info.value)


def test_objects_with_one_preset_share_one_texture_and_are_one_batch():
    from tonekit.renderer import Renderer

    s = scene(
        BASE.replace(
            "rotate_deg = [-90.0, 0.0, 0.0]",
            'rotate_deg = [-90.0, 0.0, 0.0]\npreset = "classic_toon"',
        )
    )
    loaded = s.load(size=(32, 32))
    a, b = loaded.drawables
    assert a.tone is b.tone and a.look == b.look
    with Renderer(size=(32, 32)) as r:
        f = loaded.render(r, aovs=True)
    assert f.info["batches"] == [["ball", "ground"]]
    assert set(np.unique(f.aovs["object"])) == {-1, 0, 1}


def test_the_default_camera_frames_every_object():
    from tonekit.renderer import Renderer

    s = scene()
    loaded = s.load(size=(48, 32))
    with Renderer(size=(48, 32)) as r:
        f = loaded.render(r, aovs=True)
    obj = f.aovs["object"]
    assert (obj == 0).any() and (obj == 1).any()
    border = np.concatenate([obj[0], obj[-1], obj[:, 0], obj[:, -1]])
    assert (border == -1).all()  # nothing cut by the frame's edges


def test_a_camera_table_places_the_camera_and_options_replace_it():
    s = scene(
        BASE + "\n[camera]\neye = [0.0, 2.0, 6.0]\ntarget = [0.0, 0.5, 0.0]\nfov_y_deg = 30\n"
    )
    loaded = s.load(size=(16, 16))
    assert loaded.camera.eye == (0.0, 2.0, 6.0) and loaded.camera.fov == 30.0
    moved = s.load(size=(16, 16), eye=(4.0, 4.0, 4.0))
    assert moved.camera.eye == (4.0, 4.0, 4.0) and moved.camera.target != (0.0, 0.5, 0.0)
    framed = s.load(size=(16, 16), view=(1.0, 0.0, 0.0))
    assert framed.camera.eye[0] > 1.0 and abs(framed.camera.eye[2]) < 1e-9
    with pytest.raises(SceneError, match="camera.target: needs camera.eye"):
        scene(BASE + "\n[camera]\ntarget = [0.0, 0.5, 0.0]\n").load(size=(16, 16))


def test_a_scene_round_trips_through_its_toml_and_pickles():
    import pickle

    s = scene(BASE + "\n[render]\noutline = { width = 2.0 }\n")
    again = SceneFile.from_text(s.to_toml())
    assert [o.name for o in again.objects] == ["ball", "ground"]
    assert again.render == s.render
    p = pickle.loads(pickle.dumps(s))
    assert p.render == s.render and p.light_specs == s.light_specs
    assert math.isclose(p.objects[0].scale, 0.5)


def test_overrides_are_checked_like_the_file():
    s = scene()
    assert s.override({"render.size": [64, 48]}).render.size == (64, 48)
    with pytest.raises(SceneError, match="render.size"):
        s.override({"render.size": [64]})
    assert s.override({"animation.frames": 5}).frames == 5


def test_an_override_reaches_an_entry_of_an_array_by_its_number():
    s = scene()
    t = s.override({"objects.1.preset": "hologram", "lights.0.shadows": False})
    assert [o.preset.name for o in t.objects] == [s.objects[0].preset.name, "hologram"]
    assert t.light_specs[0]["shadows"] is False
    assert s.objects[1].preset.name != "hologram"  # the original is unchanged
    with pytest.raises(SceneError, match=r"'objects.5.preset': expected an entry 0 to 1"):
        s.override({"objects.5.preset": "hologram"})
    with pytest.raises(SceneError, match=r"'objects.x.preset': expected an entry"):
        s.override({"objects.x.preset": "hologram"})
    with pytest.raises(SceneError, match=r"objects\[1\].preset.*hologra"):
        s.override({"objects.1.preset": "hologra"})
