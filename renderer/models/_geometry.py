"""One geometry's plain arrays to a :class:`tonekit.renderer.mesh.Mesh`: the loaders' common half.

A file loader (trimesh, :mod:`._loader`) and the shipped built-ins (binary ``.npz``,
:mod:`._builtins`) both read a model into a :class:`Geometry`, the arrays exactly as the
file stores them; :func:`build_mesh` then checks them and applies the scene transform,
the face colours, the normal rules (file normals, crease angle, flat shading). So a
shipped model read from its ``.npz`` gives the same Mesh, bit for bit, as its original
file read through trimesh. No trimesh here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..mesh import Mesh
from ._errors import ModelError
from ._normals import creased_normals, flat_split


@dataclass
class Geometry:
    """One geometry's arrays as read from a file (before any of the loader's rules).

    ``positions`` (N, 3) float64, ``faces`` (M, 3) int64 into them; per vertex ``uvs``
    (N, 2), ``colors`` (N, 4) RGBA in [0, 1] (sRGB) and the file's ``normals`` (N, 3),
    each or None; ``face_colors`` (M, 4) or None; ``texture`` (H, W, 4) float32 or None;
    ``base_color`` RGBA (4,) float64; ``material`` the file's material name ("" if none).
    """

    positions: np.ndarray
    faces: np.ndarray
    uvs: np.ndarray | None = None
    colors: np.ndarray | None = None
    face_colors: np.ndarray | None = None
    normals: np.ndarray | None = None
    texture: np.ndarray | None = None
    base_color: np.ndarray = field(default_factory=lambda: np.ones(4))
    material: str = ""


def unit_normals(n: np.ndarray | None, count: int) -> np.ndarray | None:
    """A file's vertex normals normalised, or None when unusable (wrong shape, NaN, zero)."""
    if n is None:
        return None
    n = np.asarray(n, dtype=np.float64)
    if n.shape != (count, 3) or not np.isfinite(n).all():
        return None
    length = np.linalg.norm(n, axis=1)
    if (length < 1e-6).any():
        return None
    return n / length[:, None]


def check_arrays(positions: np.ndarray, faces: np.ndarray, *, label: str, path: Path) -> bool:
    """Raise :class:`ModelError` for malformed or non-finite vertices; False when empty."""
    if len(faces) == 0 or len(positions) == 0:
        return False
    if positions.ndim != 2 or positions.shape[1] != 3:
        shape = "x".join(map(str, positions.shape))
        raise ModelError(
            f"'{path}': '{label}' has vertices that are not 3D points (array of {shape}): "
            "a vertex line with fewer than 3 coordinates?"
        )
    if faces.min() < 0 or faces.max() >= len(positions):
        raise ModelError(
            f"'{path}': '{label}' has face indices outside its {len(positions)} vertices"
        )
    bad = ~np.isfinite(positions).all(axis=1)
    if bad.any():
        raise ModelError(
            f"'{path}': {int(bad.sum())} of {len(positions)} vertices of '{label}' "
            "have NaN or infinite coordinates"
        )
    return True


def _compact(faces: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Drop unreferenced vertices: (kept vertex indices, remapped faces)."""
    used = np.zeros(n, dtype=bool)
    used[faces.reshape(-1)] = True
    keep = np.flatnonzero(used)
    remap = np.full(n, -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    return keep, remap[faces]


def build_mesh(
    geometry: Geometry,
    transform: np.ndarray | None = None,
    *,
    label: str,
    smooth_normals: bool,
    file_normals: bool,
    crease_angle: float | None,
    default_crease: float,
) -> Mesh:
    """The Mesh of a checked ``geometry`` (see :func:`check_arrays`) under ``transform``.

    ``file_normals``: use the geometry's own normals when smooth normals are asked for
    and no ``crease_angle`` replaces them; otherwise normals are computed, creased at
    ``crease_angle`` (or ``default_crease`` when None), or flat.
    """
    positions = np.asarray(geometry.positions, dtype=np.float64)
    faces = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
    use_file = smooth_normals and file_normals and crease_angle is None
    normals = unit_normals(geometry.normals, len(positions)) if use_file else None

    if transform is not None:
        # Scene-graph transform; normals by the inverse transpose; a mirroring
        # transform flips the winding, so faces are reversed to stay front-facing.
        linear = transform[:3, :3]
        positions = positions @ linear.T + transform[:3, 3]
        det = np.linalg.det(linear)
        if abs(det) < 1e-12:
            normals = None  # a degenerate (flattening) transform: recompute from the result
        if normals is not None:
            normals = normals @ np.linalg.inv(linear)
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        if det < 0:
            faces = faces[:, ::-1]

    keep, faces = _compact(faces, len(positions))
    positions = positions[keep]
    uvs = None if geometry.uvs is None else geometry.uvs[keep]
    colors = None if geometry.colors is None else geometry.colors[keep]
    normals = None if normals is None else normals[keep]

    face_colors = geometry.face_colors
    if face_colors is not None and len(face_colors) == len(faces):
        # One colour per face: give each face its own corners, the colour on all three.
        corners = faces.reshape(-1)
        positions = positions[corners]
        uvs = None if uvs is None else uvs[corners]
        normals = None if normals is None else normals[corners]
        colors = np.repeat(face_colors, 3, axis=0)
        faces = np.arange(len(corners), dtype=np.int64).reshape(-1, 3)

    if not smooth_normals:
        positions, normals, faces, (uvs, colors) = flat_split(positions, faces, uvs, colors)
    elif normals is None:
        angle = default_crease if crease_angle is None else crease_angle
        positions, normals, faces, (uvs, colors) = creased_normals(
            positions, faces, angle, uvs, colors
        )

    return Mesh(
        positions=positions,
        normals=normals,
        indices=faces,
        uvs=uvs,
        colors=colors,
        texture=geometry.texture,
        base_color=tuple(float(c) for c in geometry.base_color),
        name=label,
        material=geometry.material,
    )
