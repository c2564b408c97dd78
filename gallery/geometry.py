"""Per-pixel geometry of a rendered frame, recomputed in NumPy for the signatures.

Two sources, on purpose:

- from the AOVs (:func:`world_positions` from the depth AOV, :func:`world_normals`
  from the normal AOV);
- from the model itself (:func:`mesh_normals`): the smooth normal of the mesh at each
  pixel's surface point, interpolated from the vertex normals of the triangle the
  point lies on, without the shader. Checks of a shader formula use this one, so
  that the value they compare with is not written by the shader under test.

This module imports neither the gallery's rendering nor its scenes: the signatures
use it, and the renders are built elsewhere.
"""

from __future__ import annotations

import numpy as np

#: Candidate triangles per pixel in :func:`mesh_normals` (nearest centroids).
_CANDIDATES = 16


def view_rotation(camera) -> np.ndarray:
    """(3, 3) world -> view rotation (rows: right, up, -forward)."""
    return np.asarray(camera.view_matrix())[:3, :3]


def world_positions(frame, camera) -> np.ndarray:
    """(H, W, 3) world position of the nearest surface per pixel, from the depth AOV."""
    depth = frame.aovs["depth"]
    h, w = depth.shape
    rays = camera.ray_directions((w, h))
    f = np.asarray(camera.forward)
    t = depth / np.clip(rays @ f, 1e-6, None)  # depth is along the view axis
    return np.asarray(camera.eye)[None, None, :] + rays * t[..., None]


def world_normals(frame, camera) -> np.ndarray:
    """(H, W, 3) world-space unit normal from the view-space normal AOV."""
    n = frame.aovs["normal"] @ view_rotation(camera)  # R^T n for each pixel
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    return n / np.clip(norm, 1e-9, None)


def angle_of_view(normals: np.ndarray, camera) -> np.ndarray:
    """X^2-Toon Eq. 1 per pixel, degrees: a = acos(clamp(-f . n, -1, 1)).

    ``normals`` are (H, W, 3) world-space unit normals; f is the camera's look-at
    vector (one for the frame, not the per-point view vector).
    """
    f = np.asarray(camera.forward)
    return np.degrees(np.arccos(np.clip(-(normals @ f), -1.0, 1.0)))


def _triangles(model) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3, 3) corner positions and (T, 3, 3) corner normals of every mesh of ``model``."""
    pos, nrm = [], []
    for mesh in model:
        idx = np.asarray(mesh.indices, np.int64)
        pos.append(np.asarray(mesh.positions, np.float64)[idx])
        nrm.append(np.asarray(mesh.normals, np.float64)[idx])
    return np.concatenate(pos), np.concatenate(nrm)


def _segment_distance(p, a, b) -> np.ndarray:
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, -1) / np.clip(np.sum(ab * ab, -1), 1e-30, None), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def _barycentric(p, tri) -> tuple[np.ndarray, np.ndarray]:
    """Barycentric coordinates (..., 3) of p projected on each triangle's plane, and the
    signed distance to that plane."""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    e0, e1, ep = b - a, c - a, p - a
    d00, d01, d11 = (e0 * e0).sum(-1), (e0 * e1).sum(-1), (e1 * e1).sum(-1)
    d20, d21 = (ep * e0).sum(-1), (ep * e1).sum(-1)
    den = np.clip(d00 * d11 - d01 * d01, 1e-30, None)
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    normal = np.cross(e0, e1)
    normal /= np.clip(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-30, None)
    return np.stack([1.0 - v - w, v, w], axis=-1), (ep * normal).sum(-1)


def mesh_normals(frame, camera, model, *, mask=None) -> tuple[np.ndarray, np.ndarray]:
    """The mesh's own smooth normal at each pixel's surface point, world space.

    The point is the depth AOV's (:func:`world_positions`); its triangle is the
    nearest of the mesh's triangles (exact point-triangle distance over the
    triangles with the nearest centroids), and the normal is that triangle's vertex
    normals interpolated at the point's barycentric coordinates, then normalised:
    what the rasteriser's perspective-correct interpolation gives, recomputed
    without the shader and its normal AOV.

    Returns ``(normals, residual)``: (H, W, 3) unit normals (0 outside ``mask``) and
    (H, W) the distance of each point from the mesh (0 outside ``mask``), in world
    units: a check that the depth AOV and the camera place the pixels on the model.
    """
    from scipy.spatial import cKDTree

    depth = frame.aovs["depth"]
    m = (frame.aovs["coverage"] > 0.5) if mask is None else np.asarray(mask, bool)
    normals = np.zeros((*depth.shape, 3), np.float64)
    residual = np.zeros(depth.shape, np.float64)
    if not m.any():
        return normals, residual
    tri, tri_n = _triangles(model)
    p = world_positions(frame, camera)[m]  # (P, 3)
    k = min(_CANDIDATES, len(tri))
    _, cand = cKDTree(tri.mean(axis=1)).query(p, k=k)
    cand = cand.reshape(len(p), k)
    ct = tri[cand]  # (P, k, 3, 3)
    pk = p[:, None, :]
    bary, plane = _barycentric(pk, ct)
    inside = (bary >= 0.0).all(axis=-1)
    edges = np.minimum.reduce(
        [_segment_distance(pk, ct[..., i, :], ct[..., (i + 1) % 3, :]) for i in range(3)]
    )
    dist = np.where(inside, np.abs(plane), edges)
    best = np.argmin(dist, axis=1)
    rows = np.arange(len(p))
    b = np.clip(bary[rows, best], 0.0, None)  # the nearest point is (almost) always inside
    b /= np.clip(b.sum(axis=-1, keepdims=True), 1e-12, None)
    n = np.einsum("pi,pij->pj", b, tri_n[cand[rows, best]])
    normals[m] = n / np.clip(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12, None)
    residual[m] = dist[rows, best]
    return normals, residual


def light_vectors(light, positions: np.ndarray) -> np.ndarray:
    """(H, W, 3) unit vectors from each surface point toward ``light`` (a renderer.Light)."""
    if light.kind == "directional":
        return np.broadcast_to(np.asarray(light.vector, np.float64), positions.shape)
    v = np.asarray(light.vector)[None, None, :] - positions
    return v / np.clip(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9, None)
