"""The studio's HTTP API: one handler a route, and the table that maps paths to them.

Each handler reads what it shares with the others (the workspace, the worker pools, the
texture service) from the app's :class:`~tonekit.studio.app.Studio`
(``request.app.state.studio``). The three requests that draw a view (``/api/look/render``,
``/api/look/export``, ``/api/export``) turn "state + camera + size" into a scene with one
helper, :func:`view_request` and :meth:`ViewRequest.scene`. The API is documented in the
README ("Studio"); every refusal is an :class:`~tonekit.studio.errors.ApiError`.
"""

from __future__ import annotations

import json
import mimetypes
import re
import time
from dataclasses import dataclass
from pathlib import Path

from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from tonekit import __version__
from tonekit.core.params import Param
from tonekit.export import TARGET_NAMES
from tonekit.generators import TAM_LEVELS, generators_json

from . import looks, presets, scenes
from .errors import ApiError, bad, not_found
from .inputs import (
    MAX_RENDER_PIXELS,
    camera_options,
    check_keys,
    parse_body,
    refusal,
    size,
    texture_request,
)
from .looks import LookRequest

STATIC = Path(__file__).parent / "static"
#: The header that names a request's channel (see :mod:`.jobs`).
CHANNEL_HEADER = "x-tonekit-channel"
#: The header that carries an answer's warnings when its body is not JSON.
WARNINGS_HEADER = "X-Tonekit-Warnings"
_CHANNEL = re.compile(r"[A-Za-z0-9:_.-]{1,64}")
_EXPORT_KEY = re.compile(r"[0-9a-f]{24}")
TEXTURE_FORMATS = ("png", "tam_tiff")
#: The choices a request makes besides the state: described (and checked) like any parameter.
FORMAT = Param("format", "choice", "png", "file of a texture download", choices=TEXTURE_FORMATS)
TARGET = Param("target", "choice", "threejs", "export target of a download", choices=TARGET_NAMES)
#: Keys of a view request besides the state's: the view's size and camera.
VIEW_KEYS = ("size", "camera")
#: Keys of a scene request: the scene file, the edits of its objects' looks, the render's
#: size (``/api/scenes/render``), where to save it and whether to replace a file there
#: (``/api/scenes/save``).
SCENE_RENDER_KEYS = ("path", "looks", "size")
SCENE_SAVE_KEYS = ("path", "looks", "to", "overwrite")
_MEDIA = {".glb": "model/gltf-binary", ".js": "text/javascript", ".mjs": "text/javascript"}


# ----------------------------------------------------------------------- helpers
def _studio(request: Request):
    return request.app.state.studio


def _channel(request: Request, view: str) -> str | None:
    """The request's channel for ``view`` (None: the request has none, or a bad one)."""
    value = request.headers.get(CHANNEL_HEADER)
    if value is None or not _CHANNEL.fullmatch(value):
        return None
    return f"{view}:{value}"


async def _body(request: Request) -> dict:
    return parse_body(await request.body())


def _pop(body: dict, key: str, default=None):
    return body.pop(key) if key in body else default


def _take(body: dict, param: Param):
    """``param``'s value taken out of ``body`` (its default when absent), checked (422)."""
    value = _pop(body, param.name, param.default)
    return param.check(value, error=refusal(value))


def _warnings(notes) -> dict:
    """The ``X-Tonekit-Warnings`` header of an answer that is not JSON (a PNG, a zip): what
    the work dropped (a model texture outside the workspace, say), a JSON list of lines,
    ASCII-escaped so any text fits a header."""
    return {WARNINGS_HEADER: json.dumps(list(notes))} if notes else {}


def _png(data: bytes, started: float, notes=()) -> Response:
    ms = f"{(time.perf_counter() - started) * 1000:.1f}"
    return Response(
        data,
        media_type="image/png",
        headers={"Cache-Control": "no-store", "X-Tonekit-Server-Ms": ms, **_warnings(notes)},
    )


