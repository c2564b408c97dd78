"""Built-in models, addressed as ``builtin:NAME``.

Procedural ones are generated here; the shipped models live in ``data/`` beside this
module as binary ``.npz`` files (see ``data/PROVENANCE.md``) and load from the package,
never from outside it. Each ``.npz`` holds the arrays that trimesh reads from the
original file (kept in the repository's ``model_sources/``, not installed), bit for bit,
so a shipped model loads without parsing text or importing trimesh;
``scripts/build_shipped_models.py`` writes them from the originals and a test checks
that they still match.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from tonekit.core.params import unknown

from ..mesh import Mesh
from . import _ant, _cad, _materials, _shapes
from ._errors import ModelError
from ._geometry import Geometry, build_mesh, check_arrays
from ._normals import creased_normals, flat_split

DATA_DIR = Path(__file__).resolve().parent / "data"
PREFIX = "builtin:"

#: The file-based built-ins, each ``data/NAME.npz``.
SHIPPED = ("spot", "bunny", "suzanne")
#: Arrays a shipped ``.npz`` may hold (besides ``texture``, a file name under data/).
NPZ_ARRAYS = ("positions", "faces", "uvs", "colors", "face_colors", "normals", "base_color")
# suzanne.ply stores Blender's flat (per-face) normals; at 500 faces that reads as
# facets under a toon ramp, so the built-in computes smooth ones (flat on request).
_IGNORE_FILE_NORMALS = {"suzanne"}
#: The shipped files have no normals (or ignored ones): they keep the fully smooth
#: normals they always had (crease 180) unless a crease angle is asked for.
_FILE_DEFAULT_CREASE = 180.0

_PROCEDURAL: dict[str, Callable[[], _shapes.Part]] = {
    "sphere": _shapes.sphere,
    "torus": _shapes.torus,
    "plane": _shapes.plane,
    "ant": _ant.ant,
    "bracket": _cad.bracket,
}


#: Framing directions (from the model toward the camera) that show a built-in from the
#: front; a model not listed here looks fine from :meth:`Camera.frame`'s default.
_VIEWS = {
    "spot": (-1.0, 0.4, -1.0),  # Spot faces -z: the default view would show its back
    "ant": (1.0, 0.6, 0.9),  # the ant lies along x: from three quarters, above
    "bracket": (0.9, 0.8, 1.0),  # three quarters from above: base, upright, gusset and boss
}


def builtin_view(spec: str) -> tuple[float, float, float] | None:
    """The direction that frames ``builtin:NAME`` from its front, or None (use the default)."""
    if not isinstance(spec, str) or not spec.startswith(PREFIX):
        return None
    return _VIEWS.get(spec[len(PREFIX) :].strip())


def builtin_names() -> list[str]:
    """Names accepted after ``builtin:``, sorted."""
    return sorted([*_PROCEDURAL, *SHIPPED])


def builtin_path(name: str) -> Path:
    """The shipped ``.npz`` of a file-based built-in (``spot``, ``bunny``, ``suzanne``)."""
    return DATA_DIR / f"{name}.npz"


def read_shipped(name: str, *, max_pixels: int = _materials.DEFAULT_MAX_PIXELS) -> Geometry:
    """The :class:`Geometry` of a shipped built-in from its ``.npz`` (and texture file)."""
    path = builtin_path(name)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in NPZ_ARRAYS if k in data.files}
        texture_name = str(data["texture"]) if "texture" in data.files else None
    # Stored in the smallest dtype that holds them exactly; the loader's own dtypes here.
    geometry = Geometry(
        positions=arrays.pop("positions").astype(np.float64),
        faces=arrays.pop("faces").astype(np.int64),
        **{k: v.astype(np.float64) for k, v in arrays.items()},
    )
    if not check_arrays(geometry.positions, geometry.faces, label=f"builtin:{name}", path=path):
        raise ModelError(f"'{path}': the shipped model builtin:{name} is empty")
    if texture_name is not None:
        geometry.texture = _materials.load_image(DATA_DIR / texture_name, path, max_pixels)
    return geometry


def _part_to_mesh(
    part: _shapes.Part, name: str, smooth_normals: bool, crease_angle: float | None
) -> Mesh:
    positions, normals, faces, uvs = part.positions, part.normals, part.faces, part.uvs
    if not smooth_normals:
        positions, normals, faces, (uvs,) = flat_split(positions, faces, uvs)
    elif crease_angle is not None:  # replaces the analytic normals, like a file's own
        positions, normals, faces, (uvs,) = creased_normals(positions, faces, crease_angle, uvs)
    return Mesh(positions=positions, normals=normals, indices=faces, uvs=uvs, name=name)


def builtin_name(spec: str) -> str:
    """NAME of ``builtin:NAME`` (unknown names raise :class:`ModelError` with a suggestion)."""
    name = spec[len(PREFIX) :].strip() if spec.startswith(PREFIX) else spec
    if name in _PROCEDURAL or name in SHIPPED:
        return name
    shown = spec if spec.startswith(PREFIX) else PREFIX + spec
    raise ModelError(unknown("built-in model", shown, builtin_names(), prefix=PREFIX))


def load_builtin(
    spec: str,
    *,
    smooth_normals: bool = True,
    crease_angle: float | None = None,
    max_pixels: int = _materials.DEFAULT_MAX_PIXELS,
) -> list[Mesh]:
    """Load ``builtin:NAME``; unknown names raise :class:`ModelError` with a suggestion."""
    name = builtin_name(spec)
    if name in _PROCEDURAL:
        return [_part_to_mesh(_PROCEDURAL[name](), name, smooth_normals, crease_angle)]
    mesh = build_mesh(
        read_shipped(name, max_pixels=max_pixels),
        label=f"builtin:{name}",
        smooth_normals=smooth_normals,
        file_normals=name not in _IGNORE_FILE_NORMALS,
        crease_angle=crease_angle,
        default_crease=_FILE_DEFAULT_CREASE,
    )
    return [mesh]
