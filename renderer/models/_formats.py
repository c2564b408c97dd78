"""The model file formats :func:`tonekit.renderer.models.load_model` reads: a table that
needs no trimesh (the loader, :mod:`._loader`, which reads them with trimesh, is imported
with the first model file)."""

from __future__ import annotations

#: File extensions a model file may have (lower case, with the dot).
SUPPORTED_EXTENSIONS = (".glb", ".gltf", ".obj", ".ply", ".stl")
