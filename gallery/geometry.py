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
from scipy.spatial import cKDTree

#: Sample points per pixel whose triangles are candidates in :func:`mesh_normals` (first pass).
_CANDIDATES = 8
#: Most subdivisions of a triangle's edge when spreading candidate points over it.
_MAX_SUBDIVISION = 16
#: Barycentric slack for "the point's projection is inside the triangle".
_INSIDE_TOLERANCE = 1e-9
#: Meshes indexed by :func:`mesh_normals` (a gallery run uses a handful of models).
_INDEX_CACHE: dict[int, tuple[object, _MeshIndex]] = {}
_INDEX_CACHE_SIZE = 4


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


class _MeshIndex:
    """A model's triangles, prepared for nearest-triangle queries (built once per model):
    a k-d tree of points spread over every triangle, each point knowing its triangle."""

    def __init__(self, model):
        pos, nrm = [], []
        for mesh in model:
            idx = np.asarray(mesh.indices, np.int64)
            pos.append(np.asarray(mesh.positions, np.float64)[idx])
            nrm.append(np.asarray(mesh.normals, np.float64)[idx])
        tri = np.concatenate(pos)  # (T, 3 corners, xyz)
        self.corner_normals = np.concatenate(nrm)
        self.a = tri[:, 0]
        self.e0 = tri[:, 1] - tri[:, 0]
        self.e1 = tri[:, 2] - tri[:, 0]
        self.d00 = (self.e0 * self.e0).sum(-1)
        self.d01 = (self.e0 * self.e1).sum(-1)
        self.d11 = (self.e1 * self.e1).sum(-1)
        self.den = np.clip(self.d00 * self.d11 - self.d01 * self.d01, 1e-30, None)
        n = np.cross(self.e0, self.e1)
        self.unit_normal = n / np.clip(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30, None)
        self.corners = tri
        # Candidates come from points spread over every triangle (not only its centroid), so
        # that a long thin triangle (a capsule's side) is found from anywhere along it.
        edge = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=-1).max(axis=1)
        spacing = max(float(np.median(edge)), 1e-12)
        subdiv = np.clip(np.ceil(edge / spacing), 1, _MAX_SUBDIVISION).astype(np.int64)
        points, owner = [], []
        for n in np.unique(subdiv):
            ids = np.nonzero(subdiv == n)[0]
            w = _cell_centres(int(n))  # (S, 3) barycentric, none on an edge
            points.append(np.einsum("sc,tcx->tsx", w, tri[ids]).reshape(-1, 3))
            owner.append(np.repeat(ids, len(w)))
        self.owner = np.concatenate(owner)
        # "on the surface": the depth AOV's rounding, far below a triangle's size
        self.tolerance = 1e-5 * float(np.linalg.norm(tri.max(axis=(0, 1)) - tri.min(axis=(0, 1))))
        self.tree = cKDTree(np.concatenate(points))

    def barycentric(self, p: np.ndarray, t: np.ndarray):
        """Barycentric coordinates (..., 3) of points ``p`` projected on triangles ``t`` and
        their signed distance to the triangles' planes."""
        ep = p - self.a[t]
        e0, e1 = self.e0[t], self.e1[t]
        d20, d21 = (ep * e0).sum(-1), (ep * e1).sum(-1)
        v = (self.d11[t] * d20 - self.d01[t] * d21) / self.den[t]
        w = (self.d00[t] * d21 - self.d01[t] * d20) / self.den[t]
        return np.stack([1.0 - v - w, v, w], axis=-1), (ep * self.unit_normal[t]).sum(-1)

    def distance(self, p: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Exact distance from points ``p`` to triangles ``t`` (any shapes that broadcast)."""
        bary, plane = self.barycentric(p, t)
        c = self.corners[t]
        edges = np.minimum.reduce(
            [_segment_distance(p, c[..., i, :], c[..., (i + 1) % 3, :]) for i in range(3)]
        )
        return np.where((bary >= 0.0).all(axis=-1), np.abs(plane), edges)

    def _candidates(self, p: np.ndarray, k: int):
        """Best of the triangles owning the ``k`` sample points nearest to each point:
        (triangle, barycentric, distance)."""
        k = min(k, len(self.owner))
        _, near = self.tree.query(p, k=k)
        cand = self.owner[near.reshape(len(p), k)]
        return self._best(p, cand)

    def _best(self, p: np.ndarray, cand: np.ndarray):
        pk = p[:, None, :]
        bary, plane = self.barycentric(pk, cand)
        # a candidate that holds the point's projection is as far as its plane
        score = np.where(bary.min(axis=-1) >= -_INSIDE_TOLERANCE, np.abs(plane), np.inf)
        best = np.argmin(score, axis=1)
        rows = np.arange(len(p))
        dist = score[rows, best]
        # none does within rounding (a point on an edge, or only a far face behind it):
        # the exact point-triangle distances decide
        out = ~(dist <= self.tolerance)
        if out.any():
            d = self.distance(pk[out], cand[out])
            best[out] = np.argmin(d, axis=1)
            dist[out] = d[np.arange(len(d)), best[out]]
            bary[out] = self.barycentric(pk[out], cand[out])[0]
        return cand[rows, best], bary[rows, best], dist

    def nearest(self, p: np.ndarray):
        """The nearest triangle of each point (P, 3): (triangle, barycentric, distance).

        A few nearest sample points give the candidates; a point still off its best
        candidate (farther than rounding, a miss of a long triangle's side) is searched
        again among many more, and as a last resort among every triangle.
        """
        tri, bary, dist = self._candidates(p, _CANDIDATES)
        for k in (_CANDIDATES * 8, None):
            miss = dist > self.tolerance
            if not miss.any():
                break
            if k is None:
                cand = np.broadcast_to(np.arange(len(self.a)), (int(miss.sum()), len(self.a)))
                t, b, d = self._best(p[miss], cand)
            else:
                t, b, d = self._candidates(p[miss], k)
            better = d < dist[miss]
            idx = np.nonzero(miss)[0][better]
            tri[idx], bary[idx], dist[idx] = t[better], b[better], d[better]
        return tri, bary, dist


def _cell_centres(n: int) -> np.ndarray:
    """Barycentric centres of the n*n cells of a triangle cut ``n`` times along each edge.

    Inside the triangle, never on an edge or corner, so neighbouring triangles never
    share a sample point (shared corners would crowd out the triangle that holds a point).
    """
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    up = i + j <= n - 1
    down = i + j <= n - 2
    u = np.concatenate([i[up] + 1 / 3, i[down] + 2 / 3]) / n
    v = np.concatenate([j[up] + 1 / 3, j[down] + 2 / 3]) / n
    return np.stack([1.0 - u - v, u, v], axis=-1)


def _index(model) -> _MeshIndex:
    key = id(model)
    hit = _INDEX_CACHE.get(key)
    if hit is not None and hit[0] is model:
        return hit[1]
    if len(_INDEX_CACHE) >= _INDEX_CACHE_SIZE:
        _INDEX_CACHE.pop(next(iter(_INDEX_CACHE)))
    index = _MeshIndex(model)
    _INDEX_CACHE[key] = (model, index)  # the model is kept, so its id is not reused
    return index


def _segment_distance(p, a, b) -> np.ndarray:
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, -1) / np.clip(np.sum(ab * ab, -1), 1e-30, None), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def mesh_normals(frame, camera, model, *, mask=None) -> tuple[np.ndarray, np.ndarray]:
    """The mesh's own smooth normal at each pixel's surface point, world space.

    The point is the depth AOV's (:func:`world_positions`); its triangle is the
    mesh's nearest (``_MeshIndex.nearest``: candidates from a k-d tree of points
    spread over the triangles, the one whose plane is closest among those holding
    the point's projection, else the smallest exact point-triangle distance), and
    the normal is that triangle's vertex normals interpolated at the point's
    barycentric coordinates, then normalised: what the rasteriser's
    perspective-correct interpolation gives, recomputed without the shader and its
    normal AOV.

    Returns ``(normals, residual)``: (H, W, 3) unit normals (0 outside ``mask``) and
    (H, W) the distance of each point from the mesh (0 outside ``mask``), in world
    units: a check that the depth AOV and the camera place the pixels on the model.
    """
    depth = frame.aovs["depth"]
    m = (frame.aovs["coverage"] > 0.5) if mask is None else np.asarray(mask, bool)
    normals = np.zeros((*depth.shape, 3), np.float64)
    residual = np.zeros(depth.shape, np.float64)
    if not m.any():
        return normals, residual
    index = _index(model)
    p = world_positions(frame, camera)[m]  # (P, 3)
    tri, bary, dist = index.nearest(p)
    b = np.clip(bary, 0.0, None)  # the nearest point is (almost) always inside
    b /= np.clip(b.sum(axis=-1, keepdims=True), 1e-12, None)
    n = np.einsum("pi,pij->pj", b, index.corner_normals[tri])
    normals[m] = n / np.clip(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12, None)
    residual[m] = dist
    return normals, residual


def light_vectors(light, positions: np.ndarray) -> np.ndarray:
    """(H, W, 3) unit vectors from each surface point toward ``light`` (a
    :class:`tonekit.renderer.Light`)."""
    if light.kind == "directional":
        return np.broadcast_to(np.asarray(light.vector, np.float64), positions.shape)
    v = np.asarray(light.vector)[None, None, :] - positions
    return v / np.clip(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9, None)


def occluded_toward(points: np.ndarray, direction, meshes, *, eps: float) -> np.ndarray:
    """Whether the ray from each point toward a directional light (``direction``, toward
    the light) meets a triangle of ``meshes`` more than ``eps`` along it: the exact cast
    shadow of the triangles, without a shadow map.

    Seen along the light, a ray is a point and a triangle a 2D triangle: the ray is
    blocked where its point lies inside a triangle whose plane there is nearer the light.
    Triangles are bucketed on a grid of that 2D view, so each point tests only the
    triangles of its cell. ``points`` is (P, 3); returns (P,) bool.

    >>> from tonekit.renderer import Mesh
    >>> roof = Mesh(
    ...     positions=[[-1, 1, -1], [1, 1, -1], [0, 1, 1]], normals=[[0, 1, 0]] * 3,
    ...     indices=[[0, 1, 2]],
    ... )
    >>> occluded_toward(np.array([[0.0, 0, 0], [3.0, 0, 0]]), (0, 1, 0), [roof], eps=1e-3)
    array([ True, False])
    """
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    out = np.zeros(len(pts), bool)
    tris = [np.asarray(m.positions, np.float64)[np.asarray(m.indices)] for m in meshes]
    tris = np.concatenate(tris) if tris else np.zeros((0, 3, 3))
    if not len(pts) or not len(tris):
        return out
    toward = np.asarray(direction, np.float64)
    toward = toward / np.linalg.norm(toward)
    helper = (1.0, 0.0, 0.0) if abs(toward[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = np.cross(toward, helper)
    u /= np.linalg.norm(u)
    v = np.cross(toward, u)
    t2 = np.stack([tris @ u, tris @ v], axis=-1)  # (T, 3, 2)
    tz = tris @ toward  # (T, 3): height toward the light
    p2 = np.stack([pts @ u, pts @ v], axis=-1)
    pz = pts @ toward
    lo, hi = t2.min(axis=1), t2.max(axis=1)  # (T, 2) bounding boxes
    cell = max(float(np.median((hi - lo).max(axis=1))), 1e-9)
    origin = lo.min(axis=0)
    c0 = np.floor((lo - origin) / cell).astype(np.int64)
    c1 = np.floor((hi - origin) / cell).astype(np.int64)
    rows = int(c1[:, 1].max()) + 1
    span = c1 - c0 + 1
    counts = span[:, 0] * span[:, 1]
    tri_of = np.repeat(np.arange(len(tris)), counts)
    k = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    cells = (c0[tri_of, 0] + k // span[tri_of, 1]) * rows + c0[tri_of, 1] + k % span[tri_of, 1]
    order = np.argsort(cells, kind="stable")
    cells, tri_of = cells[order], tri_of[order]
    pc = np.floor((p2 - origin) / cell).astype(np.int64)
    inside = (pc >= 0).all(axis=1) & (pc[:, 0] <= c1[:, 0].max()) & (pc[:, 1] < rows)
    pcell = pc[:, 0] * rows + pc[:, 1]
    for start in range(0, len(pts), 8192):
        idx = np.flatnonzero(inside[start : start + 8192]) + start
        first = np.searchsorted(cells, pcell[idx], "left")
        n = np.searchsorted(cells, pcell[idx], "right") - first
        pi = np.repeat(idx, n)
        ti = tri_of[np.repeat(first - np.cumsum(n) + n, n) + np.arange(n.sum())]
        a, b, c = t2[ti, 0], t2[ti, 1], t2[ti, 2]
        q = p2[pi]
        e0, e1, eq = b - a, c - a, q - a
        det = e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]
        ok = np.abs(det) > 1e-18
        det = np.where(ok, det, 1.0)
        s = (eq[:, 0] * e1[:, 1] - eq[:, 1] * e1[:, 0]) / det
        t = (e0[:, 0] * eq[:, 1] - e0[:, 1] * eq[:, 0]) / det
        hit = ok & (s >= 0) & (t >= 0) & (s + t <= 1)
        z = tz[ti, 0] + s * (tz[ti, 1] - tz[ti, 0]) + t * (tz[ti, 2] - tz[ti, 0])
        hit &= z > pz[pi] + eps
        out[pi[hit]] = True
    return out
