"""Material side of loading: MTL parsing, texture references, images as float arrays.

trimesh loads textures quietly: a texture it cannot find or parse (missing
file, ``map_Kd -s 1 1 1 tex.png`` options, ...) only reaches its DEBUG log, and
a material without ``Kd`` becomes trimesh's default grey. So the loaders read
the MTL / glTF material references themselves, load what trimesh missed and
warn about what does not exist.
"""

from __future__ import annotations

import base64
import binascii
import contextlib
import io
import json
import re
import struct
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote

import numpy as np
from PIL import Image

from ._errors import ModelError, ModelPathError, warn

#: Most pixels (width x height) a model texture may have. Checked from the image
#: header before anything is decoded: a 657 KB PNG declaring 20000 x 20000 pixels
#: would otherwise take gigabytes once converted to float. The same default as
#: ``tonekit.io.DEFAULT_MAX_PIXELS`` (64 Mpx, an 8192 x 8192 texture), kept here
#: because the renderer does not import tonekit.
DEFAULT_MAX_PIXELS = 64 * 1024 * 1024

# Options of an MTL texture statement and how many arguments each takes
# (Wavefront MTL spec); stripped so that the rest of the line is the file name.
_MAP_OPTIONS = {
    "-blendu": 1,
    "-blendv": 1,
    "-bm": 1,
    "-boost": 1,
    "-cc": 1,
    "-clamp": 1,
    "-imfchan": 1,
    "-mm": 2,
    "-o": 3,
    "-s": 3,
    "-t": 3,
    "-texres": 1,
    "-type": 1,
}


@dataclass
class MtlMaterial:
    """What the renderer uses from one ``newmtl`` block."""

    name: str
    kd: tuple[float, float, float] | None = None
    alpha: float | None = None  # from ``d`` (dissolve); ``Tr`` is ignored
    map_kd: str | None = None  # file name as written, options stripped


def _map_file_name(rest: str) -> str:
    """The file name of a ``map_*`` statement: the text after the options.

    Names may contain spaces, so everything after the last option is the name.
    """
    tokens = list(re.finditer(r"\S+", rest))
    i = 0
    while i < len(tokens) and tokens[i].group().lower() in _MAP_OPTIONS:
        i += 1 + _MAP_OPTIONS[tokens[i].group().lower()]
    return rest[tokens[i].start() :].strip() if i < len(tokens) else ""


def parse_mtl(text: str) -> dict[str, MtlMaterial]:
    """Materials of an MTL file by name (only Kd, d and map_Kd are read)."""
    materials: dict[str, MtlMaterial] = {}
    current: MtlMaterial | None = None
    for raw in text.splitlines():
        parts = raw.strip().split(None, 1)
        if not parts or parts[0].startswith("#"):
            continue
        key = parts[0].lower()
        rest = parts[1] if len(parts) > 1 else ""
        # '#' is legal in file names: strip trailing comments only off non-file statements.
        if not key.startswith("map_"):
            rest = rest.split("#", 1)[0]
        rest = rest.strip()
        if key == "newmtl":
            name = " ".join(rest.split())  # as trimesh names it
            current = MtlMaterial(name=name)
            materials[name] = current
        elif current is None:
            continue
        elif key == "kd":
            values = rest.split()
            try:
                rgb = [float(v) for v in values[:3]]
            except ValueError:
                continue  # e.g. "Kd spectral file.rfl": not a colour, keep the default
            if len(rgb) == 1:
                rgb = rgb * 3
            if len(rgb) == 3:
                current.kd = (rgb[0], rgb[1], rgb[2])
        elif key == "d":
            # Only "d" (dissolve): exporters disagree on whether "Tr" means opacity or
            # transparency, and reading it wrong makes a model invisible.
            try:
                current.alpha = float(rest.split()[-1])
            except (ValueError, IndexError):
                continue
        elif key == "map_kd":
            current.map_kd = _map_file_name(rest) or None
    return materials


