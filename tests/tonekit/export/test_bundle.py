"""The files every export holds, the refusals, and the folder written whole or not at all."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

sys.path.insert(0, str(Path(__file__).parent))

from export_helpers import scene_for  # noqa: E402
from tonekit.renderer.look import LOOK_FIELDS  # noqa: E402
from tonekit.renderer.uniforms import OUTPUT_UNIFORMS, UNIFORMS  # noqa: E402

from tonekit.cli import cli  # noqa: E402
from tonekit.export import ExportError, export_look, export_scene  # noqa: E402
from tonekit.export.gltf import accessor_array, read_glb  # noqa: E402
from tonekit.export.support import TARGETS, check_look, shader_field  # noqa: E402


@pytest.fixture(scope="module")
def blend_scene():
    return scene_for("texture_blend", size=(96, 64))


@pytest.fixture(scope="module")
def blend_export(tmp_path_factory, blend_scene):
    return export_scene(blend_scene, tmp_path_factory.mktemp("b") / "out", target="glsl")


def test_glb_holds_the_exact_normals_tonekit_shades_with(blend_export, blend_scene):
    doc, blob = read_glb((blend_export / "model.glb").read_bytes())
    assert len(doc["meshes"]) == len(blend_scene.meshes)
    for gl_mesh, mesh in zip(doc["meshes"], blend_scene.meshes, strict=True):
        attrs = gl_mesh["primitives"][0]["attributes"]
        np.testing.assert_array_equal(accessor_array(doc, blob, attrs["POSITION"]), mesh.positions)
        np.testing.assert_array_equal(accessor_array(doc, blob, attrs["NORMAL"]), mesh.normals)
        uv = accessor_array(doc, blob, attrs["TEXCOORD_0"])
        np.testing.assert_allclose(uv[:, 1], 1.0 - mesh.uvs[:, 1], atol=1e-7)  # glTF's v
        idx = accessor_array(doc, blob, gl_mesh["primitives"][0]["indices"]).reshape(-1, 3)
        np.testing.assert_array_equal(idx, mesh.indices)


def test_glb_loads_in_trimesh_with_its_texture(blend_export, blend_scene):
    import trimesh

    loaded = trimesh.load(blend_export / "model.glb", process=False, force="scene")
    geoms = list(loaded.geometry.values())
    assert sum(len(g.vertices) for g in geoms) == sum(len(m.positions) for m in blend_scene.meshes)
    assert any(getattr(g.visual.material, "baseColorTexture", None) is not None for g in geoms)


def test_look_json_has_every_uniform_with_value_type_and_meaning(blend_export, blend_scene):
    look = json.loads((blend_export / "look.json").read_text())
    assert look["look"] == blend_scene.settings.look.to_data()
    assert {"u_view_proj", "u_eye", "u_key_light", "u_c", "u_base_color"} <= set(look["uniforms"])
    for name, u in look["uniforms"].items():
        table = UNIFORMS if name in UNIFORMS else OUTPUT_UNIFORMS  # every exported program's
        assert u["type"] == table[name].glsl and u["meaning"] and "value" in u
    assert look["uniforms"]["u_c"]["value"] == 1.0
    assert look["defines"]["USE_BLEND"] is None and "X_SOURCE_LAMBERT" in look["defines"]
    assert look["tone"]["width"] == 256 and look["tone"]["height"] == 16  # the preset's shape


def test_scene_json_is_the_render_camera_and_lights(blend_export, blend_scene):
    scene = json.loads((blend_export / "scene.json").read_text())
    cam = blend_scene.camera
    assert scene["size"] == [96, 64]
    np.testing.assert_allclose(scene["camera"]["eye"], cam.eye)
    np.testing.assert_allclose(scene["camera"]["target"], cam.target)
    assert scene["camera"]["fov"] == cam.fov
    key = blend_scene.settings.lights[0][0]
    assert scene["lights"][0] == {"kind": key.kind, "vector": list(key.vector),
                                  "intensity": key.intensity, "shadows": False,
                                  "shadow_softness": key.shadow_softness}  # fmt: skip


def test_an_export_is_the_same_bytes_twice(tmp_path, blend_scene):
    a = export_scene(blend_scene, tmp_path / "a", target="threejs")
    b = export_scene(blend_scene, tmp_path / "b", target="threejs")
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    for rel in files:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel


def test_animated_tone_frames_are_stacked_in_one_png(tmp_path):
    out = export_look(tmp_path / "holo", target="glsl", preset="dissolve", size=(64, 64))
    look = json.loads((out / "look.json").read_text())
    from tonekit import io

    tone = io.read_image(out / "tone.png")
    assert look["tone"]["frames"] > 1
    assert tone.shape[0] == look["tone"]["height"] * look["tone"]["frames"]
    assert {"u_tone_frames", "u_tone_frame_count"} <= set(look["uniforms"])


def test_an_outline_brings_the_aov_pass_and_its_output_uniforms(tmp_path):
    out = export_look(tmp_path / "o", target="glsl", preset="classic_toon", size=(32, 32),
                      changes={"look.outline": {"width": 2.5, "color": [1, 0, 0]}})  # fmt: skip
    look = json.loads((out / "look.json").read_text())
    passes = {p["name"]: p for p in look["plan"]["passes"]}
    assert "aov" in passes and "u_view" in look["uniforms"]
    (output,) = passes["output"]["draws"]
    assert output["defines"] == {"USE_OUTLINE": None}
    assert output["textures"] == {"u_color": "color", "u_aov_a": "aov_a", "u_aov_b": "aov_b"}
    u = output["uniforms"]
    assert u["u_outline_radius"]["value"] == 3 and u["u_outline_color"]["value"] == [1, 0, 0]
    for dialect in ("330", "es300"):
        names = sorted(p.name for p in (out / "glsl" / dialect).iterdir())
        assert names == ["aov.frag", "aov.vert", "look.frag", "look.vert", "output.frag",
                         "output.vert"]  # fmt: skip
        assert "#define PASS_AOV" in (out / "glsl" / dialect / "aov.frag").read_text()
        assert "#define USE_OUTLINE" in (out / "glsl" / dialect / "output.frag").read_text()
    plain = export_look(tmp_path / "p", target="glsl", preset="classic_toon", size=(32, 32))
    assert not (plain / "glsl" / "330" / "aov.vert").exists()


@pytest.mark.parametrize(
    ("changes", "field"),
    [({"look.alpha": "naive"}, "look.alpha"), ({"look.per_vertex": True}, "look.per_vertex")],
)
def test_what_a_target_cannot_express_is_refused_by_name(tmp_path, changes, field):
    with pytest.raises(ExportError) as info:
        export_look(tmp_path / "x", target="blender", preset="classic_toon", changes=changes,
                    size=(32, 32))  # fmt: skip
    assert info.value.key == field and "blender" in str(info.value)
    assert not (tmp_path / "x").exists() and not list(tmp_path.iterdir())  # nothing half-written


def test_a_tonal_art_map_is_written_as_its_drawn_mips(tmp_path):
    from tonekit.renderer.gpu import premultiplied_linear

    from tonekit import io
    from tonekit.presets import load_preset

    out = export_look(tmp_path / "tam", target="glsl", preset="hatching_tam", size=(32, 32))
    look = json.loads((out / "look.json").read_text())
    tam = load_preset("hatching_tam").make_texture()
    tone = look["tone"]
    assert tone["kind"] == "art_map" and len(tone["mips"]) == len(tam.mips)
    assert (tone["levels"], tone["rows"]) == (tam.levels, tam.rows)
    assert "PATTERN_OBJECT" in look["defines"] and "u_tam_shape" in look["uniforms"]
    data = (out / tone["data"]).read_bytes()
    for m, (entry, mip) in enumerate(zip(tone["mips"], tam.mips, strict=True)):
        layers = mip.reshape(-1, *mip.shape[2:])
        raw = np.frombuffer(data[entry["offset"] : entry["offset"] + entry["bytes"]], "<f2")
        np.testing.assert_allclose(raw.reshape(layers.shape), premultiplied_linear(layers),
                                   atol=1e-3)  # fmt: skip
        png = io.read_image(out / entry["file"])
        assert png.shape == (layers.shape[0] * layers.shape[1], layers.shape[2], 4), m


def test_every_alpha_mode_and_outline_exports_to_the_glsl_targets(tmp_path):
    from tonekit.renderer.look import ALPHA_MODES

    for target in ("threejs", "glsl"):
        for alpha in ALPHA_MODES:
            out = export_look(tmp_path / f"{target}-{alpha}", target=target, size=(16, 16),
                              preset="classic_toon", changes={"look.alpha": alpha,
                              "look.outline": True})  # fmt: skip
            look = json.loads((out / "look.json").read_text())
            plan = look["plan"]
            names = [p["name"] for p in plan["passes"]]
            assert look["look"]["alpha"] == alpha and names[0] == "aov"
            assert ("oit_weight" in plan["targets"]) == (alpha == "layered")
            assert ("depth" in names) == (alpha == "front")


def test_every_shader_field_is_exported_and_every_other_field_is_handled_or_refused():
    """A new Look field either drives the shader (exported by the GLSL targets with no
    export code) or is in each target's list; the others are refused, never dropped."""
    for target in TARGETS.values():
        for f in LOOK_FIELDS:
            if target.shader_fields and shader_field(f):
                continue
            assert f.name in target.handles or f.name in target.refuse or not target.shader_fields


