"""Scene files in the studio: open one from the workspace, edit its objects' looks, render
it, save it back.

A scene file (:mod:`tonekit.scenes`) is read with the workspace as its root, so every path
it names (models, preset files, their texture files, and the files a model names: MTL,
glTF buffers) must lie in the workspace: one outside is refused with 403
(:class:`tonekit.scenes.OutsideRootError`, the key that names it and the path as written).

An *edit* is the ``looks`` table of a request: object name -> the fields of its look that
the page sets (``{"teapot": {"alpha": "front", "samples": 8}}``). A field sent replaces the
object's own value (``[objects.look]`` in the file), ``null`` removes it (the preset's value
again), and a field equal to the preset's own value is not written, so a saved file holds
only what differs from each object's preset. The edited scene is checked by the scene
schema (the Look table's fields and rules, :data:`tonekit.renderer.look.FIELD_RULES`) like
a file: a bad value is 422 naming ``looks.NAME.FIELD``.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from tonekit import budget
from tonekit.errors import BudgetError, user_error_types
from tonekit.io import atomic_path
from tonekit.renderer.models import collect_warnings
from tonekit.scenes import OutsideRootError, SceneError, SceneFile

from . import looks
from .errors import NO_VALUE, ApiError, bad, forbidden, not_found, too_large
from .jobs import interruptible
from .textures import png_bytes
from .workspace import CACHE_DIR, PRESETS_DIR, Workspace

#: Largest scene file the studio reads (a scene is a few KiB).
MAX_SCENE_BYTES = 1024 * 1024
#: The suffix of a scene file.
SCENE_SUFFIX = ".toml"


@dataclass(frozen=True)
class OpenScene:
    """A scene file of the workspace, validated: ``rel`` (its path relative to the
    workspace), ``path`` (resolved) and ``spec`` (:class:`tonekit.scenes.SceneFile`, with
    the workspace as its root), ``text`` (the file as read)."""

    rel: str
    path: Path
    spec: SceneFile
    text: str


def scene_path(workspace: Workspace, value, *, param: str = "path") -> Path:
    """A path relative to the workspace naming a ``.toml`` file outside ``.studio`` (403 out
    of the workspace or into ``.studio``, 422 another suffix); it need not exist."""
    path = workspace.resolve(value, param=param)
    if path.suffix.lower() != SCENE_SUFFIX:
        raise bad(param, f"{param}: expected a scene file (.toml), got {value!r}", value)
    if path.is_relative_to(workspace.cache_dir.resolve()):
        raise forbidden(param, f"{param}: {CACHE_DIR}/ holds the studio's own files", value)
    return path


def open_scene(workspace: Workspace, value, *, param: str = "path") -> OpenScene:
    """The scene file ``value`` of the workspace, read and checked (404 missing, 413 over
    :data:`MAX_SCENE_BYTES`, 422 not a valid scene, 403 a path it names outside)."""
    path = scene_path(workspace, value, param=param)
    if not path.is_file():
        raise not_found(param, f"{param}: no such file in the workspace: {value!r}", value)
    size = path.stat().st_size
    if size > MAX_SCENE_BYTES:
        raise too_large(
            param, f"{param}: {value!r} is {size} bytes, larger than the studio reads", value
        )
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise bad(param, f"{param}: {value!r} is not UTF-8 text", value) from None
    spec = _checked(lambda: SceneFile.from_text(text, path=path, root=workspace.root), {})
    return OpenScene(workspace.relative(path) or str(value), path, spec, text)


def listing(workspace: Workspace) -> list[str]:
    """The scene files a request may open: the ``.toml`` files of the workspace (relative
    POSIX paths) outside ``presets/`` (saved presets) and hidden folders."""
    return workspace.scene_files()


# ------------------------------------------------------------------------ edits
def _index(spec: SceneFile) -> dict[str, int]:
    return {o.name: o.index for o in spec.objects}


def _comparable(value):
    """``value`` with numbers as floats and tuples as lists, for "equal to the preset's"."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, dict):
        return {k: _comparable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_comparable(v) for v in value]
    return repr(value)  # NonFinite and any other stranger: equal to nothing the preset has


def _base_looks(spec: SceneFile) -> dict[int, dict]:
    """Each object's preset look without the file's ``[objects.look]``: index -> fields."""
    data = spec.to_data()
    for obj in data["objects"]:
        obj.pop("look", None)
    plain = SceneFile.from_data(data, path=spec.path, root=spec.root, base=spec.base)
    return {o.index: o.preset.to_dict()["look"] for o in plain.objects}


