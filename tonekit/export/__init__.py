"""Take a look, or a scene, out of tonekit: three.js, plain GLSL and Blender exports.

:func:`export_look` (the ``tonekit export`` command and the studio call it) writes a
folder with the look for one target; :func:`export_scene_file` (``tonekit export
SCENE.toml``) a scene's, every object with its own look, transform and the shadow passes
of the plan (:mod:`tonekit.export.content`):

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
Nothing is lost on the way (:func:`check_export_dest`): an input (model, preset, texture)
inside the output folder is refused before any work, and replacing an earlier export
replaces only the files that export wrote (listed in its :data:`MANIFEST`): a file of
the user's in the folder (notes, references) is carried over into the new one.
"""

from __future__ import annotations

import importlib
import json
import os
import shutil
from collections.abc import Mapping
from pathlib import Path

import tonekit
from tonekit.errors import OutputError
from tonekit.io._atomic import deferred_signals, discard_temp_dir, forget_temp_dir, make_temp_dir
from tonekit.presets import Preset, load_preset
from tonekit.scene import load_scene
from tonekit.scenes import LoadedScene, SceneFile, load_scene_file

from .content import content_of
from .support import TARGETS, ExportError, check_content

__all__ = [
    "TARGETS",
    "TARGET_NAMES",
    "ExportError",
    "MANIFEST",
    "check_export_dest",
    "export_look",
    "export_scene",
    "export_scene_file",
]

_WRITERS = {
    "threejs": ("tonekit.export.threejs", "write_threejs"),
    "glsl": ("tonekit.export.glsl", "write_glsl"),
    "blender": ("tonekit.export.blender", "write_blender"),
}
#: What ``tonekit export --target`` (and the studio) can export to.
TARGET_NAMES = tuple(_WRITERS)
#: A folder holding this file was written by an export and may be replaced by another
#: (exports written before the :data:`MANIFEST` existed have only this one).
MARKER = "look.json"
#: The files an export wrote (relative paths), so that a later export replaces those only.
MANIFEST = ".tonekit-export.json"
_DEST = "-o/--output"


def _writer(target: str):
    module, attr = _WRITERS[target]
    return getattr(importlib.import_module(module), attr)


def _real(path) -> Path:
    return Path(os.path.realpath(path))


def check_export_dest(dest, *, inputs: Mapping[str, object] | None = None) -> Path:
    """Check an export's destination folder before any work; returns it as a Path.

    ``inputs`` maps an option (or key) to a file the export reads (``{"MODEL":
    "cow.obj", "--texture": ...}``; ``None`` and ``builtin:`` models are skipped).

    Raises
    ------
    OutputError
        Naming the option: the parent folder does not exist, ``dest`` is a file, a
        non-empty folder no export wrote, or an input is inside ``dest`` (the export
        replaces the folder, so the input would be overwritten or deleted).

    Examples
    --------
    >>> check_export_dest("/tmp/web", inputs={"MODEL": "/tmp/web/model.glb"})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    tonekit.errors.OutputError: MODEL: '/tmp/web/model.glb' is inside the output folder ...
    """
    dest = Path(dest)
    if not dest.parent.is_dir():
        raise OutputError(f"{_DEST}: folder {str(dest.parent)!r} does not exist")
    if dest.exists():
        if not dest.is_dir():
            raise OutputError(f"{_DEST}: {str(dest)!r} exists and is not a folder")
        if any(dest.iterdir()) and not _is_export(dest):
            raise OutputError(
                f"{_DEST}: folder {str(dest)!r} is not empty and holds no tonekit export "
                "(an export replaces only a folder that an export wrote)"
            )
    root = _real(dest)
    for option, value in (inputs or {}).items():
        if value is None or not isinstance(value, str | os.PathLike) or not str(value):
            continue
        if str(value).startswith("builtin:"):
            continue
        if root in _real(value).parents:
            raise OutputError(
                f"{option}: {str(value)!r} is inside the output folder {str(dest)!r}; an export "
                "replaces that folder: write the export elsewhere or move the input out"
            )
    return dest