def test_unhandled_field_is_refused(monkeypatch, blend_scene):
    from tonekit.export import support

    monkeypatch.setitem(support.TARGETS, "toy", support.Target("toy", shader_fields=False))
    with pytest.raises(ExportError, match="cannot be exported to toy") as info:
        check_look(blend_scene.settings.look, "toy")
    assert info.value.key.startswith("look.")


def test_export_replaces_a_previous_export_but_not_other_folders(tmp_path, blend_scene):
    out = export_scene(blend_scene, tmp_path / "out", target="glsl")
    (out / "notes.txt").write_text("the user's, from before")
    (out / "README.md").write_text("edited")
    export_scene(blend_scene, out, target="glsl")
    assert (out / "notes.txt").read_text() == "the user's, from before"  # not tonekit's
    assert (out / "README.md").read_text() != "edited"  # tonekit's own file: replaced
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    with pytest.raises(Exception, match="holds no tonekit export"):
        export_scene(blend_scene, other, target="glsl")
    assert (other / "notes.txt").read_text() == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "out"]


def test_cli_export_writes_the_folder(tmp_path):
    res = CliRunner().invoke(
        cli, ["export", "builtin:sphere", "--preset", "classic_toon", "--target", "threejs",
              "-o", str(tmp_path / "web"), "--size", "64x48", "--detail", "orientation"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    look = json.loads((tmp_path / "web" / "look.json").read_text())
    scene = json.loads((tmp_path / "web" / "scene.json").read_text())
    assert look["look"]["detail_source"] == "orientation" and scene["size"] == [64, 48]
    assert scene["source_model"] == "builtin:sphere"
    page = (tmp_path / "web" / "index.html").read_text()
    assert "cdn.jsdelivr.net/npm/three@" in page and "__TONEKIT" not in page


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--alpha", "naive"], "--alpha: 'naive' cannot be exported to blender"),
        (["--camera-target", "0,0,0"], "needs --eye"),
        (["--time", "nan"], "'nan': must be finite"),
        (["--target", "unity"], "unknown choice 'unity'"),
        (["--three-url", "x/", "--bundle-three"], "--three-url"),
    ],
)
def test_cli_export_errors_are_one_line(tmp_path, args, message):
    target = "blender" if "--alpha" in args else "threejs"
    base = ["export", "--target", target, "-o", str(tmp_path / "o"), "--size", "32x32"]
    if "--target" in args:
        base = ["export", "-o", str(tmp_path / "o")]
    res = CliRunner().invoke(cli, [*base, *args])
    assert res.exit_code != 0
    assert message in res.output, res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_the_readme_of_a_bundled_three_export_says_it_is_bundled(tmp_path, blend_scene):
    from tonekit import three_cache

    try:
        three_cache.three_dir(install=False)
    except three_cache.ThreeError:
        pytest.skip("three.js is not in tonekit's cache")
    bundled = export_scene(blend_scene, tmp_path / "b", target="threejs", bundle_three=True)
    readme = (bundled / "README.md").read_text()
    assert "--bundle-three" not in readme  # no advice to do what was done
    assert "bundled in `three/`" in readme and "works offline" in readme
    assert (bundled / "three").is_dir()
    plain = (export_scene(blend_scene, tmp_path / "p", target="threejs") / "README.md").read_text()
    assert "Re-export with `--bundle-three`" in plain and three_cache.THREE_CDN_URL in plain
    for text in (readme, plain):
        assert "python3 -m http.server --directory . 8000" in text


