"""``load_model(root=...)``: every file a model names is read only inside ``root``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image
from tonekit.renderer.models import (
    ModelPathError,
    ModelWarning,
    collect_warnings,
    load_model,
)

RED = (255, 0, 0, 255)
OBJ = "mtllib {mtl}\nusemtl m\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0.5 1\nvn 0 0 1\n"
OBJ += "f 1/1/1 2/2/1 3/3/1\n"


@pytest.fixture
def tree(tmp_path):
    """``root/`` (the confinement) beside ``elsewhere/red.png``."""
    root, elsewhere = tmp_path / "root", tmp_path / "elsewhere"
    root.mkdir()
    elsewhere.mkdir()
    Image.new("RGBA", (4, 4), RED).save(elsewhere / "red.png")
    return root, elsewhere


def textured(meshes) -> bool:
    return any(m.texture is not None for m in meshes)


@pytest.mark.parametrize("how", ["absolute", "dotdot", "symlink"])
def test_an_mtl_texture_outside_root_is_not_read(tree, how):
    root, elsewhere = tree
    ref = {"absolute": str(elsewhere / "red.png"), "dotdot": "../elsewhere/red.png"}.get(how)
    if how == "symlink":
        (root / "t.png").symlink_to(elsewhere / "red.png")
        ref = "t.png"
    (root / "m.mtl").write_text(f"newmtl m\nmap_Kd {ref}\n")
    (root / "m.obj").write_text(OBJ.format(mtl="m.mtl"))
    assert textured(load_model(root / "m.obj"))  # unconfined: read, as before
    with pytest.warns(ModelWarning, match="outside"):
        meshes = load_model(root / "m.obj", root=root)
    assert not textured(meshes)


def test_a_texture_elsewhere_in_root_is_still_read(tree):
    root, _ = tree
    (root / "models").mkdir()
    (root / "textures").mkdir()
    Image.new("RGBA", (4, 4), RED).save(root / "textures" / "red.png")
    (root / "models" / "m.mtl").write_text("newmtl m\nmap_Kd ../textures/red.png\n")
    (root / "models" / "m.obj").write_text(OBJ.format(mtl="m.mtl"))
    meshes = load_model(root / "models" / "m.obj", root=root)
    assert textured(meshes)
    assert np.allclose(meshes[0].texture[0, 0], [1, 0, 0, 1])


def test_an_mtl_library_outside_root_is_not_read(tree):
    root, elsewhere = tree
    (elsewhere / "x.mtl").write_text("newmtl m\nKd 0 1 0\n")
    (root / "in.mtl").write_text("newmtl m\nKd 0 1 0\n")
    (root / "in.obj").write_text(OBJ.format(mtl="in.mtl"))  # control: Kd read when inside
    assert load_model(root / "in.obj", root=root)[0].base_color[:3] == (0.0, 1.0, 0.0)
    (root / "m.obj").write_text(OBJ.format(mtl=elsewhere / "x.mtl"))
    with collect_warnings() as notes:
        meshes = load_model(root / "m.obj", root=root)
    assert meshes[0].base_color[:3] == (1.0, 1.0, 1.0)  # x.mtl's Kd was never read
    assert any("x.mtl" in n and "outside" in n for n in notes), notes


def _gltf(tmp, *, image: str, buffer: str):
    pos = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], np.float32).tobytes()
    uv = np.array([[0, 0], [1, 0], [0.5, 1]], np.float32).tobytes()
    return {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                    "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}],
        "images": [{"uri": image}],
        "buffers": [{"uri": buffer, "byteLength": 60}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
        ],
    }, pos + uv  # fmt: skip


def test_a_gltf_image_outside_root_is_not_read(tree):
    root, _ = tree
    doc, blob = _gltf(root, image="../elsewhere/red.png", buffer="t.bin")
    (root / "t.bin").write_bytes(blob)
    (root / "t.gltf").write_text(json.dumps(doc))
    with collect_warnings() as notes:
        meshes = load_model(root / "t.gltf", root=root)
    assert not textured(meshes)
    assert any("red.png" in n and "outside" in n for n in notes), notes


def test_a_gltf_buffer_outside_root_is_a_model_path_error(tree):
    root, elsewhere = tree
    doc, blob = _gltf(root, image="data:,", buffer=str(elsewhere / "t.bin"))
    (elsewhere / "t.bin").write_bytes(blob)
    (root / "t.gltf").write_text(json.dumps(doc))
    with pytest.raises(ModelPathError, match="t.bin") as info:
        load_model(root / "t.gltf", root=root)
    assert info.value.path == elsewhere / "t.bin"


def test_the_model_file_itself_outside_root(tree):
    root, elsewhere = tree
    (elsewhere / "m.obj").write_text(OBJ.format(mtl="none.mtl"))
    (root / "link.obj").symlink_to(elsewhere / "m.obj")
    with pytest.raises(ModelPathError, match="outside"):
        load_model(root / "link.obj", root=root)


def test_a_confined_load_is_kept_apart_from_an_unconfined_one(tree):
    """The model cache keys the confinement: a file read unconfined holds more."""
    root, elsewhere = tree
    (root / "m.mtl").write_text(f"newmtl m\nmap_Kd {elsewhere / 'red.png'}\n")
    (root / "m.obj").write_text(OBJ.format(mtl="m.mtl"))
    assert textured(load_model(root / "m.obj"))
    with collect_warnings() as notes:
        assert not textured(load_model(root / "m.obj", root=root))
    assert any("outside" in n for n in notes)


def test_warnings_of_a_load_inside_the_cache_reach_the_caller(tree):
    root, _ = tree
    (root / "m.obj").write_text(OBJ.format(mtl="missing.mtl"))
    with collect_warnings() as notes:
        load_model(root / "m.obj", root=root)
    assert any("missing.mtl" in n for n in notes)
