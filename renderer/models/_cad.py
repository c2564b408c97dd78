"""``builtin:bracket``: a CAD-like part made of flat faces meeting at sharp edges.

An L-shaped angle bracket (base plate and upright), a triangular gusset between
them with a 45-degree slope, and a round boss with a flat top: what a CAD or STL
export looks like, for showing crease-angle normals. Faces are built separately
(no normals of their own); the normals come from :func:`creased_normals`, so every
flat face has one normal and only the boss's side is smooth.
"""

from __future__ import annotations

import numpy as np

from ._normals import DEFAULT_CREASE_ANGLE, creased_normals
from ._shapes import Part


def _polygon(points, outward) -> tuple[np.ndarray, np.ndarray]:
    """A convex planar polygon as a triangle fan, wound counter-clockwise seen from outside."""
    p = np.asarray(points, dtype=np.float64)
    faces = np.array([[0, i, i + 1] for i in range(1, len(p) - 1)])
    n = np.cross(p[1] - p[0], p[2] - p[0])
    if np.dot(n, outward) < 0:
        faces = faces[:, ::-1]
    return p, faces


def _box(lo, hi, skip=()) -> list[tuple[np.ndarray, np.ndarray]]:
    """The faces of an axis-aligned box; ``skip`` names faces to leave out ('-y', '+x'...)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    out = []
    for axis in range(3):
        for sign, value in ((-1, lo[axis]), (1, hi[axis])):
            if f"{'-+'[sign > 0]}{'xyz'[axis]}" in skip:
                continue
            a, b = [i for i in range(3) if i != axis]
            corners = []
            for ua, ub in ((0, 0), (1, 0), (1, 1), (0, 1)):
                c = np.empty(3)
                c[axis] = value
                c[a] = (lo[a], hi[a])[ua]
                c[b] = (lo[b], hi[b])[ub]
                corners.append(c)
            normal = np.zeros(3)
            normal[axis] = sign
            out.append(_polygon(corners, normal))
    return out


def _boss(centre, radius, y0, y1, segments=48) -> list[tuple[np.ndarray, np.ndarray]]:
    """A vertical cylinder's side and flat top (its bottom sits on the base)."""
    cx, cz = centre
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring = np.stack([cx + radius * np.cos(t), np.zeros_like(t), cz + radius * np.sin(t)], 1)
    out = []
    for i in range(segments):
        j = (i + 1) % segments
        quad = [ring[i] + [0, y0, 0], ring[j] + [0, y0, 0], ring[j] + [0, y1, 0]]
        quad.append(ring[i] + [0, y1, 0])
        mid = (ring[i] + ring[j]) / 2 - [cx, 0, cz]
        out.append(_polygon(quad, mid))
    out.append(_polygon(ring + [0, y1, 0], (0.0, 1.0, 0.0)))
    return out


def _gusset(x0, x1, y0, y1, half) -> list[tuple[np.ndarray, np.ndarray]]:
    """A triangular rib in the xy-plane, from (x0, y0) along x to x1 and up y to y1."""
    tri = np.array([[x0, y0], [x1, y0], [x0, y1]])
    out = []
    for z, sign in ((-half, -1.0), (half, 1.0)):
        out.append(_polygon(np.c_[tri, np.full(3, z)], (0.0, 0.0, sign)))
    slope = np.array([[x1, y0, -half], [x1, y0, half], [x0, y1, half], [x0, y1, -half]])
    out.append(_polygon(slope, (y1 - y0, x1 - x0, 0.0)))
    return out


def _planar_uvs(positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Box-projected UVs: each vertex projected along its normal's dominant axis."""
    lo, span = positions.min(axis=0), np.ptp(positions, axis=0).max()
    q = (positions - lo) / span
    axis = np.abs(normals).argmax(axis=1)
    u = np.where(axis == 0, q[:, 2], q[:, 0])
    v = np.where(axis == 1, q[:, 2], q[:, 1])
    return np.stack([u, v], axis=1)


def bracket() -> Part:
    """The bracket, about 2 x 1.2 x 1.2, centred at the origin, y up, flat faces + a boss.

    Normals: :func:`creased_normals` at :data:`DEFAULT_CREASE_ANGLE` (the built-in's
    default crease). Without the crease (fully smooth normals) the flat faces would
    shade with gradients wandering across them.
    """
    polys = []
    polys += _box((-1.0, 0.0, -0.6), (1.0, 0.2, 0.6))  # base plate
    polys += _box((-1.0, 0.2, -0.6), (-0.8, 1.2, 0.6), skip=("-y",))  # upright
    polys += _gusset(-0.8, -0.3, 0.2, 0.7, 0.08)
    polys += _boss((0.4, 0.0), 0.28, 0.2, 0.55)
    positions, faces, offset = [], [], 0
    for p, f in polys:
        positions.append(p)
        faces.append(f + offset)
        offset += len(p)
    pos = np.concatenate(positions) - [0.0, 0.6, 0.0]
    pos, normals, tri, _ = creased_normals(pos, np.concatenate(faces), DEFAULT_CREASE_ANGLE)
    return Part(pos, normals, _planar_uvs(pos, normals), tri)
