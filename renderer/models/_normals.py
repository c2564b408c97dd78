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

#: Crease angle (degrees) for meshes loaded without normals: edges whose faces meet at
#: more than this are shaded sharp. 45 splits the 90 degree edges of CAD parts and the
#: rims of flat caps, and keeps any curved surface tessellated with 8 or more segments
#: per turn (at most 45 degrees between neighbours) smooth. Blender's 30 would facet
#: coarser cylinders and more of a scan's noise (the Stanford bunny has 1242 edges over
#: 30 degrees, 549 over 45).
DEFAULT_CREASE_ANGLE = 45.0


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


def _components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected-component labels of ``n`` nodes joined by the edges ``a[i] - b[i]``.

    Union-find in NumPy: every root hooks onto the smallest root it touches, then
    paths are compressed; a few rounds suffice. Each label is the smallest node id
    of its component.
    """
    parent = np.arange(n)
    while True:
        pa, pb = parent[a], parent[b]
        differ = pa != pb
        if not differ.any():
            return parent
        lo, hi = np.minimum(pa, pb)[differ], np.maximum(pa, pb)[differ]
        np.minimum.at(parent, hi, lo)
        while True:
            grand = parent[parent]
            if np.array_equal(grand, parent):
                break
            parent = grand


def creased_normals(
    positions: np.ndarray, faces: np.ndarray, crease_deg: float, *attributes: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray | None]]:
    """Smooth normals that stay sharp where two faces meet at more than ``crease_deg``.

    The corners around a (position-merged) vertex are grouped into *fans*: two
    faces sharing an edge are in the same fan when the angle between their normals
    is at most ``crease_deg`` (a tolerance of 1e-6 in the cosine keeps an exact
    45 degree edge smooth at 45). Each fan gets the angle-weighted mean of its face
    normals, so a flat face of a CAD part has one normal everywhere and a curved
    surface stays smooth. Vertices are split where fans differ; UV seams and the
    per-vertex ``attributes`` (uvs, colours; ``None`` passes through) are kept.
    Zero-area faces join their neighbours' fans. ``crease_deg`` >= 180 gives
    :func:`vertex_normals`, 0 makes every non-coplanar edge sharp.

    Returns ``(positions, normals, faces, attributes)`` like :func:`flat_split`.

    Examples
    --------
    >>> import numpy as np
    >>> # Two triangles folded at 90 degrees along the x axis: a crease of 45 splits them.
    >>> p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    >>> f = np.array([[0, 1, 2], [0, 3, 1]])
    >>> pos, n, faces, _ = creased_normals(p, f, 45.0)
    >>> len(pos), n[faces[0]].tolist(), n[faces[1]].tolist()[0]
    (6, [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]], [0.0, 1.0, 0.0])
    """
    faces = np.asarray(faces, dtype=np.int64)
    positions = np.asarray(positions)
    if crease_deg >= 180.0:
        return positions, vertex_normals(positions, faces), faces, list(attributes)
    unique, inverse = merge_positions(positions)
    mf = inverse[faces]  # faces over merged positions
    fn = face_normals(unique, mf)
    nf = len(faces)
    # Angle weight of each corner (same weighting as vertex_normals).
    corners = unique[mf]
    weight = np.empty((nf, 3))
    for k in range(3):
        e1 = corners[:, (k + 1) % 3] - corners[:, k]
        e2 = corners[:, (k + 2) % 3] - corners[:, k]
        weight[:, k] = np.arctan2(
            np.linalg.norm(np.cross(e1, e2), axis=1), np.einsum("ij,ij->i", e1, e2)
        )
    # Every face edge k runs from corner k to corner k+1; pair the face edges that join
    # the same two merged vertices (consecutive ones after sorting, for non-manifold edges).
    face_of = np.repeat(np.arange(nf), 3)
    k0 = np.tile(np.arange(3), nf)
    k1 = (k0 + 1) % 3
    u, v = mf[face_of, k0], mf[face_of, k1]
    lo, hi = np.minimum(u, v), np.maximum(u, v)
    order = np.lexsort((hi, lo))
    same = (lo[order][1:] == lo[order][:-1]) & (hi[order][1:] == hi[order][:-1])
    e1, e2 = order[:-1][same], order[1:][same]
    f1, f2 = face_of[e1], face_of[e2]
    cos_limit = np.cos(np.radians(min(max(float(crease_deg), 0.0), 180.0))) - 1e-6
    degenerate = ~fn.any(axis=1)
    smooth = (np.einsum("ij,ij->i", fn[f1], fn[f2]) >= cos_limit) | degenerate[f1] | degenerate[f2]
    e1, e2 = e1[smooth], e2[smooth]
    # Join the corners of the two faces at each shared vertex: the face edge's start
    # corner joins whichever corner of the other edge holds the same merged vertex.
    c1_start, c1_end = 3 * face_of[e1] + k0[e1], 3 * face_of[e1] + k1[e1]
    c2_start, c2_end = 3 * face_of[e2] + k0[e2], 3 * face_of[e2] + k1[e2]
    same_dir = u[e1] == u[e2]
    a = np.concatenate([c1_start, c1_end])
    b = np.concatenate([np.where(same_dir, c2_start, c2_end), np.where(same_dir, c2_end, c2_start)])
    fan = _components(3 * nf, a, b)
    # Fan normals: angle-weighted sums of the face normals of their corners.
    contrib = np.repeat(fn, 3, axis=0) * weight.reshape(-1, 1)
    sums = np.zeros((3 * nf, 3))
    for c in range(3):
        sums[:, c] = np.bincount(fan, weights=contrib[:, c], minlength=3 * nf)
    fan_normal = _normalise_rows(sums)
    # A vertex whose corners all lie in one fan stays as it is (same index, so a mesh
    # without creases comes back in its own order); one touching k fans gets k - 1
    # copies appended. UV seams stay split, as the input's vertices are kept apart.
    source = faces.reshape(-1)
    pairs, corner_pair = np.unique(source * (3 * nf) + fan, return_inverse=True)
    pair_vertex, pair_fan = pairs // (3 * nf), pairs % (3 * nf)
    first = np.ones(len(pairs), dtype=bool)
    first[1:] = pair_vertex[1:] != pair_vertex[:-1]
    index = np.empty(len(pairs), dtype=np.int64)
    index[first] = pair_vertex[first]
    index[~first] = len(positions) + np.arange(int((~first).sum()))
    keep = np.concatenate([np.arange(len(positions)), pair_vertex[~first]])
    normals = np.empty((len(keep), 3))
    normals[index] = fan_normal[pair_fan]
    used = np.zeros(len(positions), dtype=bool)
    used[source] = True
    normals[: len(positions)][~used] = FALLBACK_NORMAL  # vertices no face uses
    split = [None if att is None else np.asarray(att)[keep] for att in attributes]
    return positions[keep], normals, index[corner_pair].reshape(-1, 3), split