def _is_export(dest: Path) -> bool:
    if (dest / MANIFEST).is_file():
        return True
    try:
        data = json.loads((dest / MARKER).read_text())
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and "tonekit" in data and "uniforms" in data


def _listing(folder: Path) -> list[str]:
    """Every file (and symlink, and empty folder) under ``folder``, relative, POSIX form."""
    out = []
    for root, dirs, files in os.walk(folder):
        rel = Path(root).relative_to(folder)
        links = [d for d in dirs if os.path.islink(os.path.join(root, d))]
        dirs[:] = [d for d in dirs if d not in links]  # a link to a folder is one entry
        out.extend((rel / name).as_posix() for name in [*files, *links])
        if not dirs and not files and not links and rel != Path("."):
            out.append(rel.as_posix() + "/")
    return sorted(out)


def _written_before(dest: Path) -> set[str] | None:
    """What the earlier export in ``dest`` wrote, from its manifest (None: no manifest)."""
    try:
        data = json.loads((dest / MANIFEST).read_text(encoding="utf-8"))
        files = data["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return {f for f in files if isinstance(f, str)} | {MANIFEST}


def _kept_files(dest: Path, new: list[str]) -> list[str]:
    """The files in ``dest`` an earlier export did not write: they go into the new folder.

    Raises OutputError (nothing changed yet) when the new export writes one of them."""
    if not dest.is_dir():
        return []
    ours = _written_before(dest)
    new_set = set(new)
    if ours is None:  # an export from before the manifest: what the new one writes is ours
        ours = new_set
    kept = [f for f in _listing(dest) if f not in ours]
    new_dirs = {p.as_posix() + "/" for f in new for p in Path(f).parents if str(p) != "."}
    for f in kept:
        parents = {p.as_posix() for p in Path(f.rstrip("/")).parents if str(p) != "."}
        if f in new_set or f.rstrip("/") in new_set or parents & new_set or f + "/" in new_dirs:
            raise OutputError(
                f"{_DEST}: the export writes {f.rstrip('/')!r}, and the one in {str(dest)!r} is a "
                "file tonekit did not write; move or rename it (nothing was changed)"
            )
    return kept


def _swap_in(tmp: Path, dest: Path, kept: list[str]) -> None:
    """Put the written folder ``tmp`` in the place of ``dest``, carrying ``kept`` (the user's
    files) over from the earlier folder. Run with signals deferred: the two renames and
    the moves are one step."""
    if not dest.exists():
        tmp.rename(dest)
        forget_temp_dir(tmp)
        return
    old = dest.with_name(f".{dest.name}.tonekit-old-{tmp.name.rsplit('-', 1)[-1]}")
    dest.rename(old)
    try:
        tmp.rename(dest)
    except OSError:
        old.rename(dest)
        raise
    forget_temp_dir(tmp)
    for rel in kept:
        try:
            if rel.endswith("/"):
                (dest / rel).mkdir(parents=True, exist_ok=True)
                continue
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            os.rename(old / rel, dest / rel)
        except OSError as exc:
            raise OutputError(
                f"{_DEST}: could not carry {rel!r} over into the new export ({exc.strerror}); "
                f"the earlier export, with it, is in {str(old)!r}"
            ) from None
    shutil.rmtree(old)


def _write_manifest(folder: Path, target: str) -> list[str]:
    files = _listing(folder)
    data = {"tonekit": tonekit.__version__, "target": target, "files": files}
    (folder / MANIFEST).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    return files


def _scene_inputs(scene) -> dict[str, object]:
    """The files an export reads (they may not lie inside its folder), by their key."""
    if isinstance(scene, LoadedScene):
        spec = scene.spec
        out: dict[str, object] = {"SCENE": spec.path}
        for obj in spec.objects:
            key = f"objects[{obj.index}]"
            out[f"{key}.model"] = obj.model
            presets = [(f"{key}.preset", obj.preset)]
            presets += [(f"{key}.materials.{m.name}.preset", m.preset) for m in obj.materials]
            for where, preset in presets:
                out[where] = getattr(preset, "path", None)
                out[f"{where} (texture.file)"] = preset.texture.get("file")
        return out
    preset = scene.preset
    return {
        "model": scene.model,
        "preset": getattr(preset, "path", None),
        "texture.file": preset.texture.get("file") if preset.texture else None,
    }


def export_scene(
    scene, dest, *, target: str, three_url: str | None = None, bundle_three: bool = False
) -> Path:
    """Write the export of a :class:`tonekit.scene.Scene` (a preset on a model) or a
    :class:`tonekit.scenes.LoadedScene` (a scene file's objects, loaded) for ``target``
    into ``dest``.

    ``three_url`` / ``bundle_three`` (three.js only): where the page's import map finds
    three.js (default: the pinned npm package on a CDN), or copy the cached npm install
    beside the page (offline). A previous export in ``dest`` is replaced (the files it
    wrote; any other file there is kept); any other non-empty folder is refused, and so
    is an input inside ``dest`` (:func:`check_export_dest`).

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
    content = content_of(scene)
    check_content(content, target)
    if target != "threejs" and (three_url is not None or bundle_three):
        raise ExportError("--three-url/--bundle-three", f"apply to --target threejs, not {target}")
    dest = check_export_dest(dest, inputs=_scene_inputs(scene))
    tmp = make_temp_dir(dest)
    try:
        kwargs = (
            {"three_url": three_url, "bundle_three": bundle_three} if target == "threejs" else {}
        )
        writer(content, tmp, **kwargs)
        kept = _kept_files(dest, _write_manifest(tmp, target))
        with deferred_signals():
            _swap_in(tmp, dest, kept)
    finally:
        if tmp.exists():
            discard_temp_dir(tmp)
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
    chosen = preset if isinstance(preset, Preset) else load_preset(preset or "default")
    if changes:
        chosen = chosen.override(changes)
    scene = load_scene(chosen, model=model, size=size, camera=camera, **view)
    return export_scene(scene, dest, target=target, three_url=three_url, bundle_three=bundle_three)


def export_scene_file(
    scene,
    dest,
    *,
    target: str,
    size=None,
    changes: dict | None = None,
    three_url: str | None = None,
    bundle_three: bool = False,
    max_memory=None,
    time: float = 0.0,
    camera: dict | None = None,
) -> Path:
    """Export a scene file (a path, or a :class:`tonekit.scenes.SceneFile`) for ``target``:
    every object with its own look (program, tone texture or art map, transform), the
    shadow passes of its plan, seen as ``tonekit render SCENE.toml`` sees it (``size``,
    ``changes``: :meth:`SceneFile.override` keys, ``time`` added to the tone-texture time,
    ``camera``: camera options that replace the scene's, eye, target, up, fov, near, far,
    view). See :func:`export_scene`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from tonekit.scenes import SceneFile
    >>> scene = SceneFile.from_text('''
    ... [[objects]]
    ... name = "ball"
    ... model = "builtin:sphere"
    ... preset = "classic_toon"
    ... [[objects]]
    ... name = "ground"
    ... model = "builtin:plane"
    ... rotate_deg = [-90.0, 0.0, 0.0]
    ... [[lights]]
    ... direction = [0.3, 1.0, 0.2]
    ... shadows = true
    ... ''')
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "web"
    >>> export_scene_file(scene, out, target="glsl", size=(64, 48)).name
    'web'
    >>> sorted(p.name for p in (out / "glsl" / "330").iterdir() if p.suffix == ".frag")
    ['look.ball.frag', 'look.ground.frag', 'output.frag', 'shadow.frag']
    """
    spec = scene if isinstance(scene, SceneFile) else load_scene_file(scene)
    if changes:
        spec = spec.override(changes)
    view = {k: v for k, v in (camera or {}).items() if v is not None}
    loaded = spec.load(size=size, max_memory=max_memory, time=time, **view)
    return export_scene(loaded, dest, target=target, three_url=three_url, bundle_three=bundle_three)
