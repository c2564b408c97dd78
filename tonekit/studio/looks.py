"""The look on a model: the Look table as JSON, tonekit's own render of a view, and exports.

A *look request* is the studio's state: a base preset (``preset``, default ``default``) and
the tables that replace its own (``texture``, ``look``, ``lights``), on a ``model``
(``builtin:NAME`` or a file in the workspace). :func:`look_request` turns it into a
validated :class:`~tonekit.presets.Preset` (one :meth:`Preset.override`, the same path as
``tonekit render``'s options); the scene is :func:`tonekit.scene.load_scene`'s, so the
studio's render, ``tonekit render --preset`` and the exports frame and light it alike.
"""

from __future__ import annotations

import hashlib
import io as _pyio
import json
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tonekit import budget
from tonekit.errors import BudgetError, user_error_types
from tonekit.export import ExportError, export_scene
from tonekit.generators import ParameterError
from tonekit.presets import DATA_DIR, LIGHT_KEYS, PresetError
from tonekit.renderer import LookError
from tonekit.renderer.look import FIELD_RULES, LOOK_FIELDS, OUTLINE_FIELDS
from tonekit.renderer.mesh import MeshError
from tonekit.renderer.models import (
    SUPPORTED_EXTENSIONS,
    ModelPathError,
    builtin_names,
    collect_warnings,
)
from tonekit.renderer.sources import DETAIL_SOURCE_TABLE, SHAPE_TABLE, X_SOURCE_TABLE
from tonekit.scene import CameraOptionError, load_scene, render_scene
from tonekit.schema import unknown

from .errors import NO_VALUE, ApiError, bad, not_found, too_large
from .inputs import (
    LOOK_KEYS,
    MAX_RENDER_PIXELS,
    check_keys,
    look_changes,
    parameter_error,
    preset_error,
    size,
)
from .jobs import interruptible
from .presets import find
from .textures import png_bytes
from .workspace import Workspace, prune, touch

#: Export folders of the 3D view kept in ``.studio/exports`` (one per state shown).
KEEP_EXPORTS = 24
#: Size of a render when a request gives none (the CLI's ``--size`` default).
DEFAULT_RENDER_SIZE = (512, 512)


# ------------------------------------------------------------------ the Look table
def _field_json(f) -> dict:
    """A Look field as JSON: the descriptor's JSON form and the CLI option that sets it."""
    return {**f.to_json(), "option": f.option}


def look_fields_json() -> dict:
    """The Look table for the page's controls: every field
    (:data:`tonekit.renderer.look.LOOK_FIELDS`), the outline's, each source's doc and
    parameters (:mod:`tonekit.renderer.sources`), the cross-field rules
    (:data:`tonekit.renderer.look.FIELD_RULES`) and the keys of a preset's light table
    (``[[lights]]``), each in the descriptor's JSON form."""

    def table(sources):
        return {s.name: {"doc": s.doc, "params": [p.to_json() for p in s.params]} for s in sources}

    return {
        "fields": [_field_json(f) for f in LOOK_FIELDS],
        "outline": [_field_json(f) for f in OUTLINE_FIELDS],
        "rules": [rule.to_json() for rule in FIELD_RULES],
        "lights": [{**key.to_json(), "name": name} for name, key in LIGHT_KEYS.items()],
        "sources": {
            "x_source": table(X_SOURCE_TABLE),
            "detail_source": table(DETAIL_SOURCE_TABLE),
            "shape": table(SHAPE_TABLE),
        },
    }


def models_json(workspace: Workspace) -> dict:
    """The models a request may name: the built-ins and the model files of the workspace."""
    return {
        "builtin": [f"builtin:{n}" for n in builtin_names()],
        "workspace": workspace.model_files(SUPPORTED_EXTENSIONS),
        "extensions": list(SUPPORTED_EXTENSIONS),
    }


