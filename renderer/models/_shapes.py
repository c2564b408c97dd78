"""Procedural surfaces with exact normals and UVs: sphere, torus, plane, ellipsoid, capsule.

Every surface is a (rows x columns) grid of vertices. The seam column is
duplicated (u = 0 and u = 1 share positions) so UVs are continuous; normals
are analytic, hence identical on both sides of the seam. Triangles are
oriented counter-clockwise seen from the side the normals point to, and
zero-area triangles (at poles) are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Part:
    """A surface as plain arrays (float64 positions/normals/uvs, int64 faces)."""

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray


def grid_part(p: np.ndarray, n: np.ndarray, u: np.ndarray, v: np.ndarray) -> Part:
    """Triangulate a (R, C) grid of positions ``p`` (R, C, 3) with normals ``n``."""
    rows, cols = p.shape[:2]
    p, n = np.array(p, dtype=np.float64), np.array(n, dtype=np.float64)
    scale = np.ptp(p.reshape(-1, 3), axis=0).max()
    if np.abs(p[:, 0] - p[:, -1]).max() <= 1e-9 * scale:
        # Closed in u: make the seam columns bit-identical so position merging finds them.
        p[:, -1], n[:, -1] = p[:, 0], n[:, 0]
    idx = np.arange(rows * cols).reshape(rows, cols)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    pos = p.reshape(-1, 3)
    nrm = n.reshape(-1, 3)
    nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    cross = np.cross(pos[faces[:, 1]] - pos[faces[:, 0]], pos[faces[:, 2]] - pos[faces[:, 0]])
    area2 = np.linalg.norm(cross, axis=1)
    keep = area2 > 1e-12 * scale * scale
    faces, cross = faces[keep], cross[keep]
    # Orient each triangle to agree with the analytic normals of its corners.
    facing = np.einsum("ij,ij->i", cross, nrm[faces].sum(axis=1))
    faces[facing < 0] = faces[facing < 0][:, ::-1]
    uvs = np.stack([u.ravel(), v.ravel()], axis=1)
    # Drop the vertices only degenerate triangles used (one per pole row).
    used = np.flatnonzero(np.bincount(faces.ravel(), minlength=len(pos)))  # np.unique's
    # result, without the import of numpy.ma that np.unique costs at start-up
    remap = np.full(len(pos), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Part(pos[used], nrm[used], uvs[used], remap[faces])


def _sphere_grid(nu: int, nv: int):
    """Unit-sphere directions on a lat-long grid; u = 0.5 faces +z, v = 0 is the south pole."""
    u, v = np.meshgrid(np.linspace(0.0, 1.0, nu + 1), np.linspace(0.0, 1.0, nv + 1))
    phi = 2.0 * np.pi * (u - 0.5)  # seam at the back (-z)
    lat = np.pi * (v - 0.5)
    s = np.stack([np.cos(lat) * np.sin(phi), np.sin(lat), np.cos(lat) * np.cos(phi)], axis=-1)
    # Exact poles, so the pole vertices coincide and their triangles are detected as degenerate.
    s[0] = (0.0, -1.0, 0.0)
    s[-1] = (0.0, 1.0, 0.0)
    return s, u, v


def sphere(radius: float = 1.0, *, nu: int = 64, nv: int = 32) -> Part:
    """UV sphere centred at the origin; equirectangular UVs, texture centre facing +z."""
    s, u, v = _sphere_grid(nu, nv)
    return grid_part(radius * s, s, u, v)


def ellipsoid(center, radii, rotation=None, *, nu: int = 32, nv: int = 16) -> Part:
    """Ellipsoid ``center + R @ (radii * s)`` over unit directions ``s``."""
    s, u, v = _sphere_grid(nu, nv)
    radii = np.asarray(radii, dtype=np.float64)
    r = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64)
    p = (s * radii) @ r.T + np.asarray(center, dtype=np.float64)
    # Normal of x^2/a^2 + ... = 1 is (x/a^2, ...): on the unit sphere that is s / radii.
    n = (s / radii) @ r.T
    return grid_part(p, n, u, v)


def torus(major: float = 0.75, minor: float = 0.25, *, nu: int = 64, nv: int = 32) -> Part:
    """Torus around the y axis (lying in the xz-plane); u around the ring, v around the tube."""
    u, v = np.meshgrid(np.linspace(0.0, 1.0, nu + 1), np.linspace(0.0, 1.0, nv + 1))
    phi = 2.0 * np.pi * (u - 0.5)
    theta = 2.0 * np.pi * v
    ring = np.stack([np.sin(phi), np.zeros_like(phi), np.cos(phi)], axis=-1)
    n = np.cos(theta)[..., None] * ring + np.sin(theta)[..., None] * np.array([0.0, 1.0, 0.0])
    p = major * ring + minor * n
    return grid_part(p, n, u, v)


def plane(size: float = 2.0, *, segments: int = 32) -> Part:
    """Square in the xy-plane facing +z, side ``size``, centred; uv (0, 0) at (-x, -y)."""
    u, v = np.meshgrid(np.linspace(0.0, 1.0, segments + 1), np.linspace(0.0, 1.0, segments + 1))
    p = np.stack([(u - 0.5) * size, (v - 0.5) * size, np.zeros_like(u)], axis=-1)
    n = np.broadcast_to(np.array([0.0, 0.0, 1.0]), p.shape)
    return grid_part(p, n, u, v)


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to ``axis`` and to each other."""
    helper = np.array([0.0, 1.0, 0.0]) if abs(axis[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def capsule(p0, p1, r0: float, r1: float | None = None, *, nu: int = 16, ncap: int = 6) -> Part:
    """Sphere-swept segment from ``p0`` (radius ``r0``) to ``p1`` (radius ``r1``, default r0).

    With unequal radii it is a cone tangent to both end spheres: its surface
    normal is tilted by ``asin((r0 - r1) / length)`` along the axis.
    """
    p0, p1 = np.asarray(p0, dtype=np.float64), np.asarray(p1, dtype=np.float64)
    r1 = r0 if r1 is None else r1
    length = float(np.linalg.norm(p1 - p0))
    if length <= abs(r0 - r1):
        raise ValueError(f"capsule: length {length} must exceed |r0 - r1| = {abs(r0 - r1)}")
    axis = (p1 - p0) / length
    e1, e2 = _frame(axis)
    tilt = np.arcsin((r0 - r1) / length)
    lat = np.concatenate(
        [np.linspace(-np.pi / 2, tilt, ncap + 1), np.linspace(tilt, np.pi / 2, ncap + 1)]
    )
    centre = np.concatenate([np.repeat(p0[None], ncap + 1, 0), np.repeat(p1[None], ncap + 1, 0)])
    radius = np.concatenate([np.full(ncap + 1, r0), np.full(ncap + 1, r1)])
    phi = np.linspace(0.0, 2.0 * np.pi, nu + 1)
    lat_g, phi_g = np.meshgrid(lat, phi, indexing="ij")
    radial = np.cos(phi_g)[..., None] * e1 + np.sin(phi_g)[..., None] * e2
    n = np.cos(lat_g)[..., None] * radial + np.sin(lat_g)[..., None] * axis
    p = centre[:, None, :] + radius[:, None, None] * n
    u = np.broadcast_to(phi / (2.0 * np.pi), lat_g.shape)
    v = np.broadcast_to(np.linspace(0.0, 1.0, len(lat))[:, None], lat_g.shape)
    return grid_part(p, n, u, v)


def combine(parts: list[Part]) -> Part:
    """Concatenate parts into one indexed surface."""
    offsets = np.cumsum([0] + [len(p.positions) for p in parts[:-1]])
    return Part(
        np.concatenate([p.positions for p in parts]),
        np.concatenate([p.normals for p in parts]),
        np.concatenate([p.uvs for p in parts]),
        np.concatenate([p.faces + o for p, o in zip(parts, offsets, strict=True)]),
    )
