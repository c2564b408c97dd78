"""Loading model files: textures and UV conventions, scenes, broken inputs (no GL)."""

from __future__ import annotations

import io
import json
import struct
import warnings

import numpy as np
import pytest
import trimesh
from numpy.testing import assert_allclose
from PIL import Image
from tonekit.renderer.mesh import MeshError
from tonekit.renderer.models import SUPPORTED_EXTENSIONS, ModelError, ModelWarning, load_model

RED, GREEN, BLUE, YELLOW = (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0)
# Quad corners as (position x, y) = (u, v): the texture must appear upright on the quad.
CORNER_COLOURS = {(0, 1): RED, (1, 1): GREEN, (0, 0): BLUE, (1, 0): YELLOW}


def _quadrant_png() -> bytes:
    """8x8 image: red top-left, green top-right, blue bottom-left, yellow bottom-right."""
    im = np.zeros((8, 8, 3), np.uint8)
    im[:4, :4], im[:4, 4:], im[4:, :4], im[4:, 4:] = (
        np.array(c) * 255 for c in CORNER_COLOURS.values()
    )
    buf = io.BytesIO()
    Image.fromarray(im).save(buf, format="PNG")
    return buf.getvalue()


def _sample(texture: np.ndarray, uv) -> np.ndarray:
    """Nearest texel with v = 0 at the bottom row (the Mesh convention)."""
    h, w = texture.shape[:2]
    u, v = np.clip(uv, 0.01, 0.99)  # stay inside the corner texel
    return texture[int((1.0 - v) * h), int(u * w), :3]


def _assert_upright(mesh):
    assert mesh.texture is not None and mesh.uvs is not None
    for i, pos in enumerate(mesh.positions):
        corner = (int(round(pos[0])), int(round(pos[1])))
        assert_allclose(mesh.uvs[i], corner, atol=1e-6)
        assert_allclose(_sample(mesh.texture, mesh.uvs[i]), CORNER_COLOURS[corner], atol=1e-6)


QUAD_OBJ = """mtllib {mtl}
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl quadmat
f 1/1 2/2 3/3 4/4
"""


def _write_quad_obj(folder, *, obj="quad.obj", mtl="quad.mtl", tex="quad.png", map_line=None):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / obj).write_text(QUAD_OBJ.format(mtl=mtl))
    (folder / mtl).write_text(f"newmtl quadmat\nKd 1 1 1\n{map_line or 'map_Kd ' + tex}\n")
    if tex:
        (folder / tex).write_bytes(_quadrant_png())
    return folder / obj


