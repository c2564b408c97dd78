"""The one camera option table: what render, export, shade and the studio accept."""

from __future__ import annotations

import pytest

from tonekit.camera_options import (
    CAMERA_OPTION,
    CAMERA_OPTIONS,
    FIXED,
    FRAMING,
    CameraOptionError,
    check_camera,
)
from tonekit.scene import frame_camera


def test_the_table_names_what_frame_camera_takes():
    import inspect

    keywords = {
        p.name
        for p in inspect.signature(frame_camera).parameters.values()
        if p.kind == p.KEYWORD_ONLY
    }
    assert set(FRAMING) == keywords == {o.name for o in CAMERA_OPTIONS}
    assert set(FIXED) < set(FRAMING)


def test_values_are_checked_and_normalised():
    assert check_camera({"eye": [0, 1, 5], "target": (0, 0, 0), "fov": 30, "near": None}) == {
        "eye": (0.0, 1.0, 5.0),
        "target": (0.0, 0.0, 0.0),
        "fov": 30.0,
    }
    assert CAMERA_OPTION["far"].parse("12.5") == 12.5


@pytest.mark.parametrize(
    ("values", "needle"),
    [
        ({"fov": 0.5}, "fov: expected a value in [1, 179], got 0.5"),
        ({"near": 0}, "near: expected a value in (0, inf], got 0"),
        ({"far": float("inf")}, "far: expected a finite number, got inf"),
        ({"eye": [0, 0]}, "eye: expected [x, y, z] (a list of 3 numbers), got [0, 0]"),
        ({"up": [0, float("nan"), 1]}, "up[1]: expected a finite number"),
        ({"up": "0,1,0"}, "up: expected [x, y, z]"),
        ({"fov": True}, "fov: expected a number, got True"),
        ({"fvo": 30}, "unknown camera option 'fvo'; did you mean 'fov'?"),
    ],
)
def test_a_bad_value_names_the_option(values, needle):
    with pytest.raises(CameraOptionError) as info:
        check_camera(values)
    assert needle in str(info.value)


def test_a_caller_raises_its_own_error_and_allows_its_own_options():
    class Refused(Exception):
        pass

    def error(name, message):
        return Refused(f"camera.{name}: {message}")

    with pytest.raises(Refused, match=r"camera.view: unknown camera option 'view'"):
        check_camera({"view": [0, 0, 1]}, names=FIXED, error=error)
    with pytest.raises(Refused, match=r"camera.fov: expected a value in \[1, 179\]"):
        check_camera({"fov": -1}, error=error)


def test_frame_camera_takes_its_defaults_from_the_table():
    import numpy as np

    cam = frame_camera(np.array([[-1.0, -1, -1], [1, 1, 1]]), (64, 64))
    assert cam.fov == CAMERA_OPTION["fov"].default
    assert tuple(cam.up) == CAMERA_OPTION["up"].default