def edits_of(spec: SceneFile, looks) -> dict:
    """The scene keys the edits ``looks`` set -> ``(object name, its look fields)``: which
    request field an error about a key came from (see :func:`scene_error`)."""
    index = _index(spec)
    if not isinstance(looks, dict):
        return {}
    return {f"objects[{index[n]}].look": (n, look) for n, look in looks.items() if n in index}


def edited(scene: OpenScene, looks) -> SceneFile:
    """``scene``'s file with the edits ``looks`` applied, checked again by the scene schema
    (404 an unknown object, 422 a bad value naming ``looks.NAME.FIELD``)."""
    if looks is None:
        return scene.spec
    if not isinstance(looks, dict):
        raise bad("looks", "looks: expected a table of object name -> look fields", looks)
    index = _index(scene.spec)
    for name, look in looks.items():
        if name not in index:
            raise not_found(
                "looks",
                f"looks: the scene has no object {name!r} (objects: {', '.join(index)})",
                name,
            )
        if not isinstance(look, dict):
            raise bad(f"looks.{name}", f"looks.{name}: expected a table of look fields", look)
    data = scene.spec.to_data()
    base = _base_looks(scene.spec)
    for name, look in looks.items():
        i = index[name]
        own = dict(data["objects"][i].get("look") or {})
        for field, value in look.items():
            if value is None:
                own.pop(field, None)
            else:
                own[field] = value
        preset = base[i]
        own = {
            k: v
            for k, v in own.items()
            if not (k in preset and _comparable(v) == _comparable(preset[k]))
        }
        if own:
            data["objects"][i]["look"] = own
        else:
            data["objects"][i].pop("look", None)
    spec = scene.spec
    return _checked(
        lambda: SceneFile.from_data(data, path=spec.path, root=spec.root, base=spec.base),
        edits_of(spec, looks),
    )


def _sent_value(edits: dict, key: str):
    """``(param, value)`` of a scene key set by an edit (``objects[1].look.alpha`` ->
    ``looks.ground.alpha`` and the value sent), or None when no edit set it."""
    for prefix, (name, look) in edits.items():
        if key == prefix or key.startswith(prefix + "."):
            rest = key[len(prefix) + 1 :].split(".") if key != prefix else []
            value = look
            for part in rest:
                value = value.get(part, NO_VALUE) if isinstance(value, dict) else NO_VALUE
            return ".".join([f"looks.{name}", *rest]), value
    return None


def scene_error(exc: SceneError, edits: dict) -> ApiError:
    """The API error of a :class:`~tonekit.scenes.SceneError`: 403 for a path outside the
    workspace (the key that names it, the path as written), else 422 naming the request's
    field (``looks.NAME.FIELD``) when an edit set the key, the file's key otherwise."""
    key = exc.key
    if isinstance(exc, OutsideRootError):
        return forbidden(key, f"{key}: {exc.path!r} is outside the workspace", exc.path)
    sent = _sent_value(edits, key) if key else None
    if sent is not None:
        param, value = sent
        return bad(param, f"{param}: {exc.reason}", value)
    if key is None:  # the file as a whole (not TOML, nested too deep): the request's path
        return bad("path", f"path: {exc}")
    return bad(key, f"{key}: {exc.reason}")


def _checked(build, edits: dict):
    try:
        return build()
    except SceneError as exc:
        raise scene_error(exc, edits) from None


# ----------------------------------------------------------------------- views
def describe(scene: OpenScene) -> dict:
    """What the page shows of an open scene: its path, summary, size, text and objects,
    each with its preset, its look (every field, as the look editor holds it), its own
    ``[objects.look]`` fields and its materials' names."""
    data = scene.spec.to_data()
    base = _base_looks(scene.spec)
    objects = []
    for obj, raw in zip(scene.spec.objects, data["objects"], strict=True):
        objects.append(
            {
                "index": obj.index,
                "name": obj.name,
                "model": raw["model"],
                "preset": raw["preset"] if "preset" in raw else obj.preset.name,
                "look": obj.preset.to_dict()["look"],
                "preset_look": base[obj.index],
                "own": raw.get("look") or {},
                "materials": [m.name for m in obj.materials],
            }
        )
    return {
        "path": scene.rel,
        "summary": scene.spec.summary,
        "size": list(scene.spec.render.size),
        "toml": scene.text,
        "objects": objects,
    }


