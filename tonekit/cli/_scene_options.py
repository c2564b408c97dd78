"""The options that set the scene a look is seen in (``render``, ``export``), and the camera
options of every command, built from the library's one camera table
(:mod:`tonekit.camera_options`).

:func:`scene_options` adds the model's up axis and creases, the image size, the camera and
the lights to a command; :meth:`SceneRequest.from_params` reads them into one frozen
:class:`SceneRequest`, and :func:`load_cli_scene` loads the scene
(:func:`tonekit.scene.load_scene`), an error naming the option that caused it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import click

from tonekit.camera_options import CAMERA_OPTION, FRAMING, CameraOptionError
from tonekit.errors import ImageIOError
from tonekit.scene import Scene, load_scene

from ._names import Choice
from ._options import SIZE, DescriptorType
from ._preset_options import LightText


def camera_options(
    names: Sequence[str] = FRAMING, *, target_flags=("--target",), framing: bool = True
):
    """Decorator: one click option per camera option in ``names`` (dest = the option's
    name), from the camera table. ``target_flags``: the flags of the camera target
    (``export`` keeps ``--target`` for what it exports to). ``framing``: an absent option
    is framed (its help says the default); without, the camera is the passes' own."""

    def deco(func):
        for name in reversed(tuple(names)):
            opt = CAMERA_OPTION[name]
            flags = tuple(target_flags) if name == "target" else (f"--{name}",)
            text = opt.describe() if framing else f"{opt.doc} ({opt.expected()})"
            help_ = text[0].upper() + text[1:] + "."
            func = click.option(*flags, name, type=DescriptorType(opt), default=None, help=help_)(
                func
            )
        return func

    return deco


def given_camera(params: Mapping[str, Any], names: Sequence[str] = FRAMING) -> dict[str, Any]:
    """The camera options given in ``params`` (a command's parsed options), by name."""
    return {name: params[name] for name in names if params[name] is not None}


@dataclass(frozen=True)
class SceneRequest:
    """The scene a look is seen in: ``model`` (None: the preset's), ``size`` (width,
    height), the camera options given (``camera``: name -> value, see
    :mod:`tonekit.camera_options`) and the texture ``time`` offset."""

    model: str | None = None
    size: tuple[int, int] = (512, 512)
    camera: Mapping[str, Any] = field(default_factory=dict)
    time: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "camera", MappingProxyType(dict(self.camera)))

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> SceneRequest:
        """The scene of a command's parsed ``params`` (``model``, :func:`scene_options`
        and ``--time``)."""
        return cls(
            model=params["model"],
            size=params["size"],
            camera=given_camera(params),
            time=params["time_"],
        )


def load_cli_scene(preset, scene: SceneRequest, *, texture_given: bool, max_memory=None) -> Scene:
    """:func:`tonekit.scene.load_scene` of ``preset`` (overrides applied) in ``scene``, the
    model's buffers within ``max_memory``; an error names the option that caused it
    (``texture_given``: the texture came from ``--texture``, not from the preset's file)."""
    try:
        return load_scene(
            preset,
            model=scene.model,
            size=scene.size,
            time=scene.time,
            max_memory=max_memory,
            **scene.camera,
        )
    except CameraOptionError as exc:
        raise click.UsageError(str(exc)) from None
    except ImageIOError as exc:  # name the option, not tonekit.io's parameter
        where = "--texture" if texture_given else f"{preset.name}: texture.file"
        raise click.ClickException(f"{where}: {str(exc).removeprefix('path: ')}") from None


def light_option(help_: str):
    """``--light`` (repeatable), the lights that replace the preset's."""
    return click.option(
        "--light", "lights", multiple=True, type=LightText(), metavar=LightText.name, help=help_
    )


def scene_options(func=None, *, target_flags=("--target", "--camera-target")):
    """The options that set the scene a look is seen in (``render`` and ``export``): the
    model's up axis and creases, the image size, the camera and the lights.

    ``target_flags``: the camera target's flags (``export`` keeps ``--target`` for what it
    exports to, so there the camera target is ``--camera-target`` only)."""
    if func is None:
        return lambda f: scene_options(f, target_flags=target_flags)
    options = [
        click.option(
            "--up-axis",
            type=Choice(["y", "z"]),
            default=None,
            help="The model file's up axis (z for CAD, STL and Blender exports; default y).",
        ),
        click.option(
            "--crease",
            type=click.FloatRange(min=0.0, max=180.0),
            default=None,
            metavar="DEG",
            help="Split normals across edges sharper than DEG degrees (flat faces shade flat).",
        ),
        click.option(
            "--size",
            type=SIZE,
            default="512x512",
            show_default=True,
            help="Image size WIDTHxHEIGHT.",
        ),
        camera_options(FRAMING, target_flags=target_flags),
        light_option(
            "A light in world space (dir: toward the light); repeatable; the first is the key "
            "light. Replaces the preset's lights."
        ),
    ]
    for option in reversed(options):
        func = option(func)
    return func
