"""Closed-form geometry for the renderer tests (imported by test modules).

Meshes are built here with NumPy so expected values come from exact geometry:
a fine UV sphere (faceting error < 1e-3) and planes/quads.
"""

from __future__ import annotations

import numpy as np
from tonekit.renderer import Camera, Mesh

SIZE = (64, 64)


def uv_sphere(
    n_lon=192, n_lat=96, *, radius=1.0, centre=(0.0, 0.0, 0.0), scale=(1, 1, 1), name="sphere"
):
    """UV sphere (optionally scaled to an ellipsoid) with exact analytic normals and uvs."""
    lon = np.linspace(0.0, 2 * np.pi, n_lon + 1)
    lat = np.linspace(-np.pi / 2, np.pi / 2, n_lat + 1)
    lo, la = np.meshgrid(lon, lat)
    unit = np.stack([np.cos(la) * np.sin(lo), np.sin(la), np.cos(la) * np.cos(lo)], -1)
    unit = unit.reshape(-1, 3)
    scale = np.asarray(scale, dtype=np.float64)
    pos = unit * radius * scale + np.asarray(centre)
    nrm = unit / scale  # gradient of the ellipsoid implicit
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    uv = np.stack([lo / (2 * np.pi), (la + np.pi / 2) / np.pi], -1).reshape(-1, 2)
    idx = []
    row = n_lon + 1
    for i in range(n_lat):
        for j in range(n_lon):
            a, b, c, d = i * row + j, i * row + j + 1, (i + 1) * row + j + 1, (i + 1) * row + j
            idx += [[a, b, c], [a, c, d]]
    return Mesh(positions=pos, normals=nrm, indices=np.array(idx), uvs=uv, name=name)


def quad(
    z=0.0,
    *,
    half=1.0,
    normal=(0.0, 0.0, 1.0),
    base_color=(1, 1, 1, 1),
    n=1,
    texture=None,
    colors=None,
    name="quad",
):
    """Square [-half, half]^2 in the plane z, n x n cells, uv (0,0) at (-half,-half)."""
    t = np.linspace(-half, half, n + 1)
    x, y = np.meshgrid(t, t)
    pos = np.stack([x, y, np.full_like(x, z)], -1).reshape(-1, 3)
    uv = ((pos[:, :2] + half) / (2 * half)).astype(np.float32)
    idx = []
    for i in range(n):
        for j in range(n):
            a = i * (n + 1) + j
            idx += [[a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]]
    nrm = np.tile(np.asarray(normal, np.float64) / np.linalg.norm(normal), (len(pos), 1))
    return Mesh(
        positions=pos,
        normals=nrm,
        indices=np.array(idx),
        uvs=uv,
        texture=texture,
        colors=colors,
        base_color=base_color,
        name=name,
    )


def ray_sphere(camera: Camera, size, *, centre=(0, 0, 0), radius=1.0, inner=0.85):
    """Hit points, normals and a mask of pixels whose ray passes within inner*radius of centre."""
    d = camera.ray_directions(size)
    eye = np.asarray(camera.eye)
    oc = eye - np.asarray(centre)
    b = d @ oc
    c = oc @ oc - radius**2
    disc = b * b - c
    closest = np.sqrt(np.maximum(oc @ oc - b * b, 0.0))
    mask = (disc > 0) & (closest < inner * radius)
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    p = eye + t[..., None] * d
    n = (p - np.asarray(centre)) / radius
    return p, n, mask


def ray_plane(camera: Camera, size, *, z=0.0):
    """Hit points of the pixel rays with the plane z = const."""
    d = camera.ray_directions(size)
    eye = np.asarray(camera.eye)
    t = (z - eye[2]) / d[..., 2]
    return eye + t[..., None] * d


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def srgb_to_linear(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def solid_tone(rgba, shape=(4, 4)):
    return np.broadcast_to(np.asarray(rgba, np.float32), (*shape, 4)).copy()


def ground(y=0.0, *, half=2.0, n=8, centre=(0.0, 0.0), name="ground"):
    """Square [-half, half]^2 in the plane y = const (x, z), facing +y, n x n cells."""
    t = np.linspace(-half, half, n + 1)
    x, z = np.meshgrid(t + centre[0], t + centre[1])
    pos = np.stack([x, np.full_like(x, y), z], -1).reshape(-1, 3)
    idx = []
    for i in range(n):
        for j in range(n):
            a = i * (n + 1) + j
            idx += [[a, a + n + 2, a + 1], [a, a + n + 1, a + n + 2]]  # counter-clockwise from +y
    nrm = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    uv = (pos[:, [0, 2]] - pos[:, [0, 2]].min(0)) / (2 * half)
    return Mesh(positions=pos, normals=nrm, indices=np.array(idx), uvs=uv, name=name)


def box(lo, hi, *, name="box"):
    """An axis-aligned box with flat faces (4 vertices a face, outward normals)."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for side, value in ((-1.0, lo[axis]), (1.0, hi[axis])):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            corners = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = np.empty(3)
                p[axis] = value
                p[u] = (lo[u], hi[u])[a]
                p[v] = (lo[v], hi[v])[b]
                corners.append(p)
            n = np.zeros(3)
            n[axis] = side
            base = len(pos)
            pos += corners
            nrm += [n] * 4
            quad_idx = [[0, 1, 2], [0, 2, 3]] if side > 0 else [[0, 2, 1], [0, 3, 2]]
            idx += [[base + i for i in tri] for tri in quad_idx]
    return Mesh(positions=np.array(pos), normals=np.array(nrm), indices=np.array(idx), name=name)


def tilted_plane(angle_deg, *, half=1.5, n=8, name="plane"):
    """A square plane through the origin whose normal is (0, 1, 0) turned by ``angle_deg``
    about the z axis (toward -x), n x n cells."""
    g = ground(0.0, half=half, n=n, name=name)
    a = np.radians(angle_deg)
    rot = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    return Mesh(positions=g.positions @ rot.T, normals=g.normals @ rot.T, indices=g.indices,
                uvs=g.uvs, name=name)  # fmt: skip


def top_down_camera(centre=(0.0, 0.0), height=4.0, fov=40.0):
    """A camera straight above (x, z) = ``centre`` looking down, image up = -z."""
    return Camera(eye=(centre[0], height, centre[1]), target=(centre[0], 0.0, centre[1]),
                  up=(0.0, 0.0, -1.0), fov=fov, near=0.1, far=20.0)  # fmt: skip


def ray_ground(camera: Camera, size, *, y=0.0):
    """Hit points of the pixel rays with the plane y = const."""
    d = camera.ray_directions(size)
    eye = np.asarray(camera.eye)
    t = (y - eye[1]) / d[..., 1]
    return eye + t[..., None] * d
