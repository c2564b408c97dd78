"""Load model files (OBJ+MTL, PLY, STL, glTF/GLB) into :class:`tonekit.renderer.mesh.Mesh` lists.

Through trimesh with ``process=False``: positions stay exactly as stored (no
vertex merging, no recentring or rescaling), face order is kept. trimesh's
``process=True`` would merge duplicate vertices, which is harmless for the
positions but reorders vertices and drops the per-corner data of formats that
split vertices at seams; normals here are instead computed on a merged *copy*
of the positions (see :mod:`._normals`), which gives the same smoothness.
"""

from __future__ import annotations

import contextlib
import logging
import re
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import PIL.Image
import trimesh
from trimesh.resolvers import Resolver
from trimesh.visual.color import ColorVisuals
from trimesh.visual.material import PBRMaterial, SimpleMaterial, color_image
from trimesh.visual.texture import TextureVisuals

from ..mesh import Mesh
from . import _materials
from ._errors import ModelError, ModelPathError, warn
from ._formats import SUPPORTED_EXTENSIONS
from ._geometry import Geometry, build_mesh, check_arrays
from ._normals import DEFAULT_CREASE_ANGLE

#: Python module -> the package to install for it, for "needs package X" messages.
_PIP_NAMES = {"PIL": "pillow", "DracoPy": "DracoPy", "yaml": "pyyaml", "lxml": "lxml"}
#: glTF extensions that need an optional module, and that module.
_GLTF_EXTENSION_MODULES = {"KHR_draco_mesh_compression": "DracoPy"}


def _check_path(path: Path) -> str:
    if not path.exists():
        raise ModelError(f"model file not found: '{path}'")
    if not path.is_file():
        raise ModelError(f"model path is not a file: '{path}'")
    ext = path.suffix.lower()
    if ext not in SUPPORTED_EXTENSIONS:
        raise ModelError(
            f"'{path}': unsupported model format '{ext or '(no extension)'}'; "
            f"supported: {', '.join(SUPPORTED_EXTENSIONS)}"
        )
    return ext


def _missing_module(path: Path, what: str, module: str) -> ModelError:
    package = _PIP_NAMES.get(module, module)
    return ModelError(
        f"'{path}': reading {what} needs the Python package '{package}', which is not "
        f"installed (pip install {package})"
    )


def _check_gltf_extensions(path: Path) -> None:
    """A glTF that requires an extension whose module is missing: say so, not 'corrupt'."""
    doc = _materials._gltf_json(path)
    required = doc.get("extensionsRequired") if isinstance(doc, dict) else None
    for name in required if isinstance(required, list) else []:
        module = _GLTF_EXTENSION_MODULES.get(name) if isinstance(name, str) else None
        if module is None:
            continue
        try:
            __import__(module)
        except ImportError:
            raise _missing_module(path, f"its {name} data", module) from None


class _Collect(logging.Handler):
    """Keeps trimesh's log warnings of one load, to re-issue as ModelWarning lines."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        message = " ".join(record.getMessage().split())
        if message not in self.messages:
            self.messages.append(message)


@contextlib.contextmanager
def _trimesh_log(path: Path):
    """Route trimesh's logging (which Python would print to stderr) into ModelWarnings."""
    logger = logging.getLogger("trimesh")
    handler = _Collect()
    logger.addHandler(handler)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        for message in handler.messages:
            warn(f"{path}: trimesh: {message}", stacklevel=5)


class ConfinedResolver(Resolver):
    """trimesh's resolver for the files a model names (MTL, textures, glTF buffers and
    images), relative to the model's folder and only inside ``root``: the same lookup as
    the loader's own (:func:`._materials.resolve_reference`), so trimesh reads nothing the
    loader would refuse. Read-only."""

    def __init__(self, model: Path, root: Path):
        self.parent = Path(model).parent
        self.root = root
        self.file_path = str(model)
        self.file_name = Path(model).name

    def get(self, name: str) -> bytes:
        path = _materials.resolve_reference(str(name), self.parent, root=self.root)
        if path is None:
            raise FileNotFoundError(name)
        return path.read_bytes()

    def keys(self):
        return iter(())  # nothing is listed: files are reached by the names the model gives

    def namespaced(self, namespace: str) -> ConfinedResolver:
        return ConfinedResolver(self.parent / namespace / self.file_name, self.root)

    def write(self, name: str, data) -> None:
        raise PermissionError(f"model loading does not write files ({name!r})")