# ----------------------------------------------------------------------------- scenes
@pytest.fixture(scope="module")
def scene_export(tmp_path_factory):
    """(export folder, loaded scene) of the scene 'spot_bunny' for GLSL, at a small size."""
    from export_helpers import loaded_scene

    loaded = loaded_scene("spot_bunny", size=(64, 64))
    return export_scene(loaded, tmp_path_factory.mktemp("s") / "out", target="glsl"), loaded


def test_a_scenes_look_json_has_its_parts_and_objects(scene_export):
    from tonekit.export.bundle import FORMAT_VERSION

    folder, loaded = scene_export
    look = json.loads((folder / "look.json").read_text())
    assert look["format"] == FORMAT_VERSION == 3 and look["kind"] == "scene"
    assert "tone" not in look and "look" not in look  # per part
    assert [o["name"] for o in look["objects"]] == ["spot", "bunny", "ground"]
    for obj, spec in zip(look["objects"], loaded.spec.objects, strict=True):
        np.testing.assert_allclose(obj["transform"], spec.transform)
    parts = look["parts"]
    assert set(parts) == {"spot", "bunny", "ground"}
    assert parts["bunny"]["tone"]["kind"] == "art_map"  # hatching_tam: its own art map
    assert parts["spot"]["defines"]["D_SOURCE_DEPTH"] is None
    assert parts["ground"]["look"] == loaded.objects[2].parts[0].look.to_data()
    for part in parts.values():
        tone = part["tone"]
        assert (folder / tone.get("file", tone.get("data", ""))).is_file()
        assert part["tone_input"] == f"tone.{next(k for k, v in parts.items() if v is part)}"
    # every FromRule of the plan has its value at the exported frame
    for p in look["plan"]["passes"]:
        for d in p["draws"]:
            for u in d["uniforms"].values():
                if "rule" in u:
                    assert u["output"] in look["rule_values"][u["rule"]]
    # a uniform whose draws differ lists each draw's value (the shape of each object...)
    assert "values" in look["uniforms"]["u_view_proj"]  # the camera's and the shadow view's
    assert look["frame"]["background"] == list(loaded.frame.background)