def _glb(*, image_png=None, image_uri=None, translations=((0, 0, 0),), factor=(1, 1, 1, 1)):
    """A hand-written GLB quad (glTF convention: uv (0, 0) = image top-left)."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    idx = np.array([0, 1, 2, 2, 3, 0], np.uint16)
    blobs = [pos.tobytes(), uv.tobytes(), idx.tobytes() + b"\0\0"]
    if image_png is not None:
        blobs.append(image_png + b"\0" * (-len(image_png) % 4))
    offsets = np.cumsum([0] + [len(b) for b in blobs]).tolist()
    views = [
        {"buffer": 0, "byteOffset": o, "byteLength": len(b)}
        for o, b in zip(offsets[:-1], blobs, strict=True)
    ]
    views[2]["byteLength"] = 12
    if image_png is not None:
        views[3]["byteLength"] = len(image_png)
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(translations)))}],
        "nodes": [{"mesh": 0, "translation": list(t)} for t in translations],
        "meshes": [
            {
                "primitives": [
                    {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}
                ]
            }
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": views,
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": list(factor)}}],
        "buffers": [{"byteLength": offsets[-1]}],
    }  # fmt: skip
    if image_png is not None or image_uri is not None:
        doc["images"] = [
            {"uri": image_uri} if image_uri else {"bufferView": 3, "mimeType": "image/png"}
        ]
        doc["textures"] = [{"source": 0}]
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    body = b"".join(blobs)
    header = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(body))
    return (
        header
        + struct.pack("<I4s", len(js), b"JSON")
        + js
        + struct.pack("<I4s", len(body), b"BIN\0")
        + body
    )


# --- textures and UV conventions -------------------------------------------------------------


def test_obj_quad_texture_upright_with_spaces_in_names(tmp_path):
    path = _write_quad_obj(
        tmp_path / "my models", obj="my quad.obj", mtl="my mat.mtl", tex="my tex.png"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing missing: no warning
        [mesh] = load_model(path)
    assert len(mesh.indices) == 2  # the quad face is triangulated
    assert mesh.texture.shape == (8, 8, 4) and mesh.texture.dtype == np.float32
    assert_allclose(mesh.texture[..., 3], 1.0)
    _assert_upright(mesh)
    assert_allclose(mesh.normals, np.tile([0, 0, 1.0], (4, 1)), atol=1e-6)


def test_glb_uses_same_uv_convention_as_obj(tmp_path):
    (tmp_path / "q.glb").write_bytes(_glb(image_png=_quadrant_png()))
    [mesh] = load_model(tmp_path / "q.glb")
    _assert_upright(mesh)  # glTF's top-left origin was flipped to OBJ's bottom-left


def test_obj_to_glb_roundtrip_through_trimesh(tmp_path):
    obj = _write_quad_obj(tmp_path)
    scene = trimesh.load(str(obj), force="scene", process=False)
    (tmp_path / "rt.glb").write_bytes(scene.export(file_type="glb"))
    [mesh] = load_model(tmp_path / "rt.glb")
    _assert_upright(mesh)
    assert_allclose(mesh.base_color, (1, 1, 1, 1), atol=1e-6)


def test_map_kd_options_and_missing_kd(tmp_path):
    # trimesh reads "-s 1 1 1 quad.png" as the file name; the loader strips the options.
    path = _write_quad_obj(tmp_path, map_line="map_Kd -s 1 1 1 quad.png")
    (tmp_path / "quad.mtl").write_text("newmtl quadmat\nmap_Kd -s 1 1 1 quad.png\n")
    [mesh] = load_model(path)
    _assert_upright(mesh)
    assert mesh.base_color == (1.0, 1.0, 1.0, 1.0)  # no Kd: white, not trimesh's grey


def test_gltf_base_color_factor_is_linear(tmp_path):
    (tmp_path / "f.glb").write_bytes(_glb(factor=(0.5, 0.5, 0.5, 0.25)))
    [mesh] = load_model(tmp_path / "f.glb")
    assert mesh.texture is None
    assert_allclose(mesh.base_color, (0.735, 0.735, 0.735, 0.25), atol=0.01)  # sRGB of 0.5


def test_uvs_without_material_get_no_placeholder_texture(tmp_path):
    (tmp_path / "uv.obj").write_text(
        QUAD_OBJ.replace("mtllib {mtl}\n", "").replace("usemtl quadmat\n", "")
    )
    [mesh] = load_model(tmp_path / "uv.obj")
    assert mesh.texture is None  # not trimesh's 2x2 grey stand-in
    assert mesh.uvs is not None and mesh.base_color == (1.0, 1.0, 1.0, 1.0)


def test_ply_vertex_colours(tmp_path):
    m = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]],
        faces=[[0, 1, 2]],
        vertex_colors=[[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 128]],
        process=False,
    )
    (tmp_path / "c.ply").write_bytes(m.export(file_type="ply"))
    [mesh] = load_model(tmp_path / "c.ply")
    assert_allclose(mesh.colors, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 128 / 255]], atol=1e-6)
    assert mesh.uvs is None and mesh.texture is None


# --- positions, normals, scenes ----------------------------------------------------------------


def test_positions_kept_exactly_and_polygons_triangulated(tmp_path):
    text = "v 10 20 30\nv 11 20 30\nv 11.5 21 30\nv 10.5 21.5 30\nv 10 21 30\nf 1 2 3 4 5\n"
    (tmp_path / "pent.obj").write_text(text)
    [mesh] = load_model(tmp_path / "pent.obj")
    assert len(mesh.indices) == 3
    expected = np.array(
        [[10, 20, 30], [11, 20, 30], [11.5, 21, 30], [10.5, 21.5, 30], [10, 21, 30]]
    )
    assert_allclose(mesh.positions, expected)  # not recentred, not rescaled
    assert_allclose(mesh.normals, np.tile([0, 0, 1.0], (5, 1)), atol=1e-6)


def test_file_normals_used_and_flat_on_request(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0.6 0.8\nf 1//1 2//1 3//1\n"
    (tmp_path / "n.obj").write_text(text)
    [mesh] = load_model(tmp_path / "n.obj")
    assert_allclose(mesh.normals, np.tile([0, 0.6, 0.8], (3, 1)), atol=1e-6)
    [flat] = load_model(tmp_path / "n.obj", smooth_normals=False)
    assert_allclose(flat.normals, np.tile([0, 0, 1.0], (3, 1)), atol=1e-6)


def test_smooth_creased_and_flat_stl(tmp_path):
    box = trimesh.creation.box()
    (tmp_path / "box.stl").write_bytes(box.export(file_type="stl"))
    [smooth] = load_model(tmp_path / "box.stl", crease_angle=180)
    [creased] = load_model(tmp_path / "box.stl")  # STL has no vertex normals: default crease
    [flat] = load_model(tmp_path / "box.stl", smooth_normals=False)
    assert len(smooth.indices) == len(creased.indices) == len(flat.indices) == 12
    corner = np.argmax(smooth.positions.sum(axis=1))  # the (+,+,+) corner, averaged
    assert_allclose(smooth.normals[corner], np.full(3, 1 / np.sqrt(3)), atol=1e-5)
    # The 90 degree edges are creases: every corner gets its face's normal.
    face_n = np.cross(
        *(
            creased.positions[creased.indices[:, k]] - creased.positions[creased.indices[:, 0]]
            for k in (1, 2)
        )
    )
    face_n /= np.linalg.norm(face_n, axis=1, keepdims=True)
    for k in range(3):
        assert_allclose(creased.normals[creased.indices[:, k]], face_n, atol=1e-6)
    assert len(flat.positions) == 36
    assert_allclose(np.abs(flat.normals).max(axis=1), 1.0, atol=1e-6)  # axis-aligned


def test_obj_materials_become_separate_meshes(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\nd 0.5\n")
    (tmp_path / "m.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n"
        "usemtl red\nf 1 2 3\nusemtl blue\nf 1 3 4\nf 1 4 5\n"
    )
    meshes = load_model(tmp_path / "m.obj")
    assert len(meshes) == 2
    by_colour = {m.base_color: len(m.indices) for m in meshes}
    assert by_colour == {(1.0, 0.0, 0.0, 1.0): 1, (0.0, 0.0, 1.0, 0.5): 2}


def test_glb_nodes_are_separate_and_translated(tmp_path):
    (tmp_path / "two.glb").write_bytes(_glb(translations=((2, 0, 0), (0, 0, -5))))
    meshes = load_model(tmp_path / "two.glb")
    assert len(meshes) == 2
    mins = sorted(tuple(np.round(m.bounds[0], 6)) for m in meshes)
    assert mins == [(0.0, 0.0, -5.0), (2.0, 0.0, 0.0)]


def test_scene_transforms_rotate_normals_and_keep_winding(tmp_path):
    quad = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], faces=[[0, 1, 2], [0, 2, 3]]
    )
    scene = trimesh.Scene()
    scene.add_geometry(
        quad,
        node_name="turned",
        transform=trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]),
    )
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    mirror[:3, 3] = (0, 0, 3)
    scene.add_geometry(quad.copy(), node_name="mirrored", transform=mirror)
    (tmp_path / "s.glb").write_bytes(scene.export(file_type="glb"))
    meshes = sorted(load_model(tmp_path / "s.glb"), key=lambda m: float(m.bounds[0, 2]))
    turned, mirrored = meshes
    assert_allclose(turned.normals, np.tile([1.0, 0, 0], (4, 1)), atol=1e-6)  # +z turned to +x
    assert_allclose(turned.bounds, [[0, 0, -1], [0, 1, 0]], atol=1e-6)
    assert_allclose(mirrored.bounds, [[-1, 0, 3], [0, 1, 3]], atol=1e-6)
    for m in meshes:  # winding still agrees with the normals
        p = m.positions.astype(np.float64)
        f = m.indices.astype(np.int64)
        fn = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
        assert (np.einsum("ij,ij->i", fn, m.normals[f[:, 0]]) > 0).all()


# --- broken inputs -------------------------------------------------------------------------


def test_missing_file(tmp_path):
    with pytest.raises(ModelError, match=r"model file not found: '.*nowhere\.obj'"):
        load_model(str(tmp_path / "nowhere.obj"))


def test_directory_is_not_a_model(tmp_path):
    with pytest.raises(ModelError, match="not a file"):
        load_model(tmp_path)


def test_unknown_extension_lists_supported(tmp_path):
    (tmp_path / "model.fbx").write_bytes(b"whatever")
    with pytest.raises(
        ModelError, match=r"model\.fbx.*'\.fbx'.*\.glb, \.gltf, \.obj, \.ply, \.stl"
    ):
        load_model(tmp_path / "model.fbx")
    assert SUPPORTED_EXTENSIONS == (".glb", ".gltf", ".obj", ".ply", ".stl")


def test_missing_texture_warns_and_falls_back(tmp_path):
    path = _write_quad_obj(tmp_path, tex=None, map_line="map_Kd missing tex.png")
    with pytest.warns(ModelWarning, match=r"texture file '.*missing tex\.png'.*not found"):
        [mesh] = load_model(path)
    assert mesh.texture is None and mesh.uvs is not None
    assert mesh.base_color == (1.0, 1.0, 1.0, 1.0)


def test_missing_mtl_warns(tmp_path):
    path = _write_quad_obj(tmp_path)
    (tmp_path / "quad.mtl").unlink()
    with pytest.warns(ModelWarning, match=r"material library '.*quad\.mtl' not found"):
        [mesh] = load_model(path)
    assert mesh.texture is None


def test_missing_gltf_image_warns(tmp_path):
    (tmp_path / "ext.glb").write_bytes(_glb(image_uri="gone%20away.png"))
    with pytest.warns(ModelWarning, match=r"texture file '.*gone away\.png' not found"):
        [mesh] = load_model(tmp_path / "ext.glb")
    assert mesh.texture is None


def test_empty_obj(tmp_path):
    (tmp_path / "empty.obj").write_text("# nothing here\n")
    with pytest.raises(ModelError, match=r"empty\.obj' contains no triangles"):
        load_model(tmp_path / "empty.obj")


def test_point_cloud_has_no_triangles(tmp_path):
    cloud = trimesh.PointCloud([[0, 0, 0], [1, 1, 1], [2, 0, 1]])
    (tmp_path / "pc.ply").write_bytes(cloud.export(file_type="ply"))
    with pytest.raises(
        ModelError, match=r"pc\.ply' contains no triangles \(found only: PointCloud\)"
    ):
        load_model(tmp_path / "pc.ply")


def test_nan_vertices_are_rejected_with_count(tmp_path):
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 inf 0\nf 1 2 3\nf 1 3 4\n")
    with pytest.raises(ModelError, match=r"nan\.obj'.*2 of 4 vertices.*NaN or infinite"):
        load_model(tmp_path / "nan.obj")


@pytest.mark.parametrize(
    ("name", "data"),
    [
        ("bad.glb", b"this is not a glb file at all"),
        ("bad.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                    b"end_header\n0 0 0\n1 1\n"),
        ("bad.gltf", b"{ not json"),
    ],
)  # fmt: skip
def test_corrupt_file_names_the_path(tmp_path, name, data):
    (tmp_path / name).write_bytes(data)
    with pytest.raises(ModelError, match=rf"cannot read model '.*{name}'"):
        load_model(tmp_path / name)


def test_errors_are_mesh_errors():
    assert issubclass(ModelError, MeshError) and issubclass(ModelError, ValueError)


def test_spec_type_checked():
    with pytest.raises(TypeError, match="spec must be a path"):
        load_model(42)


# --- texture pixel limit (checked from the header, before decoding) ---------------------------


def _bomb_png(width: int, height: int) -> bytes:
    """A valid 1-bit grey PNG of width x height black pixels: a few dozen KB on disk."""
    import zlib

    def chunk(kind, data):
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    z = zlib.compressobj(9)
    row = b"\0" * (1 + (width + 7) // 8)
    body = b"".join(z.compress(row) for _ in range(height)) + z.flush()
    head = struct.pack(">IIBBBBB", width, height, 1, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", head) + chunk(b"IDAT", body) + chunk(b"IEND", b"")


BOMB = r"texture .*20000x20000 \(381\.5 Mpx\), over the pixel limit of 64\.0 Mpx"


def test_model_texture_limit_equals_tonekit_io_limit():
    from tonekit.renderer.models import DEFAULT_MAX_PIXELS

    from tonekit.io import DEFAULT_MAX_PIXELS as IO_LIMIT

    assert DEFAULT_MAX_PIXELS == IO_LIMIT == 8192 * 8192


def test_obj_texture_over_pil_limit_is_a_model_error_not_a_decompression_bomb(tmp_path):
    # 20000^2 is over PIL's own limit (DecompressionBombError) and would take gigabytes.
    path = _write_quad_obj(tmp_path)
    (tmp_path / "quad.png").write_bytes(_bomb_png(20000, 20000))
    with pytest.raises(ModelError, match=r"^'.*quad\.obj': texture 'quad\.png' is 20000x20000"):
        load_model(path)


def test_obj_texture_limit_is_configurable(tmp_path):
    path = _write_quad_obj(tmp_path)  # an 8 x 8 texture
    with pytest.raises(ModelError, match=r"8x8 \(0\.0 Mpx\), over .*\(max_pixels=63\)"):
        load_model(path, max_pixels=63)
    [mesh] = load_model(path, max_pixels=64)
    assert mesh.texture.shape == (8, 8, 4)


def test_obj_texture_with_options_is_limited_too(tmp_path):
    # trimesh cannot resolve "-s 1 1 1 quad.png": the loader's own reader must check it.
    path = _write_quad_obj(tmp_path, map_line="map_Kd -s 1 1 1 quad.png")
    with pytest.raises(ModelError, match=r"texture 'quad\.png' is 8x8"):
        load_model(path, max_pixels=10)


def test_glb_embedded_texture_over_the_limit(tmp_path):
    (tmp_path / "bomb.glb").write_bytes(_glb(image_png=_bomb_png(20000, 20000)))
    with pytest.raises(ModelError, match=r"^'.*bomb\.glb': " + BOMB):
        load_model(tmp_path / "bomb.glb")


def test_gltf_data_uri_and_external_textures_over_the_limit(tmp_path):
    import base64

    png = _bomb_png(20000, 20000)
    uri = "data:image/png;base64," + base64.b64encode(png).decode()
    (tmp_path / "d.glb").write_bytes(_glb(image_uri=uri))
    with pytest.raises(ModelError, match=BOMB):
        load_model(tmp_path / "d.glb")
    (tmp_path / "big tex.png").write_bytes(png)
    (tmp_path / "e.glb").write_bytes(_glb(image_uri="big%20tex.png"))
    with pytest.raises(ModelError, match=r"texture 'big tex\.png' is 20000x20000"):
        load_model(tmp_path / "e.glb")


def test_ply_texture_file_over_the_limit(tmp_path):
    m = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    text = m.export(file_type="ply", encoding="ascii").decode()
    text = text.replace("format ascii 1.0\n", "format ascii 1.0\ncomment TextureFile t.png\n")
    (tmp_path / "t.ply").write_text(text)
    (tmp_path / "t.png").write_bytes(_bomb_png(20000, 20000))
    with pytest.raises(ModelError, match=r"texture 't\.png' is 20000x20000"):
        load_model(tmp_path / "t.ply")


# --- OBJ indices, optional modules -------------------------------------------------------------


@pytest.mark.parametrize(
    ("face", "line"),
    [("f 0 1 2", 5), ("f 1/1 2/0 3/1", 5), ("f 1//0 2//1 3//1", 5), ("  f 1 2 3\nf 2 3 00", 6)],
)
def test_obj_face_index_zero_is_an_error(tmp_path, face, line):
    # OBJ counts from 1: trimesh would quietly read 0 as -1, the last vertex.
    text = f"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n{face}\nvn 0 0 1\n"
    (tmp_path / "z.obj").write_text(text)
    with pytest.raises(ModelError, match=rf"^'.*z\.obj' line {line}: face index 0 in 'f "):
        load_model(tmp_path / "z.obj")


def test_obj_negative_and_large_indices_still_load(tmp_path):
    (tmp_path / "n.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 10 10 0\nf -4 -3 -2\nf 1 2 10\n")
    with pytest.raises(ModelError, match="cannot read model"):  # 10 is past the vertices
        load_model(tmp_path / "n.obj")
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 10 10 0\nf -4 -3 -2\n")
    [mesh] = load_model(tmp_path / "m.obj")
    assert_allclose(mesh.positions, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


def test_draco_glb_without_dracopy_names_the_package(tmp_path):
    import importlib.util

    if importlib.util.find_spec("DracoPy") is not None:
        pytest.skip("DracoPy is installed")
    data = _glb()
    (length,) = struct.unpack_from("<I", data, 12)
    doc = json.loads(data[20 : 20 + length])
    doc["meshes"][0]["primitives"][0]["extensions"] = {
        "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}
    }
    doc["extensionsUsed"] = doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    rest = data[20 + length :]
    head = struct.pack("<4sII", b"glTF", 2, 20 + len(js) + len(rest))
    (tmp_path / "d.glb").write_bytes(head + struct.pack("<I4s", len(js), b"JSON") + js + rest)
    with pytest.raises(ModelError) as info:
        load_model(tmp_path / "d.glb")
    message = str(info.value)
    assert "needs the Python package 'DracoPy'" in message and "pip install DracoPy" in message
    assert "cannot read model" not in message


def test_missing_optional_module_is_not_reported_as_corrupt(tmp_path, monkeypatch):
    from tonekit.renderer.models import _loader

    def needs_networkx(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'networkx'", name="networkx")

    monkeypatch.setattr(_loader.trimesh, "load_scene", needs_networkx)
    (tmp_path / "q.glb").write_bytes(_glb())
    with pytest.raises(ModelError, match=r"needs the Python package 'networkx'.*pip install"):
        load_model(tmp_path / "q.glb")


def test_trimesh_log_warnings_become_model_warnings(tmp_path, capfd):
    # trimesh logs "unable to load image" through logging, which would print to stderr.
    m = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    text = m.export(file_type="ply", encoding="ascii").decode()
    text = text.replace("format ascii 1.0\n", "format ascii 1.0\ncomment TextureFile t.png\n")
    (tmp_path / "t.ply").write_text(text)
    (tmp_path / "t.png").write_bytes(b"\x89PNG not really")
    capfd.readouterr()
    with pytest.warns(ModelWarning, match=r"t\.ply: trimesh: unable to load image"):
        load_model(tmp_path / "t.ply")
    assert capfd.readouterr().err == ""


def test_vertex_with_too_few_coordinates(tmp_path):
    # Found by the fuzz test: trimesh returns (N, 1) vertices; the transform then failed
    # with a NumPy matmul ValueError instead of naming the file.
    (tmp_path / "v.obj").write_text("v 0\n 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n")
    with pytest.raises(ModelError, match=r"v\.obj'.*not 3D points"):
        load_model(tmp_path / "v.obj")