def check_render_budget(spec: SceneFile, size_wh, *, max_memory) -> None:
    """413 when a render of ``spec`` at ``size_wh`` would not fit the memory budget (its
    textures are checked as they are made)."""
    try:
        budget.check_memory(
            budget.render_bytes(size_wh, samples=spec.render.samples),
            what=f"render of {size_wh[0]}x{size_wh[1]} with {spec.render.samples} samples",
            limit=max_memory,
            option="tonekit studio --max-memory",
        )
    except BudgetError as exc:
        raise too_large("size", str(exc)) from None


def _loaded(spec: SceneFile, *, size_wh, max_memory, edits: dict):
    """``(loaded, warnings)``: ``spec``'s models and textures loaded for a view at
    ``size_wh`` (stopped when the client leaves: pure computation and reads), and what
    loading its models dropped; a refusal as the API's error."""
    try:
        with collect_warnings() as notes, interruptible():
            loaded = spec.load(size=size_wh, max_memory=max_memory)
    except SceneError as exc:
        raise scene_error(exc, edits) from None
    except BudgetError as exc:
        raise too_large("size", str(exc)) from None
    except user_error_types() as exc:
        raise bad(None, str(exc)) from None
    return loaded, notes


def render_png(renderer, spec: SceneFile, *, size_wh, max_memory, edits: dict):
    """``(png, warnings)``: tonekit's render of the scene's first frame at ``size_wh``, as
    ``tonekit render SCENE.toml`` draws it (every object with its own look, its shadows),
    and what loading its models dropped. Runs in the GL thread."""
    loaded, notes = _loaded(spec, size_wh=size_wh, max_memory=max_memory, edits=edits)
    try:
        frame = loaded.render(renderer)
    except user_error_types() as exc:
        raise bad(None, str(exc)) from None
    return png_bytes(frame.color), notes


def export_key(spec: SceneFile, size_wh) -> str:
    """A short hash of what the 3D view's export of ``spec`` shows: same scene and edits,
    same folder."""
    text = json.dumps(
        ["scene", str(spec.path), spec.to_data(), list(size_wh)], sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def view_export(spec: SceneFile, *, workspace: Workspace, size_wh, max_memory, edits: dict):
    """``(key, warnings)``: the scene's three.js export for the 3D view in
    ``.studio/exports/KEY/`` (:func:`tonekit.studio.looks.view_export`: every object with
    its own material, the shadow passes), made unless it was already. Runs in a worker."""
    key = export_key(spec, size_wh)
    if looks.existing_export(workspace=workspace, key=key) is not None:
        return key, []
    loaded, notes = _loaded(spec, size_wh=size_wh, max_memory=max_memory, edits=edits)
    looks.view_export(loaded, workspace=workspace, key=key)
    return key, notes


def save(workspace: Workspace, scene: OpenScene, spec: SceneFile, *, to, overwrite) -> dict:
    """Write ``spec`` (``scene`` edited) to ``to`` (default: back to its own file),
    atomically, after its text is read back from there and checked by the scene schema
    with the workspace as its root (the paths it names are relative to the file: a copy in
    another folder must still find them). 409 when ``to`` is another file that exists and
    ``overwrite`` is not true. The file's comments are not kept: it is written from its
    data."""
    if not isinstance(overwrite, bool):
        raise bad("overwrite", f"overwrite: expected true or false, got {overwrite!r}", overwrite)
    dest = scene.path if to is None else scene_path(workspace, to, param="to")
    if to is not None and dest.is_relative_to(workspace.presets_dir.resolve()):
        raise bad("to", f"to: {PRESETS_DIR}/ holds the workspace's presets, not scenes", to)
    if dest != scene.path and dest.exists() and not overwrite:
        raise ApiError(
            409,
            f"to: the workspace has a file {to!r}; send overwrite: true to replace it",
            param="to",
            value=to,
        )
    text = spec.to_toml()
    try:
        SceneFile.from_text(text, path=dest, root=workspace.root)
    except SceneError as exc:
        if isinstance(exc, OutsideRootError):
            raise forbidden("to", f"to: saved there, {exc}", to) from None
        raise bad("to", f"to: the scene saved there would not load: {exc}", to) from None
    dest.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(dest) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return {"path": workspace.relative(dest), "toml": text}