def test_a_scenes_glb_has_a_node_an_object_with_its_transform_over_its_meshes(scene_export):
    folder, loaded = scene_export
    doc, blob = read_glb((folder / "model.glb").read_bytes())
    roots = [doc["nodes"][i] for i in doc["scenes"][0]["nodes"]]
    assert [n["name"] for n in roots] == [o.spec.name for o in loaded.objects]
    for node, obj in zip(roots, loaded.objects, strict=True):
        matrix = np.asarray(node["matrix"]).reshape(4, 4).T
        np.testing.assert_allclose(matrix, obj.transform, atol=1e-12)
        assert node["extras"]["tonekit"]["object"] == obj.spec.index
        for child, mesh in zip(node["children"], obj.model_meshes, strict=True):
            mnode = doc["nodes"][child]
            assert mnode["extras"]["tonekit"]["part"] == obj.spec.name
            attrs = doc["meshes"][mnode["mesh"]]["primitives"][0]["attributes"]
            # model space: the object's transform is the node's, not baked in
            np.testing.assert_array_equal(accessor_array(doc, blob, attrs["POSITION"]),
                                          mesh.positions)  # fmt: skip


def test_a_scene_export_is_the_same_bytes_twice(tmp_path, scene_export):
    _, loaded = scene_export
    a = export_scene(loaded, tmp_path / "a", target="threejs", bundle_three=False)
    b = export_scene(loaded, tmp_path / "b", target="threejs", bundle_three=False)
    for path in sorted(p for p in a.rglob("*") if p.is_file()):
        assert path.read_bytes() == (b / path.relative_to(a)).read_bytes(), path


