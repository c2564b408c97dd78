"""Vertex normals, flat splitting and Laplacian-smoothed normals (pure NumPy).

Loaders split vertices wherever a UV (or colour) seam runs, so two vertices can
share a position but not an index. Normals are therefore always computed on
the *position-merged* mesh and scattered back to the split vertices: shading
stays smooth across UV seams (no seam lines on Spot).
"""

from __future__ import annotations

import numpy as np

#: Normal given to a vertex that touches only zero-area triangles (no direction to average).
FALLBACK_NORMAL = np.array([0.0, 1.0, 0.0])


def merge_positions(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique positions and, for every vertex, the index of its unique position.

    Exact equality: a loader's seam split copies positions bit for bit.
    """
    # + 0.0 turns -0.0 into 0.0 so the two zeros merge.
    p = np.asarray(positions, dtype=np.float64) + 0.0
    unique, inverse = np.unique(p, axis=0, return_inverse=True)
    return unique, inverse.reshape(-1)


def face_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit face normals (counter-clockwise winding = front); zero for degenerate triangles."""
    p = np.asarray(positions, dtype=np.float64)
    v0, v1, v2 = p[faces[:, 0]], p[faces[:, 1]], p[faces[:, 2]]
    n = np.cross(v1 - v0, v2 - v0)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def _normalise_rows(n: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(n, axis=1, keepdims=True)
    out = np.divide(n, length, out=np.zeros_like(n), where=length > 1e-30)
    out[length[:, 0] <= 1e-30] = FALLBACK_NORMAL
    return out


def _angle_weighted(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Angle-weighted vertex normals of an indexed mesh (robust to uneven tessellation)."""
    p = np.asarray(positions, dtype=np.float64)
    fn = face_normals(p, faces)
    corners = p[faces]  # (F, 3, 3)
    normals = np.zeros((len(p), 3))
    for k in range(3):
        e1 = corners[:, (k + 1) % 3] - corners[:, k]
        e2 = corners[:, (k + 2) % 3] - corners[:, k]
        # atan2(|e1 x e2|, e1 . e2) is accurate for tiny and near-flat angles alike.
        angle = np.arctan2(np.linalg.norm(np.cross(e1, e2), axis=1), np.einsum("ij,ij->i", e1, e2))
        w = fn * angle[:, None]
        for c in range(3):
            normals[:, c] += np.bincount(faces[:, k], weights=w[:, c], minlength=len(p))
    return _normalise_rows(normals)


def vertex_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Smooth unit vertex normals, continuous across vertices that share a position.

    Parameters
    ----------
    positions : (N, 3) array
    faces : (M, 3) integer array

    Returns
    -------
    (N, 3) float64 unit normals. A vertex touching only degenerate triangles
    gets :data:`FALLBACK_NORMAL` (+y).
    """
    faces = np.asarray(faces, dtype=np.int64)
    unique, inverse = merge_positions(positions)
    return _angle_weighted(unique, inverse[faces])[inverse]


def flat_split(
    positions: np.ndarray, faces: np.ndarray, *attributes: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray | None]]:
    """Give every triangle its own three vertices with the face normal (faceted shading).

    Returns ``(positions, normals, faces, attributes)`` with the per-vertex
    ``attributes`` (uvs, colours; ``None`` passes through) copied to the corners.
    """
    faces = np.asarray(faces, dtype=np.int64)
    fn = face_normals(positions, faces)
    fn[np.linalg.norm(fn, axis=1) == 0] = FALLBACK_NORMAL
    corners = faces.reshape(-1)
    new_faces = np.arange(len(corners), dtype=np.int64).reshape(-1, 3)
    split = [None if a is None else np.asarray(a)[corners] for a in attributes]
    return np.asarray(positions)[corners], np.repeat(fn, 3, axis=0), new_faces, split


def laplacian_smooth(
    positions: np.ndarray, faces: np.ndarray, *, iterations: int, weight: float = 0.5
) -> np.ndarray:
    """Umbrella-operator Laplacian smoothing: ``p += weight * (mean(neighbours) - p)``.

    ``positions`` must already be merged (one row per distinct position).
    Vertices without neighbours stay where they are.
    """
    p = np.array(positions, dtype=np.float64)
    n = len(p)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    # Each undirected edge once, so an edge shared by two triangles is not counted twice.
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    edges = edges[edges[:, 0] != edges[:, 1]]
    src = np.concatenate([edges[:, 0], edges[:, 1]])
    dst = np.concatenate([edges[:, 1], edges[:, 0]])
    degree = np.bincount(src, minlength=n).astype(np.float64)
    has = degree > 0
    for _ in range(iterations):
        total = np.stack([np.bincount(src, weights=p[dst, c], minlength=n) for c in range(3)], 1)
        mean = np.divide(total, degree[:, None], out=p.copy(), where=has[:, None])
        p += weight * (mean - p)
    return p


def smoothed_vertex_normals(
    positions: np.ndarray, faces: np.ndarray, *, iterations: int
) -> np.ndarray:
    """Vertex normals of a Laplacian-smoothed copy of the (position-merged) mesh."""
    faces = np.asarray(faces, dtype=np.int64)
    unique, inverse = merge_positions(positions)
    merged_faces = inverse[faces]
    smooth = laplacian_smooth(unique, merged_faces, iterations=iterations)
    return _angle_weighted(smooth, merged_faces)[inverse]
