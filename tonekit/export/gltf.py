"""The model as tonekit shades it, written as binary glTF 2.0 (``.glb``).

Written here rather than through trimesh's exporter because the export needs what that
exporter does not give together: the exact normals tonekit shades with (after crease
splitting, never recomputed or merged), a base-colour texture *and* vertex colours on the
same primitive, and the smoothed normals of shape abstraction as a custom attribute.

Conventions (glTF's): TEXCOORD_0 has v running down the image (tonekit's v runs up, so
v is written as 1 - v); COLOR_0 is linear (tonekit's vertex colours are sRGB); the
base-colour factor is linear, the texture sRGB. A one-look export's model has one node a mesh,
with no transform (its vertices are in tonekit's world space, the model matrix is the
identity); a scene's has a node an object, with its transform, over a node a mesh
(:func:`scene_glb_bytes`).
"""

from __future__ import annotations

import io as _io
import json
import struct

import numpy as np
from PIL import Image

from tonekit.renderer.gpu import srgb_to_linear

_FLOAT, _UINT = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
#: Custom attribute (glTF: application-specific names start with "_") for shape 'smooth'.
SMOOTH_NORMAL = "_SMOOTH_NORMAL"


def _png_bytes(rgba: np.ndarray) -> bytes:
    """8-bit sRGB PNG of a float (H, W, 4) sRGB image (row 0 = top), clipped, not wrapped."""
    img = np.clip(np.rint(np.asarray(rgba, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)
    buf = _io.BytesIO()
    Image.fromarray(img, mode="RGBA").save(buf, format="PNG", optimize=False)
    return buf.getvalue()


class _Builder:
    def __init__(self):
        self.blob = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def _view(self, data: bytes, target: int | None) -> int:
        while len(self.blob) % 4:
            self.blob.append(0)
        view = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.blob.extend(data)
        self.views.append(view)
        return len(self.views) - 1

    def accessor(self, arr: np.ndarray, kind: str, *, indices: bool = False) -> int:
        arr = np.ascontiguousarray(arr, dtype=np.uint32 if indices else np.float32)
        view = self._view(arr.tobytes(), _ELEMENT_ARRAY_BUFFER if indices else _ARRAY_BUFFER)
        acc = {
            "bufferView": view,
            "componentType": _UINT if indices else _FLOAT,
            "count": int(arr.size if indices else len(arr)),
            "type": kind,
        }
        if kind == "VEC3" and not indices:  # POSITION needs min/max; harmless elsewhere
            acc["min"] = [float(v) for v in arr.min(axis=0)]
            acc["max"] = [float(v) for v in arr.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def image(self, png: bytes) -> int:
        return self._view(png, None)


def _mesh(b: _Builder, doc: dict, mesh, smooth: np.ndarray | None) -> int:
    """Write one mesh (its primitive, material and base-colour texture) into ``doc``'s
    lists; returns its glTF mesh index."""
    attrs = {
        "POSITION": b.accessor(mesh.positions, "VEC3"),
        "NORMAL": b.accessor(mesh.normals, "VEC3"),
    }
    if mesh.uvs is not None:
        uv = mesh.uvs.astype(np.float64).copy()
        uv[:, 1] = 1.0 - uv[:, 1]
        attrs["TEXCOORD_0"] = b.accessor(uv, "VEC2")
    if mesh.colors is not None:
        c = mesh.colors.astype(np.float64)
        lin = np.concatenate([srgb_to_linear(c[:, :3]), c[:, 3:]], axis=1)
        attrs["COLOR_0"] = b.accessor(lin, "VEC4")
    if smooth is not None:
        attrs[SMOOTH_NORMAL] = b.accessor(smooth, "VEC3")
    bc = np.asarray(mesh.base_color, dtype=np.float64)
    pbr: dict = {
        "baseColorFactor": [*(float(v) for v in srgb_to_linear(bc[:3])), float(bc[3])],
        "metallicFactor": 0.0,
        "roughnessFactor": 1.0,
    }
    if mesh.texture is not None:
        doc["images"].append(
            {"bufferView": b.image(_png_bytes(mesh.texture)), "mimeType": "image/png"}
        )
        doc["textures"].append({"source": len(doc["images"]) - 1, "sampler": 0})
        pbr["baseColorTexture"] = {"index": len(doc["textures"]) - 1}
    material = {
        "name": f"{mesh.name} (tonekit look)",
        "pbrMetallicRoughness": pbr,
        "extensions": {"KHR_materials_unlit": {}},
    }
    if bc[3] < 1.0 or (mesh.texture is not None and (mesh.texture[..., 3] < 1.0).any()):
        material["alphaMode"] = "BLEND"
    doc["materials"].append(material)
    prim = {
        "attributes": attrs,
        "indices": b.accessor(mesh.indices.reshape(-1), "SCALAR", indices=True),
        "material": len(doc["materials"]) - 1,
        "mode": 4,
    }
    doc["meshes"].append({"name": mesh.name, "primitives": [prim]})
    return len(doc["meshes"]) - 1


def _document() -> dict:
    return {"nodes": [], "meshes": [], "materials": [], "textures": [], "images": []}


def _finish(b: _Builder, doc: dict, roots: list[int]) -> bytes:
    """The ``.glb`` bytes of ``doc`` (scene: the ``roots`` nodes)."""
    images, textures = doc.pop("images"), doc.pop("textures")
    doc = {
        "asset": {"version": "2.0", "generator": "tonekit export"},
        "extensionsUsed": ["KHR_materials_unlit"],
        "scene": 0,
        "scenes": [{"nodes": roots}],
        **doc,
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": 0}],
    }
    if images:
        # Repeat wrap, trilinear: what tonekit's renderer samples base textures with.
        doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
        doc["textures"], doc["images"] = textures, images
    while len(b.blob) % 4:
        b.blob.append(0)
    doc["buffers"][0]["byteLength"] = len(b.blob)
    js = json.dumps(doc, separators=(",", ":"), sort_keys=True).encode()
    js += b" " * (-len(js) % 4)
    total = 12 + 8 + len(js) + 8 + len(b.blob)
    return b"".join(
        [
            struct.pack("<4sII", b"glTF", 2, total),
            struct.pack("<I4s", len(js), b"JSON"),
            js,
            struct.pack("<I4s", len(b.blob), b"BIN\x00"),
            bytes(b.blob),
        ]
    )


def glb_bytes(meshes, *, smooth_normals: list[np.ndarray] | None = None) -> bytes:
    """The meshes (a list of :class:`tonekit.renderer.Mesh`) as one ``.glb`` file's bytes: one node
    a mesh, with no transform.

    ``smooth_normals`` (one (N, 3) array per mesh) are written as ``_SMOOTH_NORMAL``.
    Deterministic: the same meshes give the same bytes.
    """
    b, doc = _Builder(), _document()
    for i, mesh in enumerate(meshes):
        smooth = smooth_normals[i] if smooth_normals is not None else None
        doc["nodes"].append({"name": mesh.name, "mesh": _mesh(b, doc, mesh, smooth)})
    return _finish(b, doc, list(range(len(doc["nodes"]))))


def _column_major(m: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=np.float64).T.reshape(-1)]


def scene_glb_bytes(objects, *, smooth_normals=None) -> bytes:
    """A scene's objects (:class:`tonekit.export.content.ExportObject`) as ``.glb`` bytes.

    Each object is a node with its transform (``matrix``) and the extras ``{"tonekit": {"object",
    "name", "casts_shadows", "receives_shadows"}}``; each of its meshes a child node named
    ``OBJECT/MESH`` with the extras ``{"tonekit": {"part", "object", "casts_shadows"}}`` (the part
    of the render plan that draws it). A mesh shared by several objects (one model placed twice) is
    written once. ``smooth_normals``: ``(mesh, part)`` -> its ``_SMOOTH_NORMAL`` array (shape
    ``smooth``). Deterministic.
    """
    b, doc = _Builder(), _document()
    written: dict[tuple, int] = {}
    roots = []
    for obj in objects:
        children = []
        for mesh, part in obj.meshes:
            smooth = (smooth_normals or {}).get((id(mesh), part))
            key = (id(mesh), None if smooth is None else part)
            if key not in written:
                written[key] = _mesh(b, doc, mesh, smooth)
            doc["nodes"].append({
                "name": f"{obj.name}/{mesh.name}",
                "mesh": written[key],
                "extras": {"tonekit": {"part": part, "object": int(obj.index),
                                       "casts_shadows": bool(obj.casts_shadows)}},
            })  # fmt: skip
            children.append(len(doc["nodes"]) - 1)
        node = {
            "name": obj.name,
            "children": children,
            "extras": {
                "tonekit": {
                    "object": int(obj.index),
                    "name": obj.name,
                    "casts_shadows": bool(obj.casts_shadows),
                    "receives_shadows": bool(obj.receives_shadows),
                }
            },
        }
        if not np.allclose(obj.transform, np.eye(4), rtol=0, atol=0):
            node["matrix"] = _column_major(obj.transform)
        doc["nodes"].append(node)
        roots.append(len(doc["nodes"]) - 1)
    return _finish(b, doc, roots)


def read_glb(data: bytes) -> tuple[dict, bytes]:
    """(JSON document, binary chunk) of a ``.glb`` (for tests and tools)."""
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or total != len(data):
        raise ValueError("not a glTF 2.0 binary")
    n, kind = struct.unpack_from("<I4s", data, 12)
    doc = json.loads(data[20 : 20 + n])
    m, _ = struct.unpack_from("<I4s", data, 20 + n)
    return doc, data[28 + n : 28 + n + m]


def accessor_array(doc: dict, blob: bytes, index: int) -> np.ndarray:
    """The data of accessor ``index`` (float32 or uint32), shaped (count, components)."""
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    dtype = np.uint32 if acc["componentType"] == _UINT else np.float32
    arr = np.frombuffer(blob, dtype=dtype, count=acc["count"] * width, offset=view["byteOffset"])
    return arr.reshape(acc["count"], width)
