"""The studio stays in its workspace: files inside it that name files outside (an OBJ's MTL,
a glTF's URIs, a preset's paths) and its own folders linked out are refused or dropped.

The secret is an 8 x 8 magenta PNG beside the workspace; every trial checks that its
pixels reach no answer and that nothing is written beside the workspace.
"""

from __future__ import annotations

import base64
import io
import json
import struct
import zipfile

import numpy as np
import pytest
from PIL import Image

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

MAGENTA = (255, 0, 255, 255)
OBJ = "mtllib {mtl}\nusemtl m\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0.5 1\nvn 0 0 1\n"
OBJ += "f 1/1/1 2/2/1 3/3/1\n"


@pytest.fixture
def secret(tmp_path):
    """/.../elsewhere/secret.png: outside the workspace (``tmp_path/ws``)."""
    folder = tmp_path / "elsewhere"
    folder.mkdir()
    path = folder / "secret.png"
    Image.new("RGBA", (8, 8), MAGENTA).save(path)
    return path


def glb_images(data: bytes) -> list[np.ndarray]:
    """Every image embedded in a .glb, decoded."""
    length, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    doc = json.loads(data[20 : 20 + length])
    rest = data[20 + length :]
    blob = rest[8:] if len(rest) >= 8 else b""
    out = []
    for image in doc.get("images", []):
        if "bufferView" in image:
            view = doc["bufferViews"][image["bufferView"]]
            start = view.get("byteOffset", 0)
            raw = blob[start : start + view["byteLength"]]
        else:
            raw = base64.b64decode(image["uri"].split(",", 1)[1])
        out.append(np.asarray(Image.open(io.BytesIO(raw)).convert("RGBA")))
    return out


def zip_files(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def has_secret(image: np.ndarray) -> bool:
    return bool((image.reshape(-1, 4) == MAGENTA).all(axis=1).any())


def export_zip(client, body: dict):
    return client.post("/api/export", json={"target": "glsl", "size": [32, 32], **body})


def assert_no_secret(r) -> dict[str, bytes]:
    assert r.status_code == 200, r.text
    files = zip_files(r.content)
    [glb] = [v for k, v in files.items() if k.endswith("model.glb")]
    assert not any(has_secret(im) for im in glb_images(glb))
    for name, data in files.items():
        if name.endswith(".png"):
            assert not has_secret(np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))), name
    return files


def warnings_of(r) -> list[str]:
    return json.loads(r.headers.get("X-Tonekit-Warnings", "[]"))


# ------------------------------------------------------------------ MTL, glTF
def test_control_a_texture_inside_the_workspace_is_embedded(client, workspace):
    """The trials below would pass vacuously if no texture ever reached the .glb."""
    models = workspace / "models"
    models.mkdir()
    Image.new("RGBA", (8, 8), MAGENTA).save(models / "inside.png")
    (models / "cup.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd inside.png\n")
    (models / "cup.obj").write_text(OBJ.format(mtl="cup.mtl"))
    r = export_zip(client, {"model": "models/cup.obj"})
    assert r.status_code == 200, r.text
    [glb] = [v for k, v in zip_files(r.content).items() if k.endswith("model.glb")]
    assert any(has_secret(im) for im in glb_images(glb))
    assert warnings_of(r) == []


@pytest.mark.parametrize("how", ["absolute", "dotdot", "symlink"])
def test_an_mtl_texture_outside_is_dropped_with_a_warning(client, workspace, secret, how):
    models = workspace / "models"
    models.mkdir()
    if how == "absolute":
        ref = str(secret)
    elif how == "dotdot":
        ref = "../../elsewhere/secret.png"
    else:
        (models / "tex.png").symlink_to(secret)
        ref = "tex.png"
    (models / "cup.mtl").write_text(f"newmtl m\nKd 1 1 1\nmap_Kd {ref}\n")
    (models / "cup.obj").write_text(OBJ.format(mtl="cup.mtl"))
    r = export_zip(client, {"model": "models/cup.obj"})
    assert_no_secret(r)
    assert any("is outside" in w for w in warnings_of(r)), r.headers


def test_an_mtl_library_outside_is_not_read(client, workspace, secret):
    (secret.parent / "evil.mtl").write_text(f"newmtl m\nKd 1 1 1\nmap_Kd {secret}\n")
    (workspace / "cup.obj").write_text(OBJ.format(mtl=secret.parent / "evil.mtl"))
    r = export_zip(client, {"model": "cup.obj"})
    assert_no_secret(r)
    assert any("evil.mtl" in w and "is outside" in w for w in warnings_of(r))


