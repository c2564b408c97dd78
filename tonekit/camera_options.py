"""The camera options of a view: one table for ``render``, ``export``, ``shade`` and the studio.

A view is seen by a camera given as options: ``eye``, ``target``, ``up`` (world-space
points and directions), ``fov`` (vertical, degrees), ``near``/``far`` (clip planes) and
``view`` (without ``eye``: frame the model from this direction). Each option is written
once here, with its kind, range and meaning; the command line builds its flags from this
table (``--eye X,Y,Z``...), the studio checks the ``camera`` object of a request with it,
and :func:`tonekit.scene.frame_camera` takes the same names as keywords.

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
tonekit.camera_options.CameraOptionError: fov: expected a number in [1, 179], got 200
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from tonekit.errors import TonekitError


class CameraOptionError(TonekitError):
    """A camera option with a bad value, an unknown one, or options that do not go together."""


@dataclass(frozen=True)
class CameraOption:
    """One camera option: ``kind`` is ``"vector"`` (three finite numbers) or ``"number"``
    (one, in ``[low, high]``; ``low_open``: ``low`` itself is out)."""

    name: str
    kind: str
    doc: str
    default: str = ""  # what an absent option means, in words
    low: float | None = None
    high: float | None = None
    low_open: bool = False

    @property
    def flag(self) -> str:
        """The command-line flag (``--eye``)."""
        return f"--{self.name}"

    def expected(self) -> str:
        """What a value must be, in words."""
        if self.kind == "vector":
            return "3 finite numbers x,y,z"
        lo = "" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        if self.low is not None and self.low_open and self.high is None:
            return f"a number > {lo}"
        return f"a number in [{lo}, {hi}]"

    def describe(self) -> str:
        default = f"; default {self.default}" if self.default else ""
        return f"{self.doc} ({self.expected()}{default})"

    def check(self, value: Any):
        """``value`` checked: a tuple of 3 floats, or a float. Raises CameraOptionError."""
        if self.kind == "vector":
            if isinstance(value, str) or not isinstance(value, Iterable):
                raise self._bad(value)
            items = list(value)
            if len(items) != 3 or not all(_finite(v) for v in items):
                raise self._bad(value)
            return tuple(float(v) for v in items)
        if not _finite(value):
            raise self._bad(value)
        v = float(value)
        low_ok = self.low is None or (v > self.low if self.low_open else v >= self.low)
        if not low_ok or (self.high is not None and v > self.high):
            raise self._bad(value)
        return v

    def parse(self, text: str):
        """A command-line string (``0,0,5`` or ``30``) checked."""
        try:
            if self.kind == "vector":
                value = [float(p) for p in str(text).split(",")]
            else:
                value = float(text)
        except ValueError:
            raise self._bad(text) from None
        try:
            return self.check(value)
        except CameraOptionError:
            raise self._bad(text) from None  # echo what was typed, not what it parsed to

    def _bad(self, value) -> CameraOptionError:
        return CameraOptionError(f"{self.name}: expected {self.expected()}, got {value!r}")


def _finite(v) -> bool:
    ok = isinstance(v, numbers.Real) and not isinstance(v, bool)
    return ok and math.isfinite(v)


#: Every camera option, in the order the help lists them.
CAMERA_OPTIONS: tuple[CameraOption, ...] = (
    CameraOption("eye", "vector", "camera position", "the model framed from --view"),
    CameraOption("target", "vector", "the point the camera looks at", "the model's centre"),
    CameraOption(
        "view",
        "vector",
        "without eye: frame the model seen from this direction (from the model toward the camera)",
        "the built-in's front, else 0.3,0.2,1",
    ),
    CameraOption("up", "vector", "camera up direction", "0,1,0"),
    CameraOption("fov", "number", "vertical field of view in degrees", "40", low=1.0, high=179.0),
    CameraOption(
        "near", "number", "near clip plane", "a plane that holds the model", low=0.0, low_open=True
    ),
    CameraOption(
        "far", "number", "far clip plane", "a plane that holds the model", low=0.0, low_open=True
    ),
)
CAMERA_OPTION: dict[str, CameraOption] = {o.name: o for o in CAMERA_OPTIONS}

#: The options of a view whose camera may frame the model (render, export, the studio).
FRAMING: tuple[str, ...] = ("eye", "target", "view", "up", "fov", "near", "far")
#: The options of a fixed camera (``shade``: the camera the passes were rendered with).
FIXED: tuple[str, ...] = ("eye", "target", "up", "fov")


def check_camera(
    values: Mapping[str, Any],
    *,
    names: Iterable[str] = FRAMING,
    error: Callable[[str, str], Exception] | None = None,
) -> dict[str, Any]:
    """The given camera options of ``values`` (absent and None dropped), each checked.

    ``names``: the options allowed (an unknown key is refused, with the closest name).
    ``error(name, message)`` makes the exception raised (default
    :class:`CameraOptionError`), so that a caller raises its own kind.
    """
    allowed = tuple(names)
    make = error or (lambda name, message: CameraOptionError(message))
    out: dict[str, Any] = {}
    for key, value in values.items():
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise make(key, f"unknown camera option {key!r}{hint} (valid: {', '.join(allowed)})")
        if value is None:
            continue
        try:
            out[key] = CAMERA_OPTION[key].check(value)
        except CameraOptionError as exc:
            raise make(key, str(exc)) from None
    return out
