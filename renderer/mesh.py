"""The mesh data the renderer draws: plain NumPy arrays, no GL.

Loaders (:mod:`tonekit.renderer.models`) produce these; the GL code uploads them.
A *model* is a list of :class:`Mesh` (one per sub-mesh / material).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np


class MeshError(ValueError):
    """A mesh is empty, malformed or contains non-finite data."""


@dataclass
class Mesh:
    """One drawable sub-mesh with its material.

    Attributes
    ----------
    positions : (N, 3) float32, model/world space (right-handed, y up).
    normals : (N, 3) float32, unit length.
    indices : (M, 3) uint32 triangle indices into the vertex arrays.
    uvs : (N, 2) float32 or None. v = 0 at the bottom of the texture image (OBJ/glTF convention
        as normalised by the loader: the loader flips glTF so that v = 0 is the image bottom).
    colors : (N, 4) float32 sRGB straight-alpha vertex colours, or None.
    texture : (H, W, 4) float32 sRGB straight-alpha base-colour image (row 0 = top), or None.
    base_color : RGBA sRGB material colour, multiplied with texture / vertex colour.
    name : for messages.
    material : the model file's material name ("" when it has none): a scene may give a
        material its own look.
    """

    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray
    uvs: np.ndarray | None = None
    colors: np.ndarray | None = None
    texture: np.ndarray | None = None
    base_color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    name: str = "mesh"
    material: str = ""

    def __post_init__(self):
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32)
        self.indices = np.ascontiguousarray(self.indices, dtype=np.uint32)
        n = len(self.positions)
        if self.positions.ndim != 2 or self.positions.shape[1] != 3 or n == 0:
            raise MeshError(f"{self.name}: positions must be (N>0, 3), got {self.positions.shape}")
        if self.normals.shape != self.positions.shape:
            raise MeshError(f"{self.name}: normals shape {self.normals.shape} != positions")
        if self.indices.ndim != 2 or self.indices.shape[1] != 3 or len(self.indices) == 0:
            raise MeshError(f"{self.name}: indices must be (M>0, 3), got {self.indices.shape}")
        if int(self.indices.max()) >= n:
            raise MeshError(f"{self.name}: index {int(self.indices.max())} >= vertex count {n}")
        if not (np.isfinite(self.positions).all() and np.isfinite(self.normals).all()):
            raise MeshError(f"{self.name}: positions or normals contain NaN or infinity")
        if self.uvs is not None:
            self.uvs = np.ascontiguousarray(self.uvs, dtype=np.float32)
            if self.uvs.shape != (n, 2):
                raise MeshError(f"{self.name}: uvs must be ({n}, 2), got {self.uvs.shape}")
        if self.colors is not None:
            self.colors = np.ascontiguousarray(self.colors, dtype=np.float32)
            if self.colors.shape != (n, 4):
                raise MeshError(f"{self.name}: colors must be ({n}, 4), got {self.colors.shape}")
        if self.texture is not None:
            self.texture = np.ascontiguousarray(self.texture, dtype=np.float32)
            if self.texture.ndim != 3 or self.texture.shape[2] != 4:
                raise MeshError(f"{self.name}: texture must be (H, W, 4), got {self.texture.shape}")

    def transformed(self, transform) -> Mesh:
        """This mesh moved by the 4 x 4 ``transform`` (rotation, uniform positive scale,
        translation): positions by it, normals by its rotation. The mesh itself when
        ``transform`` is the identity (a model loaded into a scene where it stands).

        >>> m = Mesh(positions=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], normals=[[0, 0, 1]] * 3,
        ...          indices=[[0, 1, 2]])
        >>> t = np.diag([2.0, 2.0, 2.0, 1.0]); t[:3, 3] = (0, 0, 5)
        >>> m.transformed(t).positions[1].tolist(), m.transformed(t).normals[0].tolist()
        ([2.0, 0.0, 5.0], [0.0, 0.0, 1.0])
        """
        t = np.asarray(transform, dtype=np.float64)
        if np.allclose(t, np.eye(4)):
            return self
        linear, offset = t[:3, :3], t[:3, 3]
        rotation = linear / np.cbrt(np.linalg.det(linear))
        return dataclasses.replace(
            self,
            positions=self.positions.astype(np.float64) @ linear.T + offset,
            normals=self.normals.astype(np.float64) @ rotation.T,
        )

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) array: min and max corner."""
        return np.stack([self.positions.min(axis=0), self.positions.max(axis=0)])


def model_bounds(meshes: list[Mesh]) -> np.ndarray:
    """(2, 3) bounds of a whole model."""
    if not meshes:
        raise MeshError("model has no meshes")
    b = np.stack([m.bounds for m in meshes])
    return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])