def test_objects_sharing_a_look_share_a_part_and_a_model_one_mesh(tmp_path):
    from tonekit.scenes import SceneFile

    text = "\n".join(
        f"""
[[objects]]
name = "ball{i}"
model = "builtin:sphere"
preset = "classic_toon"
translate = [{2.5 * i}, 0.0, 0.0]"""
        for i in range(3)
    )
    loaded = SceneFile.from_text(text).load(size=(48, 32))
    out = export_scene(loaded, tmp_path / "o", target="glsl")
    look = json.loads((out / "look.json").read_text())
    assert list(look["parts"]) == ["ball0"] and look["parts"]["ball0"]["objects"] == [0, 1, 2]
    doc, _ = read_glb((out / "model.glb").read_bytes())
    assert len(doc["meshes"]) == 1 and len(doc["nodes"]) == 6  # 3 objects over 1 mesh


def test_cli_exports_a_scene_file(tmp_path):
    import textwrap

    from export_helpers import SCENES

    path = tmp_path / "scene.toml"
    path.write_text(textwrap.dedent(SCENES["point_front"]))
    out = tmp_path / "web"
    res = CliRunner().invoke(cli, ["export", str(path), "--target", "threejs", "-o", str(out),
                                   "--size", "40x30"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "scene of 3 object(s)" in res.output
    assert json.loads((out / "scene.json").read_text())["size"] == [40, 30]
    assert (out / "look.js").is_file() and (out / "glsl" / "es300" / "shadow.frag").is_file()


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["--preset", "hologram"], 2, "--preset: a scene's objects name their presets"),
        (["--alpha", "front"], 2, "--alpha: sets one look or texture"),
        (["--target", "blender"], 1, "lights[0].shadows: true cannot be exported to blender"),
    ],
)
def test_cli_scene_export_errors_are_one_line(tmp_path, args, code, message):
    import textwrap

    from export_helpers import SCENES

    path = tmp_path / "scene.toml"
    path.write_text(textwrap.dedent(SCENES["point_front"]))
    target = [] if "--target" in args else ["--target", "glsl"]
    res = CliRunner().invoke(cli, ["export", str(path), *target, *args, "-o",
                                   str(tmp_path / "o")])  # fmt: skip
    assert res.exit_code == code, res.output
    assert message in res.output and len(res.output.strip().splitlines()) == 1, res.output
    assert "Traceback" not in res.output


def test_a_scene_file_inside_the_output_folder_is_refused(tmp_path):
    import textwrap

    from export_helpers import SCENES

    out = tmp_path / "web"
    first = tmp_path / "scene.toml"
    first.write_text(textwrap.dedent(SCENES["point_front"]))
    args = ["--target", "glsl", "--size", "24x16", "-o", str(out)]
    assert CliRunner().invoke(cli, ["export", str(first), *args]).exit_code == 0
    path = out / "scene.toml"  # an earlier export's folder, with the scene moved into it
    first.rename(path)
    res = CliRunner().invoke(cli, ["export", str(path), *args])
    assert res.exit_code == 1 and "SCENE" in res.output and "inside the output" in res.output
    assert path.is_file()
