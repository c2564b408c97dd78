"""G-buffer passes from files: channel maps, spaces and cameras, for ``tonekit shade``.

:func:`read_passes` reads a file of render passes (tonekit's own AOV EXR, Blender's
view-layer EXR, or anything a custom channel map describes) into a
:class:`tonekit.renderer.GBuffer` in world space, with the camera they were rendered with
when the file says it (OpenEXR's ``worldToCamera`` / ``worldToNDC`` attributes), or
when a camera JSON lies beside it (:func:`sidecar_camera`: ``shot.0007.exr`` ->
``shot.0007.camera.json``, what the Blender-side script :data:`BLENDER_SCRIPT` writes).

Examples
--------
>>> from tonekit.passes import load_map
>>> load_map("tonekit").space
'camera'
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tonekit import __version__, budget, io
from tonekit.renderer.gbuffer import GBuffer

from ._camera import (
    bounds_from_attributes,
    camera_from_attributes,
    camera_from_json,
    camera_to_attributes,
)
from .maps import (
    BoundMap,
    ChannelMap,
    PassesError,
    custom_map,
    detect_map,
    load_map,
    map_names,
)

#: The Blender-side script that renders the passes tonekit reads, frame by frame, with the
#: camera beside each frame (``tonekit blender-passes-script`` prints it).
BLENDER_SCRIPT = Path(__file__).with_name("tonekit_passes.py")

__all__ = [
    "BLENDER_SCRIPT",
    "BoundMap",
    "ChannelMap",
    "Passes",
    "PassesError",
    "bounds_from_attributes",
    "camera_from_attributes",
    "camera_from_json",
    "camera_to_attributes",
    "custom_map",
    "detect_map",
    "load_map",
    "map_names",
    "blender_script_text",
    "read_passes",
    "sidecar_camera",
    "to_gbuffer",
]


def blender_script_text() -> str:
    """``tonekit_passes.py`` as shipped, its first line naming the tonekit that wrote it."""
    return (
        f"# tonekit_passes.py from tonekit {__version__} "
        "(`tonekit blender-passes-script`)\n" + BLENDER_SCRIPT.read_text(encoding="utf-8")
    )


def sidecar_camera(path) -> Path | None:
    """The camera JSON beside a passes file (``shot.0007.exr`` -> ``shot.0007.camera.json``),
    or None when there is none."""
    p = Path(path)
    candidate = p.with_name(p.name[: -len(p.suffix)] + ".camera.json") if p.suffix else None
    return candidate if candidate is not None and candidate.is_file() else None


@dataclass(frozen=True)
class Passes:
    """The passes of one file: arrays by pass name, as stored, and what was found.

    ``arrays``: ``normal`` (H, W, 3), ``position`` (H, W, 3), ``depth`` (H, W), ``uv``
    (H, W, 2), ``diffuse`` (H, W, 3|4), ``coverage`` (H, W), ``shadow`` (H, W), those
    present. ``space`` is
    the space of normal and position; ``camera`` the camera from the file, or None;
    ``bounds`` the model bounds a tonekit AOV EXR records (for the automatic depth and
    focus ranges), or None.
    """

    path: str
    arrays: dict
    bound: BoundMap
    space: str
    camera: object | None
    bounds: np.ndarray | None = None
    channels: dict | None = None  # every channel of the file, by its stored name

    @property
    def size(self) -> tuple[int, int]:
        h, w = self.arrays["normal"].shape[:2]
        return (w, h)

    def describe(self) -> str:
        cam = "camera from the file" if self.camera is not None else "no camera in the file"
        return f"{self.bound.describe()}; {self.space} space; {cam}"


def read_passes(
    path,
    *,
    passes: str = "auto",
    channels=(),
    space: str | None = None,
    max_memory: int | str | None = None,
) -> Passes:
    """Read the passes of ``path`` through a channel map.

    Parameters
    ----------
    passes : ``"auto"`` (pick a shipped map from the channel names), a shipped map name
        (``tonekit``, ``blender``), or a map TOML file.
    channels : ``--channel PASS=CH,...`` assignments: a custom map (replaces ``passes``).
    space : ``"world"`` or ``"camera"`` for the normal and position passes; default: the
        map's convention.
    max_memory : the memory budget (:func:`tonekit.budget.max_memory`'s rule when None):
        what shading the file needs is estimated from its header
        (:func:`tonekit.budget.passes_bytes`) and refused with a
        :class:`~tonekit.errors.BudgetError` before a pixel is decoded.
    """
    shapes = io.layer_shapes(path)
    w, h = shapes[0][:2]
    n = sum(c for _, _, c in shapes)
    budget.check_memory(
        budget.passes_bytes((w, h), channels=n),
        what=f"passes '{path}' ({w}x{h}, {n} channels)",
        limit=max_memory,
    )
    data, attributes = io.read_layers(path)
    names = list(data)
    if channels:
        bound = custom_map(channels).bind(names)
    elif passes == "auto":
        bound = detect_map(names)
    else:
        bound = load_map(passes).bind(names)
    if "normal" not in bound.channels:
        wanted = ", ".join(bound.map.channels["normal"])
        raise PassesError(
            f"{path}: the {bound.map.name!r} channel map needs a normal pass ({wanted}); the "
            f"file has {', '.join(names[:12])}{', ...' if len(names) > 12 else ''}"
        )
    arrays = {}
    for name, chans in bound.channels.items():
        stack = np.stack([data[c] for c in chans], axis=-1)
        arrays[name] = stack[..., 0] if stack.shape[-1] == 1 else stack
    if space is not None and space not in ("world", "camera"):
        raise PassesError(f"--space: expected 'world' or 'camera', got {space!r}")
    h, w = arrays["normal"].shape[:2]
    return Passes(
        path=str(path),
        arrays=arrays,
        bound=bound,
        space=space or bound.map.space,
        camera=camera_from_attributes(attributes, (w, h)),
        bounds=bounds_from_attributes(attributes),
        channels=data,
    )


def to_gbuffer(passes: Passes, camera):
    """A world-space :class:`tonekit.renderer.GBuffer` of ``passes`` seen by ``camera``."""
    a = dict(passes.arrays)
    if passes.space == "camera":
        view = np.asarray(camera.view_matrix(), np.float64)
        rot, t = view[:3, :3], view[:3, 3]
        a["normal"] = a["normal"].astype(np.float64) @ rot  # R^T n per pixel
        if "position" in a:
            p = a["position"].astype(np.float64)
            covered = np.linalg.norm(p, axis=-1, keepdims=True) > 0
            a["position"] = np.where(covered, (p - t) @ rot, 0.0)
    return GBuffer(**a)