class OutsideRoot(OSError):
    """A file a model names exists but resolves outside the folder loading is confined to
    (an ``OSError``, so a reader that treats a missing file as missing treats it alike)."""

    def __init__(self, path: Path, root: Path):
        super().__init__(f"'{path}' is outside '{root}'")
        self.path = path
        self.root = root


def inside(path: Path, root: Path | None) -> bool:
    """True when ``path`` (symlinks followed) is inside ``root``, or ``root`` is None."""
    if root is None:
        return True
    try:
        return Path(path).resolve().is_relative_to(root)
    except (OSError, RuntimeError):  # a loop of links, a name too long: not inside
        return False


def resolve_reference(name: str, *folders: Path, root: Path | None = None) -> Path | None:
    """First existing file for ``name`` as written, with '/' separators, or by base name.

    With ``root`` (a resolved folder), a file is taken only when it resolves inside it; when
    the only files found are outside, :class:`OutsideRoot` names the first. None: no file.
    """
    name = name.strip().strip('"')
    candidates = [name, name.replace("\\", "/")]
    candidates.append(Path(candidates[-1]).name)
    outside: list[Path] = []
    for folder in folders:
        for c in candidates:
            path = Path(c) if Path(c).is_absolute() else folder / c
            try:
                found = path.is_file()
            except OSError:  # a name too long for the file system, say: no such file
                found = False
            if not found:
                continue
            if inside(path, root):
                return path
            outside.append(path)
    if outside:
        raise OutsideRoot(outside[0], root)
    return None


def _outside_warning(model: Path, exc: OutsideRoot, what: str, effect: str) -> None:
    warn(f"{model}: {what} '{exc.path}' is outside '{exc.root}' (the folder this load may "
         f"read); not read: {effect}", stacklevel=4)  # fmt: skip


def mtllib_names(obj_text: str) -> list[str]:
    """File names of the ``mtllib`` statements of an OBJ file."""
    names = []
    for line in obj_text.splitlines():
        stripped = line.strip()
        if stripped.lower().startswith("mtllib"):
            rest = stripped[6:].strip()
            if rest:
                names.append(rest)
    return names


def _reference(name: str, *folders: Path, root, model: Path, what: str, effect: str):
    """``(file, outside)``: :func:`resolve_reference`'s file, or None with ``outside`` True
    when the only files found are outside ``root`` (warned about here, not read)."""
    try:
        return resolve_reference(name, *folders, root=root), False
    except OutsideRoot as exc:
        _outside_warning(model, exc, what, effect)
        return None, True


def obj_materials(
    obj_path: Path, root: Path | None = None
) -> dict[str, tuple[MtlMaterial, Path | None, Path]]:
    """Read the MTL libraries of an OBJ; warn about missing libraries and textures, and
    about those outside ``root`` (not read).

    Returns ``{material name: (material, resolved texture path or None, mtl path)}``.
    """
    folder = obj_path.parent
    text = obj_path.read_text(encoding="utf-8", errors="replace")
    result: dict[str, tuple[MtlMaterial, Path | None, Path]] = {}
    untextured = "its materials are drawn untextured white"
    for lib in mtllib_names(text):
        # A name with spaces is one file if it exists, else several space-separated files.
        ref = {"root": root, "model": obj_path, "what": "material library", "effect": untextured}
        found = [_reference(lib, folder, **ref)]
        if found[0][0] is None and not found[0][1]:
            found = [_reference(n, folder, **ref) for n in lib.split()]
        if not all(path is not None or outside for path, outside in found):
            warn(
                f"{obj_path}: material library '{folder / lib}' not found; {untextured}",
                stacklevel=4,
            )
        for mtl_path in [path for path, _ in found if path is not None]:
            mtl_text = mtl_path.read_text(encoding="utf-8", errors="replace")
            for name, mat in parse_mtl(mtl_text).items():
                texture = None
                if mat.map_kd:
                    texture, outside = _reference(
                        mat.map_kd,
                        mtl_path.parent,
                        folder,
                        root=root,
                        model=obj_path,
                        what="texture file",
                        effect=f"material '{name}' in {mtl_path.name} is drawn untextured",
                    )
                    if texture is None and not outside:
                        warn(
                            f"{obj_path}: texture file '{mtl_path.parent / mat.map_kd}' "
                            f"(material '{name}' in {mtl_path.name}) not found; "
                            "drawing that material untextured (its Kd colour, white if unset)",
                            stacklevel=4,
                        )
                result[name] = (mat, texture, mtl_path)
    return result