# ------------------------------------------------------------------ look requests
@dataclass(frozen=True)
class LookRequest:
    """A validated look request: the ``preset`` with every override applied, its ``base``
    name, and the ``model`` (``builtin:NAME`` or an absolute path inside the workspace)."""

    preset: Any
    base: str
    model: str
    changes: dict


def model_spec(value, *, workspace: Workspace) -> str:
    """``builtin:NAME`` (404 unknown) or a model file in the workspace (403 outside, 404
    missing, 422 not a model format) -> what :func:`tonekit.renderer.load_model` takes."""
    if not isinstance(value, str):
        raise bad(
            "model", f"model: expected builtin:NAME or a workspace path, got {value!r}", value
        )
    if value.startswith("builtin:"):
        name = value.removeprefix("builtin:")
        if name not in builtin_names():
            raise not_found("model", "model: " + unknown("built-in", name, builtin_names()), value)
        return value
    path = workspace.existing_file(value, param="model")
    if path.suffix.lower() not in SUPPORTED_EXTENSIONS:
        raise bad(
            "model",
            f"model: {value!r} is not a model file ({' '.join(SUPPORTED_EXTENSIONS)})",
            value,
        )
    return str(path)


def look_request(body: dict, *, workspace: Workspace, extra=()) -> LookRequest:
    """The :class:`LookRequest` of a body ``{preset, texture, look, lights, model, ...}``
    (``extra``: the endpoint's own keys)."""
    check_keys(body, (*LOOK_KEYS, *extra))
    base_name = body.get("preset") or "default"
    base, source = find(workspace, base_name, param="preset")
    changes, sent = look_changes(body)
    if body.get("model") is not None:
        changes["preset.model"] = model_spec(body["model"], workspace=workspace)
    try:
        preset = base.override(changes) if changes else base
    except PresetError as exc:
        raise preset_error(exc, sent=sent) from None
    confine_paths(preset, workspace=workspace, shipped=source == "shipped")
    return LookRequest(preset, str(base_name), preset.model, changes)


def confine_paths(preset, *, workspace: Workspace, shipped: bool) -> None:
    """403 for a file the preset reads (its model, its texture file) outside the workspace.

    A workspace preset is a file anyone who can write the workspace wrote: its paths may
    name any file (``texture.file = "/home/me/.ssh/id_rsa.png"``), and the studio would
    send it back in a render or an export. A shipped preset's own files are tonekit's.
    """
    allowed = [workspace.root, *([DATA_DIR.resolve()] if shipped else [])]
    for param, value, fix in (
        ("model", preset.model, "send a model"),
        ("texture.file", preset.texture["file"], "send a texture generator"),
    ):
        if value is None or value.startswith("builtin:"):
            continue
        real = Path(value).resolve()
        if not any(real.is_relative_to(folder) for folder in allowed):
            raise ApiError(
                403,
                f"{param}: the preset's {param} {value!r} is outside the workspace; {fix}",
                param=param,
            )


def _user_error(exc: Exception, *, sent: dict) -> ApiError:
    """422 for a user error raised while building a scene, naming its field when known."""
    if isinstance(exc, BudgetError):
        return too_large("size", str(exc))
    if isinstance(exc, PresetError):
        return preset_error(exc, sent=sent)
    if isinstance(exc, LookError):
        key = f"look.{exc.field}"
        return bad(key, f"{key}: {exc.reason}", sent.get(key, NO_VALUE))
    if isinstance(exc, ParameterError):
        return parameter_error(exc, sent={}, prefix="texture.params.")
    if isinstance(exc, ModelPathError):
        return ApiError(403, f"model: {exc}", param="model")
    if isinstance(exc, MeshError):
        return bad("model", f"model: {exc}")
    if isinstance(exc, CameraOptionError):
        return bad("camera", str(exc).replace("--eye/--target/--up/--fov/--near/--far", "camera"))
    if isinstance(exc, ExportError):
        return bad(exc.key, str(exc))
    return bad(None, str(exc))