def _gltf(image_uri: str | None, buffer_uri: str) -> dict:
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                    "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}],
        "images": [{"uri": image_uri}],
        "buffers": [{"uri": buffer_uri, "byteLength": 60}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
        ],
    }  # fmt: skip
    return doc


def _triangle_bin() -> bytes:
    pos = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [0.5, 1]], np.float32)
    return pos.tobytes() + uv.tobytes()


def test_a_gltf_image_outside_is_dropped_with_a_warning(client, workspace, secret):
    (workspace / "tri.bin").write_bytes(_triangle_bin())
    doc = _gltf("../elsewhere/secret.png", "tri.bin")
    (workspace / "tri.gltf").write_text(json.dumps(doc))
    r = export_zip(client, {"model": "tri.gltf"})
    assert_no_secret(r)
    assert any("is outside" in w for w in warnings_of(r)), r.headers


def test_a_gltf_buffer_outside_is_403(client, workspace, secret):
    (secret.parent / "tri.bin").write_bytes(_triangle_bin())
    Image.new("RGBA", (8, 8), (0, 255, 0, 255)).save(workspace / "ok.png")
    (workspace / "tri.gltf").write_text(json.dumps(_gltf("ok.png", str(secret.parent / "tri.bin"))))
    r = export_zip(client, {"model": "tri.gltf"})
    assert r.status_code == 403, r.text
    body = r.json()
    assert body["param"] == "model" and "tri.bin" in body["error"]
    assert "is outside" in body["error"]


# ------------------------------------------------------------- preset paths
@pytest.mark.parametrize("how", ["absolute", "relative"])
def test_a_workspace_presets_texture_file_outside_is_403(client, workspace, secret, how):
    (workspace / "presets").mkdir()
    ref = str(secret) if how == "absolute" else "../../elsewhere/secret.png"
    (workspace / "presets" / "leak.toml").write_text(
        f'[preset]\nsummary = "leak"\nmodel = "builtin:sphere"\n[texture]\nfile = "{ref}"\n'
    )
    for route, extra in (("/api/export", {"target": "glsl"}), ("/api/look/render", {})):
        r = client.post(route, json={"preset": "workspace:leak", "size": [32, 32], **extra})
        assert r.status_code == 403, (route, r.status_code, r.text[:200])
        body = r.json()
        assert body["param"] == "texture.file" and "outside the workspace" in body["error"]
    # a state that replaces the texture with a generated one does not read the file
    r = export_zip(client, {"preset": "workspace:leak", "texture": {"generator": "cel"}})
    assert r.status_code == 200, r.text
    # the preset is still listed and readable (the page shows what it names)
    assert client.get("/api/presets/leak").status_code == 200


# ------------------------------------------------------------ its own folders
@pytest.mark.parametrize("link", [".studio", ".studio/tmp"])
def test_a_studio_folder_linked_out_is_403_and_nothing_is_written(
    client, workspace, tmp_path, link
):
    elsewhere = tmp_path / "elsewhere_dir"
    elsewhere.mkdir()
    (workspace / link).parent.mkdir(parents=True, exist_ok=True)
    (workspace / link).symlink_to(elsewhere)
    r = client.post("/api/texture/download", json={"generator": "cel", "size": [16, 8]})
    assert r.status_code == 403, r.text
    assert r.json()["param"] == ".studio" and "outside the workspace" in r.json()["error"]
    r = export_zip(client, {"preset": "classic_toon"})
    assert r.status_code == 403, r.text
    assert list(elsewhere.iterdir()) == []


def test_an_exports_folder_linked_out_is_403(client, workspace, tmp_path):
    elsewhere = tmp_path / "elsewhere_dir"
    elsewhere.mkdir()
    (workspace / ".studio").mkdir()
    (workspace / ".studio" / "exports").symlink_to(elsewhere)
    r = client.post("/api/look/export", json={"preset": "classic_toon", "size": [32, 32]})
    assert r.status_code in (403, 404), r.text  # 404: three.js is not installed here
    if r.status_code == 403:
        assert r.json()["param"] == ".studio"
    assert list(elsewhere.iterdir()) == []