def _read_scene(path: Path, ext: str, max_pixels: int, root: Path | None) -> trimesh.Scene:
    load_scene = getattr(trimesh, "load_scene", None)
    resolver = None if root is None else ConfinedResolver(path, root)
    try:
        with _trimesh_log(path), _materials.pil_limit(max_pixels):
            if load_scene is not None:
                return load_scene(str(path), file_type=ext[1:], process=False, resolver=resolver)
            return trimesh.load(
                str(path), file_type=ext[1:], force="scene", process=False, resolver=resolver
            )
    except ImportError as exc:
        # An optional module trimesh needs for this file, not a broken file.
        module = (exc.name or str(exc)).split(".")[0]
        raise _missing_module(path, f"this {ext[1:].upper()} file", module) from exc
    except Exception as exc:
        # trimesh's parsers raise anything from ValueError to struct.error and
        # IndexError on corrupt input; all of them mean "this file is broken".
        raise ModelError(
            f"cannot read model '{path}' as {ext[1:].upper()}: {type(exc).__name__}: {exc}"
        ) from exc


def _unit_color(values: np.ndarray) -> np.ndarray:
    """Colours of any dtype as float RGBA in [0, 1]."""
    c = np.asarray(values)
    if np.issubdtype(c.dtype, np.integer):
        c = c.astype(np.float64) / float(np.iinfo(c.dtype).max)
    c = np.clip(c.astype(np.float64), 0.0, 1.0)
    if c.ndim == 1:
        c = c[None]
    if c.shape[-1] == 3:
        c = np.concatenate([c, np.ones(c.shape[:-1] + (1,))], axis=-1)
    return c


def _to_srgb(rgba: np.ndarray) -> np.ndarray:
    out = np.array(rgba, dtype=np.float64)
    out[..., :3] = _materials.linear_to_srgb(out[..., :3])
    return out


class _Visual:
    """The Mesh fields one trimesh visual provides."""

    def __init__(self):
        self.uvs: np.ndarray | None = None
        self.colors: np.ndarray | None = None  # per vertex
        self.face_colors: np.ndarray | None = None  # per face, split later
        self.texture: np.ndarray | None = None
        self.base_color = np.ones(4)


def _texture_visual(
    geom, vis: TextureVisuals, ext, obj_materials, path, label, max_pixels
) -> _Visual:
    out = _Visual()
    n = len(geom.vertices)
    if vis.uv is not None and len(vis.uv) == n:
        out.uvs = np.asarray(vis.uv, dtype=np.float64)
    mat = vis.material
    image = None
    if isinstance(mat, PBRMaterial):
        image = mat.baseColorTexture
        if mat.baseColorFactor is not None:
            # glTF factors are linear (glTF 2.0, "metallic-roughness material").
            out.base_color = _to_srgb(_unit_color(mat.baseColorFactor)[0])
    elif isinstance(mat, SimpleMaterial):
        image = mat.image
        # trimesh's SimpleMaterial.diffuse defaults to grey when the MTL has no Kd
        # (and for materials it invents), so the colour comes from our own MTL parse.
        entry = obj_materials.get(mat.name) if ext == ".obj" else None
        if entry is not None:
            mtl, texture_path, _ = entry
            if mtl.kd is not None:
                out.base_color[:3] = np.clip(mtl.kd, 0.0, 1.0)
            if mtl.alpha is not None:
                out.base_color[3] = np.clip(mtl.alpha, 0.0, 1.0)
            if image is None and texture_path is not None:
                # trimesh could not resolve it (options in map_Kd, odd paths): load it here.
                out.texture = _materials.load_image(texture_path, path, max_pixels)
    if image is not None and not is_placeholder_image(image):
        # trimesh's PIL images are still lazy (header only): check before decoding.
        if hasattr(image, "size"):
            _materials.check_image_size(image.size, max_pixels, f"of '{label}'", path)
        with _materials.pil_limit(max_pixels):
            out.texture = _materials.image_to_float(image)
    if out.texture is not None and out.uvs is None:
        warn(
            f"{path}: '{label}' has a texture but no UV coordinates; texture ignored", stacklevel=5
        )
        out.texture = None
    extra = getattr(vis, "vertex_attributes", {}).get("color")
    if extra is not None and len(extra) == n:  # glTF COLOR_0 beside a texture
        out.colors = _to_srgb(_unit_color(extra))
    return out


def _color_visual(vis: ColorVisuals, ext: str) -> _Visual:
    out = _Visual()
    kind = vis.kind
    # glTF COLOR_0 is linear; PLY/OBJ/STL colours are stored as display (sRGB) values.
    convert = _to_srgb if ext in (".glb", ".gltf") else (lambda c: c)
    if kind == "vertex":
        out.colors = convert(_unit_color(vis.vertex_colors))
    elif kind == "face":
        out.face_colors = convert(_unit_color(vis.face_colors))
    return out


