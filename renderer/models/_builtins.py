"""Built-in models, addressed as ``builtin:NAME``.

Procedural ones are generated here; the shipped files live in ``data/``
beside this module (see ``data/PROVENANCE.md``) and load from the package,
never from outside it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .._validate import closest
from ..mesh import Mesh
from . import _ant, _cad, _shapes
from ._errors import ModelError
from ._loader import load_file
from ._normals import creased_normals, flat_split

DATA_DIR = Path(__file__).resolve().parent / "data"
PREFIX = "builtin:"

_FILES = {
    "spot": ("spot", "cow.obj"),
    "bunny": ("bunny.ply",),
    "suzanne": ("suzanne.ply",),
}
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
    return sorted([*_PROCEDURAL, *_FILES])


def builtin_path(name: str) -> Path:
    """The shipped file of a file-based built-in (``spot``, ``bunny``, ``suzanne``)."""
    return DATA_DIR.joinpath(*_FILES[name])


def _part_to_mesh(
    part: _shapes.Part, name: str, smooth_normals: bool, crease_angle: float | None
) -> Mesh:
    positions, normals, faces, uvs = part.positions, part.normals, part.faces, part.uvs
    if not smooth_normals:
        positions, normals, faces, (uvs,) = flat_split(positions, faces, uvs)
    elif crease_angle is not None:  # replaces the analytic normals, like a file's own
        positions, normals, faces, (uvs,) = creased_normals(positions, faces, crease_angle, uvs)
    return Mesh(positions=positions, normals=normals, indices=faces, uvs=uvs, name=name)


def load_builtin(
    spec: str, *, smooth_normals: bool = True, crease_angle: float | None = None
) -> list[Mesh]:
    """Load ``builtin:NAME``; unknown names raise :class:`ModelError` with a suggestion."""
    name = spec[len(PREFIX) :].strip() if spec.startswith(PREFIX) else spec
    if name in _PROCEDURAL:
        return [_part_to_mesh(_PROCEDURAL[name](), name, smooth_normals, crease_angle)]
    if name in _FILES:
        path = builtin_path(name)
        meshes = load_file(
            path,
            smooth_normals=smooth_normals,
            file_normals=name not in _IGNORE_FILE_NORMALS,
            crease_angle=crease_angle,
            default_crease=_FILE_DEFAULT_CREASE,
        )
        for m in meshes:
            m.name = f"builtin:{name}" if len(meshes) == 1 else f"builtin:{name}:{m.name}"
        return meshes
    names = builtin_names()
    close = closest(name.lower(), names)
    hint = f" (did you mean 'builtin:{close}'?)" if close else ""
    raise ModelError(
        f"unknown built-in model '{spec}'{hint}; built-in models: "
        + ", ".join(f"builtin:{n}" for n in names)
    )