def build_scene(req: LookRequest, *, size_wh, camera: dict, workspace: Workspace, max_memory=None):
    """``(scene, warnings)``: the :class:`tonekit.scene.Scene` of ``req`` at ``size_wh``,
    after the memory budget agrees (413), and what loading its model dropped (a texture
    outside the workspace, a missing one: the model loader's warnings, one line each).
    The model reads no file outside the workspace (``load_model(root=...)``: a buffer
    outside is 403). Runs in a worker (it loads the model and makes the texture)."""
    preset = req.preset
    t = preset.texture
    try:
        if t["generator"] is not None:
            frames = t["frames"] or None
            budget.check_memory(
                budget.texture_bytes(t["shape"], frames=frames)
                + budget.render_bytes(size_wh, samples=preset.look().samples),
                what=f"render of {size_wh[0]}x{size_wh[1]} with a {t['generator']} texture",
                limit=max_memory,
                option="tonekit studio --max-memory",
            )
        # Loading the model and making the texture: pure computation (and reads), stopped
        # when the client leaves; what the GL thread does next is not.
        with collect_warnings() as notes, interruptible():
            scene = load_scene(
                preset, model=req.model, size=size_wh, model_root=workspace.root, **camera
            )
        return scene, notes
    except user_error_types() as exc:
        raise _user_error(exc, sent={}) from None


def render_png(renderer, scene) -> bytes:
    """tonekit's render of ``scene`` (first frame) as PNG bytes; runs in the GL thread."""
    return png_bytes(render_scene(renderer, scene).color)


def render_size(body: dict) -> tuple[int, int]:
    return size(body.get("size"), default=DEFAULT_RENDER_SIZE, max_pixels=MAX_RENDER_PIXELS)


# ------------------------------------------------------------------------ exports
def export_key(req: LookRequest, *, size_wh, camera: dict, target: str) -> str:
    """A short hash of what an export shows: same state, same folder."""
    text = json.dumps(
        [req.preset.to_dict(), req.model, list(size_wh), camera, target],
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def export_to(scene, dest: Path, *, target: str, **options) -> Path:
    """Write ``scene``'s export for ``target`` into ``dest`` (``options``: three.js's
    ``three_url`` or ``bundle_three``), by :func:`tonekit.export.export_scene`."""
    try:
        return export_scene(scene, dest, target=target, **options)
    except user_error_types() as exc:
        raise _user_error(exc, sent={}) from None


def existing_export(*, workspace: Workspace, key: str) -> Path | None:
    """The 3D view's export ``KEY`` when it was made already (marked as just used)."""
    dest = workspace.scratch("exports") / key
    if not (dest / "index.html").is_file():
        return None
    touch(dest)
    return dest


def view_export(scene, *, workspace: Workspace, key: str) -> Path:
    """The three.js export of the 3D view in ``.studio/exports/KEY/`` (the oldest beyond
    :data:`KEEP_EXPORTS` are removed). Runs in a worker."""
    folder = workspace.scratch("exports")
    dest = folder / key
    export_to(scene, dest, target="threejs", three_url="/three/")
    prune(folder, keep=KEEP_EXPORTS)
    return dest


def export_zip(scene, *, workspace: Workspace, target: str) -> bytes:
    """A zip of ``scene``'s export for ``target`` (for a download; three.js bundled so the
    folder works offline). Runs in a worker."""
    with tempfile.TemporaryDirectory(dir=workspace.scratch("tmp")) as tmp:
        dest = Path(tmp) / f"tonekit_{target}"
        export_to(
            scene, dest, target=target, **({"bundle_three": True} if target == "threejs" else {})
        )
        buf = _pyio.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for path in sorted(dest.rglob("*")):
                if path.is_file():
                    info = zipfile.ZipInfo(str(path.relative_to(dest.parent)))
                    info.date_time = (1980, 1, 1, 0, 0, 0)  # same state, same bytes
                    info.compress_type = zipfile.ZIP_DEFLATED
                    zf.writestr(info, path.read_bytes())
        return buf.getvalue()