def _file_normals(geom) -> np.ndarray | None:
    """Normals stored in the file, if trimesh read any (it caches them on load), as stored."""
    # trimesh keeps file normals in its cache; asking for .vertex_normals otherwise
    # computes area-weighted ones on the split mesh, which would show UV seams.
    if "vertex_normals" not in geom._cache:
        return None
    return np.asarray(geom.vertex_normals, dtype=np.float64)


def read_geometry(
    geom: trimesh.Trimesh, *, label: str, path: Path, ext: str, obj_materials: dict, max_pixels
) -> Geometry | None:
    """The arrays of one trimesh geometry as the file stores them (None when empty)."""
    positions = np.asarray(geom.vertices, dtype=np.float64)
    faces = np.asarray(geom.faces, dtype=np.int64).reshape(-1, 3)
    if not check_arrays(positions, faces, label=label, path=path):
        return None
    vis = geom.visual
    if isinstance(vis, TextureVisuals):
        visual = _texture_visual(geom, vis, ext, obj_materials, path, label, max_pixels)
    elif isinstance(vis, ColorVisuals):
        visual = _color_visual(vis, ext)
    else:
        visual = _Visual()
    return Geometry(
        positions=positions,
        faces=faces,
        uvs=visual.uvs,
        colors=visual.colors,
        face_colors=visual.face_colors,
        normals=_file_normals(geom),
        texture=visual.texture,
        base_color=np.asarray(visual.base_color, dtype=np.float64),
        material=_material_name(vis),
    )


def _material_name(vis) -> str:
    """The name of a visual's material (OBJ ``usemtl``, glTF ``materials[].name``), or ""."""
    name = getattr(getattr(vis, "material", None), "name", None)
    return name if isinstance(name, str) else ""


_OBJ_ZERO_INDEX = re.compile(rb"^[ \t]*f[ \t][^\n#]*?(?<=[ \t/])[-+]?0+(?=[/ \t\r#]|$)", re.M)


def _check_obj_indices(path: Path) -> None:
    """OBJ indices start at 1 (negative ones count back): 0 is an error, not index -1.

    trimesh turns a 0 into -1, the last vertex, silently; so the raw file is checked.
    """
    try:
        data = path.read_bytes()
    except OSError:
        return  # trimesh reports an unreadable file
    m = _OBJ_ZERO_INDEX.search(data)
    if m is not None:
        line = data.count(b"\n", 0, m.start()) + 1
        text = m.group(0).decode("utf-8", "replace").strip()
        raise ModelError(
            f"'{path}' line {line}: face index 0 in '{text[:60]}' (OBJ indices start at 1, "
            "negative ones count back from the last vertex)"
        )


def _ply_textures(path: Path, root: Path | None) -> list[Path]:
    """The texture files a PLY header names that exist (inside ``root``)."""
    found = []
    for name in _materials.ply_texture_names(path):
        try:
            p = _materials.resolve_reference(name, path.parent, root=root)
        except _materials.OutsideRoot:
            continue  # trimesh's confined resolver does not read it either
        if p is not None:
            found.append(p)
    return found


def _check_textures(
    path: Path, ext: str, obj_materials: dict, max_pixels: int, root: Path | None
) -> None:
    """Every texture a model references, checked against ``max_pixels`` from its header."""
    if ext == ".obj":
        sources = [(f"'{tex.name}'", tex) for _, tex, _ in obj_materials.values() if tex]
    elif ext in (".gltf", ".glb"):
        sources = list(_materials.gltf_images(path, root))
    elif ext == ".ply":
        sources = [(f"'{p.name}'", p) for p in _ply_textures(path, root)]
    else:
        sources = []
    for label, source in sources:
        _materials.check_header(label, source, max_pixels, path)


def _dependencies(path: Path, ext: str, obj_materials: dict) -> list[Path]:
    """The other files a model file reads (MTL libraries, textures, glTF buffers): a change
    to any of them is a new version of the model for :mod:`._cache`."""
    found: list[Path] = []
    if ext == ".obj":
        for _, texture, mtl in obj_materials.values():
            found += [mtl] + ([texture] if texture is not None else [])
    elif ext in (".gltf", ".glb"):
        doc = _materials._gltf_json(path) or {}
        for key in ("buffers", "images"):
            entries = doc.get(key) if isinstance(doc.get(key), list) else []
            for entry in entries:
                uri = entry.get("uri") if isinstance(entry, dict) else None
                if isinstance(uri, str) and not uri.startswith("data:"):
                    found.append(path.parent / unquote(uri))
    elif ext == ".ply":
        found += _ply_textures(path, None)
    return list(dict.fromkeys(found))