def _attachment(data: bytes, name: str, media_type: str, notes=()) -> Response:
    return Response(
        data,
        media_type=media_type,
        headers={"Content-Disposition": f'attachment; filename="{name}"', **_warnings(notes)},
    )


def _media(path: Path) -> str:
    return _MEDIA.get(path.suffix.lower()) or mimetypes.guess_type(path.name)[0] or "text/plain"


def _immutable() -> dict:
    return {"Cache-Control": "public, max-age=86400"}  # a pinned version: it never changes


@dataclass(frozen=True)
class ViewRequest:
    """A state drawn at a view: the validated :class:`~tonekit.studio.looks.LookRequest`,
    the view's ``size`` (width, height) and its ``camera`` (scene camera options)."""

    look: LookRequest
    size: tuple[int, int]
    camera: dict

    def scene(self, studio):
        """``(scene, warnings)``: the :class:`tonekit.scene.Scene` of this view and what
        loading its model dropped (in a worker: it loads the model and makes the texture),
        after the memory budget agrees."""
        return looks.build_scene(
            self.look,
            size_wh=self.size,
            camera=self.camera,
            workspace=studio.workspace,
            max_memory=studio.max_memory,
        )

    def key(self, target: str) -> str:
        """A short hash of what an export of this view shows (same view, same folder)."""
        return looks.export_key(self.look, size_wh=self.size, camera=self.camera, target=target)


def view_request(body: dict, *, workspace) -> ViewRequest:
    """The :class:`ViewRequest` of a body: a state, ``size`` and ``camera``."""
    return ViewRequest(
        looks.look_request(body, workspace=workspace, extra=VIEW_KEYS),
        looks.render_size(body),
        camera_options(body.get("camera")),
    )


# ---------------------------------------------------------------------- handlers
async def index(request: Request):
    return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-cache"})


async def info(request: Request):
    studio = _studio(request)
    try:
        studio.three()
        three = True
    except ApiError:
        three = False
    return JSONResponse(
        {"version": __version__, "workspace": str(studio.workspace.root), "three": three}
    )


async def generators_list(request: Request):
    return JSONResponse(generators_json())


async def look_fields(request: Request):
    return JSONResponse(looks.look_fields_json())


async def models(request: Request):
    return JSONResponse(looks.models_json(_studio(request).workspace))


async def texture(request: Request):
    started = time.perf_counter()
    studio = _studio(request)
    req = texture_request(await _body(request))
    studio.textures.check_budget(req)  # refused before it waits for a worker
    data = await studio.pool.run(
        lambda: studio.textures.preview(req), channel=_channel(request, "texture")
    )
    return _png(data, started)


async def texture_report(request: Request):
    studio = _studio(request)
    req = texture_request(await _body(request))
    studio.textures.check_budget(req)
    result = await studio.pool.run(
        lambda: studio.textures.report(req), channel=_channel(request, "report")
    )
    return JSONResponse(result, headers={"Cache-Control": "no-store"})


async def texture_download(request: Request):
    studio = _studio(request)
    body = await _body(request)
    fmt = _take(body, FORMAT)
    if fmt == "tam_tiff" and body.get("tam_levels") is None:
        body["tam_levels"] = TAM_LEVELS.default  # as tonekit texture --tam and make_tam
    req = texture_request(body)
    studio.textures.check_budget(req)
    scratch = studio.workspace.scratch("tmp")
    data, name = await studio.pool.run(
        lambda: studio.textures.download(req, fmt=fmt, scratch=scratch)
    )
    return _attachment(data, name, "image/png" if fmt == "png" else "image/tiff")


async def look_render(request: Request):
    started = time.perf_counter()
    studio = _studio(request)
    view = view_request(await _body(request), workspace=studio.workspace)

    def work(renderer):
        scene, notes = view.scene(studio)
        return looks.render_png(renderer, scene), notes

    data, notes = await studio.gl.render(view.size, work, channel=_channel(request, "render"))
    return _png(data, started, notes)