def _gltf_json(path: Path) -> dict | None:
    """The JSON part of a .gltf / .glb, or None if it cannot be read (trimesh reports that).

    Of a .glb only the header and the JSON chunk are read, not its (possibly huge) BIN."""
    try:
        if path.suffix.lower() == ".glb":
            with open(path, "rb") as f:
                head = f.read(20)
                if len(head) < 20 or head[:4] != b"glTF":
                    return None
                length, kind = struct.unpack_from("<I4s", head, 12)
                if kind != b"JSON":
                    return None
                data = f.read(min(length, max(path.stat().st_size - 20, 0)))
        else:
            data = path.read_bytes()
        doc = json.loads(data.decode("utf-8"))
    except (OSError, ValueError, struct.error):
        return None
    return doc if isinstance(doc, dict) else None


def gltf_file(path: Path, uri, root: Path | None) -> Path | None:
    """The file a glTF URI names (relative to the glTF), when it is one inside ``root``;
    None for a data URI or not a string; :class:`OutsideRoot` when it leaves ``root``."""
    if not isinstance(uri, str) or uri.startswith("data:"):
        return None
    target = path.parent / unquote(uri)
    if not inside(target, root):
        raise OutsideRoot(target, root)
    return target


def check_gltf_references(path: Path, root: Path | None) -> None:
    """Every external file of a glTF, against ``root``: a buffer outside it (geometry the
    model cannot do without) is a :class:`ModelPathError`, an image outside it a warning
    (its materials are drawn untextured: the loader's resolver does not read it)."""
    if root is None:
        return
    doc = _gltf_json(path) or {}
    for kind in ("buffers", "images"):
        entries = doc.get(kind) if isinstance(doc.get(kind), list) else []
        for entry in entries:
            try:
                gltf_file(path, entry.get("uri") if isinstance(entry, dict) else None, root)
            except OutsideRoot as exc:
                if kind == "buffers":
                    raise ModelPathError(
                        f"'{path}': buffer file '{exc.path}' is outside '{root}' (the folder "
                        "this load may read)",
                        path=exc.path,
                    ) from None
                _outside_warning(path, exc, "texture file", "its materials are drawn untextured")


def _file_size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError:
        return 0


def model_bytes(path: Path) -> int:
    """Bytes loading the model file ``path`` reads into memory, from its size and, for a
    glTF, its JSON (nothing is decoded): the file itself (trimesh reads it whole: a
    .glb's BIN chunk with it) and every glTF buffer at the larger of its declared
    ``byteLength`` and the size of the file it names (a data URI: its declared length)
    beyond what the file itself holds. A lower bound for text formats (OBJ, PLY), whose
    parsed arrays come on top.
    """
    total = _file_size(path)
    if path.suffix.lower() not in (".gltf", ".glb"):
        return total
    doc = _gltf_json(path) or {}
    buffers = doc.get("buffers") if isinstance(doc.get("buffers"), list) else []
    glb = path.suffix.lower() == ".glb"
    for i, b in enumerate(buffers):
        if not isinstance(b, dict):
            continue
        declared = b.get("byteLength")
        declared = int(declared) if isinstance(declared, int | float) and declared > 0 else 0
        uri = b.get("uri")
        if uri is None and glb and i == 0:
            total += max(0, declared - total)  # the BIN chunk: in the file, unless it lies
        elif isinstance(uri, str) and not uri.startswith("data:"):
            total += max(declared, _file_size(path.parent / unquote(uri)))
        else:
            total += declared
    return total