@dataclass
class FileGeometry:
    """What :func:`read_file` found: ``(label, transform, geometry)`` per geometry node,
    the kinds of node it skipped, and the other files it read (:func:`_dependencies`)."""

    parts: list[tuple[str, np.ndarray, Geometry]]
    skipped: list[str]
    dependencies: list[Path]


def read_file(
    path: Path,
    *,
    max_pixels: int = _materials.DEFAULT_MAX_PIXELS,
    check_memory=None,
    root: Path | None = None,
) -> FileGeometry:
    """Read a model file through trimesh into the arrays it stores (no normal rules yet).

    ``check_memory(nbytes, what)``, when given, is called with what loading reads into
    memory (:func:`._materials.model_bytes`: the file and its glTF buffers, from sizes and
    the glTF's JSON) before anything is parsed, and raises to refuse it (the caller's
    memory budget). ``root`` (a resolved folder) confines every file read: see
    :func:`tonekit.renderer.models.load_model`.
    """
    path = Path(path)
    if root is not None and not _materials.inside(path, root):
        raise ModelPathError(
            f"model file '{path}' is outside '{root}' (the folder this load may read)", path=path
        )
    ext = _check_path(path)
    if ext in (".gltf", ".glb"):
        _materials.check_gltf_references(path, root)  # a buffer outside: before anything
    if check_memory is not None:
        check_memory(_materials.model_bytes(path), f"model '{path}' (the file and its buffers)")
    obj_materials = {}
    if ext == ".obj":
        _check_obj_indices(path)
        obj_materials = _materials.obj_materials(path, root)
    elif ext in (".gltf", ".glb"):
        _materials.warn_missing_gltf_images(path, root)
        _check_gltf_extensions(path)
    _check_textures(path, ext, obj_materials, max_pixels, root)
    scene = _read_scene(path, ext, max_pixels, root)

    parts: list[tuple[str, np.ndarray, Geometry]] = []
    skipped: list[str] = []
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry[geom_name]
        label = path.name if len(scene.graph.nodes_geometry) == 1 else f"{path.name}:{node}"
        if not isinstance(geom, trimesh.Trimesh):
            skipped.append(type(geom).__name__)
            continue
        geometry = read_geometry(
            geom, label=label, path=path, ext=ext, obj_materials=obj_materials,
            max_pixels=max_pixels,
        )  # fmt: skip
        if geometry is None:
            skipped.append("empty mesh")
            continue
        parts.append((label, np.asarray(transform, dtype=np.float64), geometry))
    return FileGeometry(parts, skipped, _dependencies(path, ext, obj_materials))


def load_file(
    path: str | Path,
    *,
    smooth_normals: bool = True,
    file_normals: bool = True,
    crease_angle: float | None = None,
    default_crease: float = DEFAULT_CREASE_ANGLE,
    max_pixels: int = _materials.DEFAULT_MAX_PIXELS,
    check_memory=None,
    dependencies: list[Path] | None = None,
    root: Path | None = None,
) -> list[Mesh]:
    """Load a model file; see :func:`tonekit.renderer.models.load_model` for the rules.

    ``file_normals=False`` ignores normals stored in the file and computes them.
    ``default_crease`` is the crease angle for meshes without (used) normals when
    ``crease_angle`` is None. ``check_memory``: see :func:`read_file`. ``dependencies``,
    a list, receives the other files read. ``root``: see :func:`read_file`.
    """
    path = Path(path)
    found = read_file(path, max_pixels=max_pixels, check_memory=check_memory, root=root)
    if dependencies is not None:
        dependencies.extend(found.dependencies)
    meshes = [
        build_mesh(
            geometry,
            transform,
            label=label,
            smooth_normals=smooth_normals,
            file_normals=file_normals,
            crease_angle=crease_angle,
            default_crease=default_crease,
        )
        for label, transform, geometry in found.parts
    ]
    skipped = found.skipped
    if not meshes:
        what = f" (found only: {', '.join(sorted(set(skipped)))})" if skipped else ""
        raise ModelError(f"'{path}' contains no triangles{what}")
    if skipped:
        warn(
            f"{path}: skipped {len(skipped)} non-triangle geometries "
            f"({', '.join(sorted(set(skipped)))})",
            stacklevel=3,
        )
    return meshes


def is_placeholder_image(image) -> bool:
    """True for trimesh's stand-in texture (``empty_material``: 2x2 uniform grey).

    trimesh attaches it to meshes that have UVs but no material (PLY, OBJ
    without MTL); it is not part of the file and must not tint the model.
    """
    if not isinstance(image, PIL.Image.Image) or image.size != (2, 2):
        return False
    return np.array_equal(np.asarray(image.convert("RGBA")), np.asarray(color_image()))