async def look_export(request: Request):
    studio = _studio(request)
    ws = studio.workspace
    view = view_request(await _body(request), workspace=ws)
    key = view.key("threejs")

    def work():
        if looks.existing_export(workspace=ws, key=key) is not None:
            return []  # the same state again (an undo, a preset reopened): already written
        scene, notes = view.scene(studio)
        looks.view_export(scene, workspace=ws, key=key)
        return notes

    studio.three()  # the page cannot load without it: say so before the work
    notes = await studio.pool.run(work, channel=_channel(request, "export"))
    url = f"/exports/{key}/index.html?interactive=1"
    return JSONResponse({"key": key, "url": url, "warnings": notes})


async def export_download(request: Request):
    studio = _studio(request)
    body = await _body(request)
    target = _take(body, TARGET)
    view = view_request(body, workspace=studio.workspace)

    def work():
        scene, notes = view.scene(studio)
        return looks.export_zip(scene, workspace=studio.workspace, target=target), notes

    try:
        data, notes = await studio.pool.run(work)
    except ImportError as exc:  # a target whose writer this tonekit does not have
        raise ApiError(501, f"target: {target} export is not available: {exc}") from None
    return _attachment(data, f"tonekit_{target}.zip", "application/zip", notes)


async def presets_list(request: Request):
    return JSONResponse(presets.listing(_studio(request).workspace))


async def preset_read(request: Request):
    ws = _studio(request).workspace
    name = request.path_params["name"]
    source = request.query_params.get("source")
    if source is not None:
        if source not in presets.SOURCES:
            raise bad("source", f"source: expected shipped or workspace, got {source!r}", source)
        name = f"{source}:{name}"
    preset, where = presets.find(ws, name, param="name")
    return JSONResponse(
        {
            "name": preset.name,
            "source": where,
            "toml": preset.source,
            "state": presets.state(preset, workspace=ws, source=where),
        }
    )


async def preset_save(request: Request):
    studio = _studio(request)
    ws = studio.workspace
    name = request.path_params["name"]
    ws.preset_file(name, param="name")  # a bad name is refused before anything else
    body = await _body(request)
    summary = _pop(body, "summary")
    overwrite = _pop(body, "overwrite", False)
    if not isinstance(overwrite, bool):
        raise bad("overwrite", f"overwrite: expected true or false, got {overwrite!r}", overwrite)
    req = looks.look_request(body, workspace=ws, extra=VIEW_KEYS)
    preset = req.preset
    if summary is not None:
        if not isinstance(summary, str) or not 0 < len(summary) <= 300:
            raise bad("summary", "summary: expected one line of at most 300 characters", summary)
        preset = preset.override({"preset.summary": " ".join(summary.split())})
    path, text = await studio.pool.run(
        lambda: presets.save(ws, name, preset, base=req.base, overwrite=overwrite)
    )
    return JSONResponse(
        {"name": name, "source": "workspace", "path": ws.relative(path), "toml": text},
        status_code=201,
    )


async def scenes_list(request: Request):
    return JSONResponse({"scenes": scenes.listing(_studio(request).workspace)})


async def scene_read(request: Request):
    studio = _studio(request)
    rel = request.path_params["path"]
    described = await studio.pool.run(
        lambda: scenes.describe(scenes.open_scene(studio.workspace, rel))
    )
    return JSONResponse(described, headers={"Cache-Control": "no-store"})


async def scene_render(request: Request):
    started = time.perf_counter()
    studio = _studio(request)
    body = await _body(request)
    check_keys(body, SCENE_RENDER_KEYS)

    def edit():
        scene = scenes.open_scene(studio.workspace, body.get("path"))
        return scene, scenes.edited(scene, body.get("looks"))

    scene, spec = await studio.pool.run(edit)
    size_wh = size(body.get("size"), default=spec.render.size, max_pixels=MAX_RENDER_PIXELS)
    scenes.check_render_budget(spec, size_wh, max_memory=studio.max_memory)
    edits = scenes.edits_of(spec, body.get("looks"))

    def work(renderer):
        return scenes.render_png(
            renderer, spec, size_wh=size_wh, max_memory=studio.max_memory, edits=edits
        )

    data, notes = await studio.gl.render(size_wh, work, channel=_channel(request, "scene"))
    return _png(data, started, notes)


