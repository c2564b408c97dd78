"""The camera options of a view: one table for ``render``, ``export``, ``shade`` and the studio.

A view is seen by a camera given as options: ``eye``, ``target``, ``up`` (world-space
points and directions), ``fov`` (vertical, degrees), ``near``/``far`` (clip planes) and
``view`` (without ``eye``: frame the model from this direction). Each option is one
:class:`~tonekit.core.params.Param`, written once here with its kind, range and meaning:
the command line builds its flags from this table (``--eye X,Y,Z``...) and parses them
with it, the studio checks the ``camera`` object of a request with it, and
:func:`tonekit.scene.frame_camera` takes the same names as keywords.

Which options a command takes is a subset: :data:`FRAMING` for a render or an export of a
model (the model is framed unless ``eye`` is given), :data:`FIXED` for ``shade`` (the
camera the passes were rendered with: nothing is framed).

Examples
--------
>>> CAMERA_OPTION["fov"].describe()
'vertical field of view in degrees (a number in [1, 179]; default 40)'
>>> check_camera({"eye": [0, 0, 5], "fov": 30})
{'eye': (0.0, 0.0, 5.0), 'fov': 30.0}
>>> check_camera({"fov": 200})
Traceback (most recent call last):
...
tonekit.camera_options.CameraOptionError: fov: expected a value in [1, 179], got 200
>>> check_camera({"fvo": 30})
Traceback (most recent call last):
...
tonekit.camera_options.CameraOptionError: fvo: unknown camera option 'fvo'; did you mean 'fov'? ...
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from tonekit.core.params import Param, check_table
from tonekit.errors import TonekitError

__all__ = [
    "CAMERA_OPTION",
    "CAMERA_OPTIONS",
    "FIXED",
    "FRAMING",
    "CameraOptionError",
    "check_camera",
]


class CameraOptionError(TonekitError):
    """A camera option with a bad value, an unknown one, or options that do not go together."""


def _vector(name: str, doc: str, auto: str) -> Param:
    return Param(name, "floats", None, doc, items=("x", "y", "z"), auto=auto)


#: Every camera option, in the order the help lists them. A default None is automatic:
#: ``auto`` says what the camera does without the option.
CAMERA_OPTIONS: tuple[Param, ...] = (
    _vector("eye", "camera position", "the model framed from view"),
    _vector("target", "the point the camera looks at", "the model's centre"),
    _vector(
        "view",
        "without eye: frame the model seen from this direction (from the model toward the camera)",
        "the built-in's front, else 0.3,0.2,1",
    ),
    Param("up", "floats", (0.0, 1.0, 0.0), "camera up direction", items=("x", "y", "z")),
    Param("fov", "float", 40.0, "vertical field of view in degrees", low=1.0, high=179.0),
    Param(
        "near",
        "float",
        None,
        "near clip plane",
        low=0.0,
        low_open=True,
        auto="a plane in front of the model",
    ),
    Param("far", "float", None, "far clip plane", low=0.0, low_open=True, auto="a plane behind it"),
)
CAMERA_OPTION: dict[str, Param] = {p.name: p for p in CAMERA_OPTIONS}

#: The options of a view whose camera may frame the model (render, export, the studio).
FRAMING: tuple[str, ...] = ("eye", "target", "view", "up", "fov", "near", "far")
#: The options of a fixed camera (``shade``: the camera the passes were rendered with).
FIXED: tuple[str, ...] = ("eye", "target", "up", "fov")


def _error(name: str, reason: str) -> CameraOptionError:
    return CameraOptionError(f"{name}: {reason}")


def check_camera(
    values: Mapping[str, Any],
    *,
    names: Iterable[str] = FRAMING,
    error: Callable[[str, str], Exception] = _error,
) -> dict[str, Any]:
    """The given camera options of ``values`` (None is not given), each checked by its
    entry of the table: vectors as tuples of 3 floats, numbers as floats.

    ``names``: the options allowed (an unknown key is refused, with the closest name).
    ``error(name, reason)`` makes the exception raised (default
    :class:`CameraOptionError`), so that a caller raises its own kind.
    """
    allowed = {n: CAMERA_OPTION[n] for n in names}
    given = {k: v for k, v in values.items() if v is not None}
    return check_table(allowed, given, what="camera option", error=error, fill=False)
