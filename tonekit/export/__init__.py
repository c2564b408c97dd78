"""Take a look out of tonekit: three.js, plain GLSL and Blender exports.

:func:`export_look` (the ``tonekit export`` command and the studio call it) writes a
folder with the look for one target:

- every target: ``look.json`` (every uniform with its value and meaning, the define set,
  the tone texture's conventions, the passes), ``scene.json`` (size, camera, lights),
  ``tone.png``, ``model.glb`` (the normals tonekit shades with) and a ``README.md``;
- ``glsl``: ``glsl/330/look.vert|frag`` and ``glsl/es300/look.vert|frag`` with the output
  pass (``output.vert|frag``) and, for an outline, the AOV pass (``aov.vert|frag``), every
  include resolved;
- ``threejs``: ``look.js`` (an ES module that builds the materials and draws the frame),
  ``index.html`` and the GLSL ES shaders it loads;
- ``blender``: ``tonekit_xtoon.py``, a script that builds the "tonekit X-Toon" node group.

What a target cannot express is refused by name (:mod:`tonekit.export.support`). The
folder is written whole or not at all: into a temporary sibling, renamed into place.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from tonekit.errors import OutputError

from .support import TARGETS, ExportError, check_look

__all__ = ["TARGETS", "TARGET_NAMES", "ExportError", "export_look", "export_scene"]

_WRITERS = {
    "threejs": ("tonekit.export.threejs", "write_threejs"),
    "glsl": ("tonekit.export.glsl", "write_glsl"),
    "blender": ("tonekit.export.blender", "write_blender"),
}
#: What ``tonekit export --target`` (and the studio) can export to.
TARGET_NAMES = tuple(_WRITERS)
#: A folder holding this file was written by an export and may be replaced by another.
MARKER = "look.json"


def _writer(target: str):
    import importlib

    module, attr = _WRITERS[target]
    return getattr(importlib.import_module(module), attr)


def _check_dest(dest: Path) -> None:
    if not dest.parent.is_dir():
        raise OutputError(f"-o/--output: folder {str(dest.parent)!r} does not exist")
    if dest.exists():
        if not dest.is_dir():
            raise OutputError(f"-o/--output: {str(dest)!r} exists and is not a folder")
        if any(dest.iterdir()) and not _is_export(dest):
            raise OutputError(
                f"-o/--output: folder {str(dest)!r} is not empty and holds no tonekit export "
                "(an export replaces only a folder that an export wrote)"
            )


def _is_export(dest: Path) -> bool:
    try:
        data = json.loads((dest / MARKER).read_text())
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and "tonekit" in data and "uniforms" in data


def export_scene(
    scene, dest, *, target: str, three_url: str | None = None, bundle_three: bool = False
) -> Path:
    """Write the export of a :class:`tonekit.scene.Scene` for ``target`` into ``dest``.

    ``three_url`` / ``bundle_three`` (three.js only): where the page's import map finds
    three.js (default: the pinned npm package on a CDN), or copy the cached npm install
    beside the page (offline). A previous export in ``dest`` is replaced; any other
    non-empty folder is refused.

    Raises
    ------
    ExportError
        The target cannot express a field of the look (named).
    OutputError
        ``dest`` cannot be written.
    """
    if target not in _WRITERS:
        raise ExportError("target", f"expected one of {', '.join(_WRITERS)}, got {target!r}")
    writer = _writer(target)  # importing the Blender writer registers its reach
    check_look(scene.settings.look, target)
    if target != "threejs" and (three_url is not None or bundle_three):
        raise ExportError("--three-url/--bundle-three", f"apply to --target threejs, not {target}")
    dest = Path(dest)
    _check_dest(dest)
    tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", suffix=".tmp", dir=dest.parent))
    try:
        kwargs = (
            {"three_url": three_url, "bundle_three": bundle_three} if target == "threejs" else {}
        )
        writer(scene, tmp, **kwargs)
        old = None
        if dest.exists():
            old = dest.with_name(f".{dest.name}.old-{tmp.name}")
            dest.rename(old)
        tmp.rename(dest)
        if old is not None:
            shutil.rmtree(old)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return dest


def export_look(
    dest,
    *,
    target: str,
    preset=None,
    model: str | None = None,
    size=(512, 512),
    changes: dict | None = None,
    camera=None,
    three_url: str | None = None,
    bundle_three: bool = False,
    **view,
) -> Path:
    """Export a preset (name, file or :class:`~tonekit.presets.Preset`; default
    ``default``) with ``changes`` (:meth:`Preset.override` keys) applied, on ``model``
    (default the preset's), at ``size``, seen by ``camera`` or framed as ``tonekit
    render`` frames it (camera options in ``view``: eye, target, up, fov, near, far,
    view). See :func:`export_scene`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "toon"
    >>> export_look(out, target="glsl", preset="classic_toon", size=(64, 64)).name
    'toon'
    >>> sorted(p.name for p in (out / "glsl").iterdir())
    ['330', 'es300']
    """
    from tonekit.presets import Preset, load_preset
    from tonekit.scene import load_scene

    chosen = preset if isinstance(preset, Preset) else load_preset(preset or "default")
    if changes:
        chosen = chosen.override(changes)
    scene = load_scene(chosen, model=model, size=size, camera=camera, **view)
    return export_scene(scene, dest, target=target, three_url=three_url, bundle_three=bundle_three)