async def scene_export(request: Request):
    studio = _studio(request)
    ws = studio.workspace
    body = await _body(request)
    check_keys(body, SCENE_RENDER_KEYS)
    studio.three()  # the page cannot load without it: say so before the work

    def work():
        scene = scenes.open_scene(ws, body.get("path"))
        spec = scenes.edited(scene, body.get("looks"))
        size_wh = size(body.get("size"), default=spec.render.size, max_pixels=MAX_RENDER_PIXELS)
        scenes.check_render_budget(spec, size_wh, max_memory=studio.max_memory)
        edits = scenes.edits_of(spec, body.get("looks"))
        return scenes.view_export(
            spec, workspace=ws, size_wh=size_wh, max_memory=studio.max_memory, edits=edits
        )

    key, notes = await studio.pool.run(work, channel=_channel(request, "scene-export"))
    url = f"/exports/{key}/index.html?interactive=1"
    return JSONResponse({"key": key, "url": url, "warnings": notes})


async def scene_save(request: Request):
    studio = _studio(request)
    ws = studio.workspace
    body = await _body(request)
    check_keys(body, SCENE_SAVE_KEYS)

    def work():
        scene = scenes.open_scene(ws, body.get("path"))
        spec = scenes.edited(scene, body.get("looks"))
        return scenes.save(
            ws, scene, spec, to=body.get("to"), overwrite=body.get("overwrite", False)
        )

    return JSONResponse(await studio.pool.run(work))


async def three_file(request: Request):
    root, files = _studio(request).three()
    rel = request.path_params["path"]
    if rel not in files:  # only the module files the pages import
        raise not_found("path", f"three: not one of the served files: {rel!r}", rel)
    path = root / rel
    return FileResponse(path, media_type=_media(path), headers=_immutable())


async def export_file(request: Request):
    ws = _studio(request).workspace
    key, rel = request.path_params["key"], request.path_params["path"]
    if not _EXPORT_KEY.fullmatch(key):
        raise not_found("key", f"exports: no export {key!r}", key)
    folder = ws.cache_dir / "exports" / key
    path = ws.resolve(f".studio/exports/{key}/{rel}", param="path")
    if not path.is_relative_to(folder.resolve()) or not path.is_file():
        raise not_found("path", f"exports: no file {rel!r} in export {key}", rel)
    return FileResponse(path, media_type=_media(path))


#: Every route of the app, in the order Starlette matches them.
ROUTES = [
    Route("/", index),
    Route("/api/info", info),
    Route("/api/generators", generators_list),
    Route("/api/look/fields", look_fields),
    Route("/api/models", models),
    Route("/api/texture", texture, methods=["POST"]),
    Route("/api/texture/report", texture_report, methods=["POST"]),
    Route("/api/texture/download", texture_download, methods=["POST"]),
    Route("/api/look/render", look_render, methods=["POST"]),
    Route("/api/look/export", look_export, methods=["POST"]),
    Route("/api/export", export_download, methods=["POST"]),
    Route("/api/presets", presets_list),
    Route("/api/presets/{name:path}", preset_read, methods=["GET"]),
    Route("/api/presets/{name:path}", preset_save, methods=["POST"]),
    Route("/api/scenes", scenes_list),
    Route("/api/scenes/render", scene_render, methods=["POST"]),
    Route("/api/scenes/export", scene_export, methods=["POST"]),
    Route("/api/scenes/save", scene_save, methods=["POST"]),
    Route("/api/scenes/{path:path}", scene_read, methods=["GET"]),
    Route("/three/{path:path}", three_file),
    Route("/exports/{key}/{path:path}", export_file),
    Mount("/static", StaticFiles(directory=STATIC), name="static"),
]