def warn_missing_gltf_images(path: Path, root: Path | None = None) -> None:
    """Warn about every external image of a glTF that does not exist next to it."""
    doc = _gltf_json(path)
    if doc is None:
        return
    for image in doc.get("images", []) or []:
        try:
            target = gltf_file(path, image.get("uri") if isinstance(image, dict) else None, root)
        except OutsideRoot:
            continue  # check_gltf_references says so
        if target is not None and not target.is_file():
            warn(
                f"{path}: texture file '{target}' not found; "
                "materials using it are drawn untextured (base colour factor only)",
                stacklevel=3,
            )


def image_to_float(image: Image.Image | np.ndarray) -> np.ndarray:
    """A PIL image (or array) as (H, W, 4) float32 in [0, 1], row 0 = top, straight alpha."""
    if isinstance(image, Image.Image):
        if image.mode == "P":
            image = image.convert("RGBA")  # palette, maybe with transparency
        elif image.mode not in ("L", "LA", "RGB", "RGBA", "I;16", "I;16B", "I;16L", "I", "F"):
            image = image.convert("RGBA")  # CMYK, YCbCr, ...
        arr = np.asarray(image)
    else:
        arr = np.asarray(image)
    if arr.dtype == np.uint8:
        a = arr.astype(np.float32) / 255.0
    elif arr.dtype in (np.uint16, np.dtype(">u2"), np.dtype("<u2")):
        a = arr.astype(np.float32) / 65535.0
    elif np.issubdtype(arr.dtype, np.integer):
        a = np.clip(arr.astype(np.float32) / 65535.0, 0.0, 1.0)  # PIL mode "I" from 16-bit PNG
    else:
        a = np.clip(arr.astype(np.float32), 0.0, 1.0)
    if a.ndim == 2:
        a = a[:, :, None]
    channels = a.shape[2]
    if channels == 1:
        a = np.concatenate([a, a, a, np.ones_like(a)], axis=2)
    elif channels == 2:
        a = np.concatenate([a[:, :, :1]] * 3 + [a[:, :, 1:]], axis=2)
    elif channels == 3:
        a = np.concatenate([a, np.ones_like(a[:, :, :1])], axis=2)
    return np.ascontiguousarray(a[:, :, :4], dtype=np.float32)


def check_image_size(size, max_pixels: int, source: str, model_path: Path) -> None:
    """Raise :class:`ModelError` when a ``(width, height)`` image is over ``max_pixels``."""
    w, h = (int(v) for v in size)
    if w * h > max_pixels:
        raise ModelError(
            f"'{model_path}': texture {source} is {w}x{h} ({w * h / 2**20:.1f} Mpx), over the "
            f"pixel limit of {max_pixels / 2**20:.1f} Mpx (max_pixels={max_pixels})"
        )


@contextlib.contextmanager
def pil_limit(max_pixels: int) -> Iterator[None]:
    """PIL's own decompression-bomb limit raised to ``max_pixels`` for the block, warnings off.

    Every image is checked against ``max_pixels`` from its header first (:func:`check_header`),
    so PIL's lower default limit would only turn a permitted image into trimesh's silent
    "texture failed" or a ``DecompressionBombError``. Not thread-safe (PIL's limit is global).
    """
    old = Image.MAX_IMAGE_PIXELS
    if old is not None:
        Image.MAX_IMAGE_PIXELS = max(old, int(max_pixels))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            yield
    finally:
        Image.MAX_IMAGE_PIXELS = old


def check_header(source, data, max_pixels: int, model_path: Path) -> None:
    """Check the pixel count of an image file or bytes from its header (nothing decoded).

    Unreadable images pass: the loaders report those (a warning, the material untextured).
    """
    stream = io.BytesIO(data) if isinstance(data, bytes | bytearray) else data
    old = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None  # only the header is read: PIL's bomb check is ours here
    try:
        with Image.open(stream) as im:
            size = im.size
    except Exception:  # PIL raises many types on garbage; the loaders report those
        return
    finally:
        Image.MAX_IMAGE_PIXELS = old
    check_image_size(size, max_pixels, source, model_path)


