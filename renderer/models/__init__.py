"""Mesh loading and built-in models: files and ``builtin:NAME`` specs to lists of Mesh.

Pure NumPy + trimesh, for model files only (the built-ins are procedural or shipped as
NumPy arrays: a ``builtin:`` model does not import trimesh); no GL. A *model* is a
``list[Mesh]``, one Mesh per sub-mesh / material (see :mod:`tonekit.renderer.mesh`).
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import numpy as np

from ..mesh import Mesh
from ._builtins import PREFIX, builtin_name, builtin_names, builtin_view, load_builtin
from ._cache import cache_info, cache_key_path, cached, clear_cache
from ._errors import ModelError, ModelPathError, ModelWarning, collect_warnings
from ._formats import SUPPORTED_EXTENSIONS
from ._materials import DEFAULT_MAX_PIXELS
from ._normals import DEFAULT_CREASE_ANGLE, smoothed_vertex_normals

__all__ = [
    "DEFAULT_CREASE_ANGLE",
    "DEFAULT_MAX_PIXELS",
    "SUPPORTED_EXTENSIONS",
    "UP_AXES",
    "ModelError",
    "ModelPathError",
    "ModelWarning",
    "builtin_names",
    "builtin_view",
    "cache_info",
    "clear_cache",
    "collect_warnings",
    "load_model",
    "smoothed_normals",
]

#: The model-file loader: trimesh (and the SciPy it brings) and the file formats, imported
#: with the first model file, so that a ``builtin:`` model never loads them.
_FILE_LOADER = "tonekit.renderer.models._loader"

#: Values of ``load_model(up_axis=...)``.
UP_AXES = ("y", "z")
# Z-up to tonekit's Y-up: a -90 degree turn about x, (x, y, z) -> (x, z, -y); a rotation
# (determinant +1), so handedness and triangle winding are kept. The same conversion as
# Blender's glTF exporter ("+Y up").
_Z_UP_TO_Y_UP = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


def _check_options(up_axis, crease_angle, smooth_normals, max_pixels) -> float | None:
    if up_axis not in UP_AXES:
        raise ModelError(f"up_axis: expected 'y' or 'z', got {up_axis!r}")
    if crease_angle is not None:
        ok = isinstance(crease_angle, int | float | np.integer | np.floating)
        if isinstance(crease_angle, bool) or not ok or not 0.0 <= float(crease_angle) <= 180.0:
            raise ModelError(
                f"crease_angle: expected an angle in degrees in [0, 180] or None, "
                f"got {crease_angle!r}"
            )
        if not smooth_normals:
            raise ModelError(
                "crease_angle: applies to smooth normals; smooth_normals=False shades every "
                "face flat (use crease_angle=0 for flat faces with shared vertices)"
            )
        crease_angle = float(crease_angle)
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, int) or max_pixels < 1:
        raise ModelError(f"max_pixels: expected an integer >= 1, got {max_pixels!r}")
    return crease_angle


def _to_y_up(meshes: list[Mesh]) -> list[Mesh]:
    return [m.transformed(_Z_UP_TO_Y_UP) for m in meshes]


def load_model(
    spec: str | os.PathLike,
    *,
    smooth_normals: bool = True,
    up_axis: str = "y",
    crease_angle: float | None = None,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    check_memory=None,
    root: str | os.PathLike | None = None,
) -> list[Mesh]:
    """Load a model file or a built-in model as a list of :class:`~tonekit.renderer.mesh.Mesh`.

    Parameters
    ----------
    spec : str or path-like
        A file path (``.obj`` with its ``.mtl`` and textures, ``.ply``, ``.stl``,
        ``.gltf``, ``.glb``) or ``"builtin:NAME"`` with NAME one of
        :func:`builtin_names`:

        - ``sphere``: UV sphere, radius 1, centred at the origin; equirectangular
          UVs, u = 0.5 (texture centre) facing +z, v = 0 at the south pole.
        - ``torus``: ring around the y axis in the xz-plane, major radius 0.75,
          tube radius 0.25 (outer radius 1); u around the ring, v around the tube.
        - ``plane``: square [-1, 1]^2 in the xy-plane facing +z (the default
          camera looks at it head-on), 32 x 32 quads so per-vertex shading and
          attribute maps interpolate well; uv (0, 0) at (-1, -1), so a texture
          appears upright seen from +z with y up.
        - ``ant``: procedural ant, head towards +x, y up, legs along +-z, feet on
          y = -0.25, about 2.1 long (x in [-0.95, 1.14]); ellipsoid head, thorax
          and gaster, thin waist, six bent legs and two elbowed antennae made of
          sphere-swept segments, all in one mesh (see :mod:`tonekit.renderer.models._ant`).
        - ``spot`` (Keenan Crane's cow, textured), ``bunny`` (Stanford bunny,
          about 0.16 units, off-centre, as scanned), ``suzanne`` (Blender's
          monkey, with UVs): shipped files, positions exactly as stored.
        - ``bracket``: a CAD-like angle bracket (base plate, upright, a 45-degree
          gusset, a round boss with a flat top), about 2 x 1.2 x 1.2, centred, y up;
          flat faces meeting at sharp edges, normals creased at
          :data:`DEFAULT_CREASE_ANGLE` (its default crease).
    smooth_normals : bool, default True
        True: use the file's vertex normals when it has them, else compute
        angle-weighted normals on the position-merged mesh (so shading is
        continuous across UV seams), creased at :data:`DEFAULT_CREASE_ANGLE`.
        False: flat shading; every triangle gets its own three vertices carrying
        the face normal (file normals ignored).
    up_axis : {'y', 'z'}, default 'y'
        The file's up axis. ``'z'`` (CAD, STL, Blender's own axes) turns the model
        -90 degrees about x, (x, y, z) -> (x, z, -y), into tonekit's y up.
    crease_angle : float in [0, 180] or None, default None
        Degrees: edges whose two faces meet at more than this are shaded sharp
        (vertices split there), smaller angles are smoothed over. Given, it
        replaces the file's own normals (and the analytic normals of procedural
        built-ins). None: a file's normals are kept; meshes without normals use
        :data:`DEFAULT_CREASE_ANGLE` (45), except the shipped built-ins ``spot``,
        ``bunny`` and ``suzanne``, which stay fully smooth (180) as they always were.
    max_pixels : int, default :data:`DEFAULT_MAX_PIXELS` (64 Mpx)
        Refuse (``ModelError``) a texture with more pixels, checked from its
        header before it is decoded. The same default as ``tonekit.io``'s limit.
    check_memory : callable ``(nbytes, what)``, optional
        Called before a model file is parsed with the bytes loading it reads (the file
        and, for glTF, every buffer, from sizes and the JSON alone); raises to refuse
        (``tonekit.scene`` passes ``tonekit.budget``'s memory budget); not called when the
        model is kept from an earlier call (nothing is parsed).
    root : path-like or None, default None
        Confine loading to this folder (a server's workspace): the model file and every
        file it names (OBJ ``mtllib`` and ``map_Kd``, glTF buffer and image URIs, PLY
        ``TextureFile``) must resolve inside it, symlinks followed, whatever the
        reference (absolute, ``..``, a link out). A texture or material library outside
        is not read (a :class:`ModelWarning` names it; the material is drawn untextured);
        the model file or a glTF buffer outside is a :class:`ModelPathError`. None: the
        references are looked up as the Notes say, wherever they lead.

    Returns
    -------
    list of Mesh
        One per geometry node of the file's scene (OBJ: per material; glTF:
        per primitive instance), with the scene-graph transforms applied.
        Positions are never recentred or rescaled; unreferenced vertices are
        dropped. ``uvs`` have v = 0 at the bottom of the texture image for
        every format (trimesh flips glTF's top-left origin on import).
        ``texture`` is the base-colour image (OBJ ``map_Kd``, glTF
        ``baseColorTexture``) as (H, W, 4) float32 sRGB straight alpha, row 0
        at the top. ``base_color`` is OBJ ``Kd`` and ``d`` (white if unset) or
        glTF ``baseColorFactor`` converted from linear to sRGB. Vertex colours
        (PLY, glTF ``COLOR_0``, converted to sRGB) become ``colors``; face
        colours are spread to split per-face vertices.

    Raises
    ------
    ModelError
        (a :class:`tonekit.renderer.mesh.MeshError`, hence a ``ValueError``) naming the
        file: file missing; unsupported extension (the message lists the
        supported ones); unreadable or corrupt file; no triangles (empty file,
        point cloud); any vertex with NaN or infinite coordinates (the message
        gives how many: such files are rejected, not repaired); an OBJ face
        index 0 (OBJ counts from 1); a texture over ``max_pixels``; an optional
        Python package the file needs is missing (named, with the pip command);
        a bad ``up_axis`` or ``crease_angle``; unknown built-in (with the closest
        name). :class:`ModelPathError`, a subclass: a file the geometry needs is
        outside ``root``.

    Warns
    -----
    ModelWarning
        A texture or MTL file that is referenced but missing, unreadable or outside
        ``root``: the path is in the message and the material is drawn untextured with
        its base colour (white unless the material sets one). Also: a texture on a
        mesh without UVs (ignored), non-triangle geometry skipped.
        :func:`collect_warnings` hands a thread its own (a server's answer).

    Notes
    -----
    Models are loaded once per process and file version: a second call with the
    same spec and options returns the kept model, unless the file, or a file it
    reads (MTL, texture, glTF buffer), changed size or modification time since (see
    :func:`cache_info`, :func:`clear_cache`). The arrays of every returned mesh are
    read-only (they may be shared with other callers); each call returns new Mesh
    objects, so reassigning a field of one changes nothing else. Copy an array to
    edit it. A load that warned is not kept.

    Polygons (quads, n-gons) are triangulated by trimesh. File paths and
    texture names may contain spaces; textures are looked up relative to the
    MTL file, then the model file, then by base name.

    Examples
    --------
    >>> from tonekit.renderer.models import load_model
    >>> [mesh] = load_model("builtin:sphere")
    >>> mesh.uvs.shape[1], round(float(abs(mesh.positions).max()), 3)
    (2, 1.0)
    """
    crease_angle = _check_options(up_axis, crease_angle, smooth_normals, max_pixels)
    root = None if root is None else Path(root).resolve()
    # The confinement is part of the key: the same file read unconfined may hold more.
    options = (smooth_normals, up_axis, crease_angle, max_pixels, root)
    if isinstance(spec, str) and spec.startswith(PREFIX):
        name = builtin_name(spec)

        def load(_dependencies):
            meshes = load_builtin(
                name, smooth_normals=smooth_normals, crease_angle=crease_angle,
                max_pixels=max_pixels,
            )  # fmt: skip
            return _to_y_up(meshes) if up_axis == "z" else meshes

        return cached((PREFIX + name, *options), load, None)
    if not isinstance(spec, str | os.PathLike):
        raise TypeError(f"load_model: spec must be a path or 'builtin:NAME', got {spec!r}")
    path = Path(spec)

    def load(dependencies):
        meshes = importlib.import_module(_FILE_LOADER).load_file(
            path,
            smooth_normals=smooth_normals,
            crease_angle=crease_angle,
            max_pixels=max_pixels,
            check_memory=check_memory,
            dependencies=dependencies,
            root=root,
        )
        return _to_y_up(meshes) if up_axis == "z" else meshes

    return cached((cache_key_path(path), *options), load, path)


def smoothed_normals(mesh: Mesh, *, iterations: int = 10) -> np.ndarray:
    """Normals of a Laplacian-smoothed copy of ``mesh`` (X-Toon "smooth" shape abstraction).

    Positions are merged first (so UV-seam splits do not tear the mesh), then
    ``iterations`` steps of umbrella smoothing ``p += 0.5 * (mean(neighbours) - p)``
    move every vertex towards the mean of its neighbours; the normals of that
    smoothed surface are scattered back to ``mesh``'s vertices. The mesh itself
    is not changed. Disconnected parts are smoothed separately.

    Parameters
    ----------
    mesh : Mesh
    iterations : int, default 10
        0 gives the ordinary smooth vertex normals; more gives blobbier shading.

    Returns
    -------
    (N, 3) float32 unit normals aligned with ``mesh.positions``.

    Examples
    --------
    >>> from tonekit.renderer.models import load_model, smoothed_normals
    >>> [ant] = load_model("builtin:ant")
    >>> smoothed_normals(ant, iterations=20).shape == ant.normals.shape
    True
    """
    if not isinstance(mesh, Mesh):
        raise TypeError(
            f"smoothed_normals: mesh must be a tonekit.renderer.mesh.Mesh, got {type(mesh)}"
        )
    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer):
        raise ValueError(f"smoothed_normals: iterations must be an int >= 0, got {iterations!r}")
    if iterations < 0:
        raise ValueError(f"smoothed_normals: iterations must be an int >= 0, got {iterations}")
    n = smoothed_vertex_normals(
        mesh.positions, mesh.indices.astype(np.int64), iterations=int(iterations)
    )
    return n.astype(np.float32)