def load_image(
    path: Path, model_path: Path, max_pixels: int = DEFAULT_MAX_PIXELS
) -> np.ndarray | None:
    """Read a texture file with PIL; warn and return None if it cannot be decoded.

    Over ``max_pixels`` (checked from the header, before decoding) is a :class:`ModelError`.
    """
    check_header(f"'{path.name}'", path, max_pixels, model_path)
    try:
        with pil_limit(max_pixels), Image.open(path) as im:
            im.load()
            return image_to_float(im)
    except (OSError, ValueError) as exc:
        warn(
            f"{model_path}: texture file '{path}' cannot be read ({exc}); "
            "drawing that material untextured",
            stacklevel=5,
        )
        return None


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 encoding of linear values in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def _data_uri(uri: str) -> bytes | None:
    try:
        return base64.b64decode(uri.split(",", 1)[1], validate=False)
    except (IndexError, ValueError, binascii.Error):
        return None


def _glb_bin(data: bytes) -> bytes | None:
    """The BIN chunk of a GLB container, if any."""
    offset = 12
    while offset + 8 <= len(data):
        length, kind = struct.unpack_from("<I4s", data, offset)
        if kind == b"BIN\x00":
            return data[offset + 8 : offset + 8 + length]
        offset += 8 + length + (-length % 4)
    return None


def gltf_images(path: Path, root: Path | None = None) -> Iterator[tuple[str, object]]:
    """The images of a .gltf / .glb as ``(description, bytes or file path)``, best effort;
    files outside ``root`` are not read."""
    doc = _gltf_json(path)
    if doc is None:
        return
    data = path.read_bytes() if path.suffix.lower() == ".glb" else b""
    buffers = doc.get("buffers") if isinstance(doc.get("buffers"), list) else []
    views = doc.get("bufferViews") if isinstance(doc.get("bufferViews"), list) else []
    loaded: dict[int, bytes | None] = {}

    def buffer(i: int) -> bytes | None:
        if i not in loaded:
            b = buffers[i] if 0 <= i < len(buffers) and isinstance(buffers[i], dict) else {}
            uri = b.get("uri")
            if uri is None:
                loaded[i] = _glb_bin(data) if i == 0 and data else None
            elif isinstance(uri, str) and uri.startswith("data:"):
                loaded[i] = _data_uri(uri)
            elif isinstance(uri, str) and inside(path.parent / unquote(uri), root):
                target = path.parent / unquote(uri)
                loaded[i] = target.read_bytes() if target.is_file() else None
            else:
                loaded[i] = None
        return loaded[i]

    images = doc.get("images") if isinstance(doc.get("images"), list) else []
    for n, image in enumerate(images):
        if not isinstance(image, dict):
            continue
        label = f"image {n}" + (f" '{image['name']}'" if isinstance(image.get("name"), str) else "")
        uri, view = image.get("uri"), image.get("bufferView")
        try:
            if isinstance(uri, str) and uri.startswith("data:"):
                blob = _data_uri(uri)
            elif isinstance(uri, str):
                target = path.parent / unquote(uri)
                blob = target if inside(target, root) and target.is_file() else None
                label = f"'{unquote(uri)}'"
            elif isinstance(view, int) and 0 <= view < len(views):
                v = views[view]
                raw = buffer(int(v.get("buffer", 0)))
                start = int(v.get("byteOffset", 0))
                blob = None if raw is None else raw[start : start + int(v.get("byteLength", 0))]
            else:
                blob = None
        except (TypeError, ValueError, AttributeError, OSError):
            blob = None
        if blob is not None:
            yield label, blob


def ply_texture_names(path: Path) -> list[str]:
    """File names of a PLY header's ``comment TextureFile NAME`` lines."""
    names = []
    try:
        with open(path, "rb") as fh:
            head = fh.read(1 << 16)
    except OSError:
        return names
    for line in head.split(b"end_header", 1)[0].splitlines():
        parts = line.decode("latin-1").strip().split(None, 2)
        if len(parts) == 3 and parts[0] == "comment" and parts[1].lower() == "texturefile":
            names.append(parts[2].strip())
    return names
