"""The studio's ASGI app: routes, guards and the page.

:func:`create_app` makes a Starlette app for one workspace. The HTTP API (README,
"Studio") is what the page uses and what the tests call; every refusal is JSON
``{"error", "param"[, "value"]}`` (:mod:`.errors`). Guards, outermost first:

- the ``Host`` header must name this server (a web page elsewhere cannot reach it by DNS
  rebinding);
- a POST must be ``application/json`` (415) and, when the browser says where it comes
  from (``Origin``), come from this server (403): no other site can post a form to it;
- a body is read whole up to ``max_body`` bytes, refused with 413 beyond (the
  ``Content-Length`` is checked before anything is read).
"""

from __future__ import annotations

import contextlib
import logging
import mimetypes
import re
import time
from pathlib import Path

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from tonekit.export import TARGET_NAMES

from . import looks, presets
from .errors import ApiError, bad, not_found
from .inputs import camera_options, parse_body, texture_request
from .jobs import Busy, GLWorker, Pool, Superseded
from .textures import Textures
from .workspace import Workspace

log = logging.getLogger("tonekit.studio")

STATIC = Path(__file__).parent / "static"
#: Largest request body (bytes): a state with every parameter is a few KiB.
MAX_BODY = 256 * 1024
#: The header that names a request's channel (see :mod:`.jobs`).
CHANNEL_HEADER = "x-tonekit-channel"
_CHANNEL = re.compile(r"[A-Za-z0-9:_.-]{1,64}")
_EXPORT_KEY = re.compile(r"[0-9a-f]{24}")
TEXTURE_FORMATS = ("png", "tam_tiff")
_MEDIA = {".glb": "model/gltf-binary", ".js": "text/javascript", ".mjs": "text/javascript"}


# ------------------------------------------------------------------------ guards
def _json_error(status: int, message: str, param: str | None = None) -> Response:
    return JSONResponse({"error": message, "param": param}, status_code=status)


class Guard:
    """POST bodies: JSON only, from this origin only, at most ``max_body`` bytes (ASGI)."""

    def __init__(self, app, *, max_body: int):
        self.app = app
        self.max_body = max_body

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["method"] in ("GET", "HEAD"):
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1"): v.decode("latin-1") for k, v in scope["headers"]}
        refusal = self._refusal(headers)
        if refusal is not None:
            await refusal(scope, receive, send)
            return
        body, more = b"", True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return  # the client went away before its body arrived: nobody to answer
            body += message.get("body", b"")
            more = message.get("more_body", False)
            if len(body) > self.max_body:
                await self._too_large()(scope, receive, send)
                return
        sent = False

        async def replay():
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()  # after the body: the disconnect, when it comes

        await self.app(scope, replay, send)

    def _too_large(self) -> Response:
        return _json_error(413, f"body: larger than the limit of {self.max_body} bytes", "body")

    def _refusal(self, headers: dict) -> Response | None:
        length = headers.get("content-length")
        if length is not None and (not length.isdigit() or int(length) > self.max_body):
            return self._too_large()
        kind = headers.get("content-type", "").split(";")[0].strip().lower()
        if kind != "application/json":
            return _json_error(415, f"body: expected application/json, got {kind!r}", "body")
        origin = headers.get("origin")
        host = headers.get("host", "")
        if origin is not None and origin.split("://", 1)[-1] != host:
            return _json_error(403, f"origin {origin!r} is not this server ({host})", "origin")
        return None


# -------------------------------------------------------------------------- app
class Studio:
    """What the routes share: the workspace, the worker pools and the texture service."""

    def __init__(self, workspace: Workspace, *, max_memory, texture_workers: int):
        self.workspace = workspace
        self.max_memory = max_memory
        self.pool = Pool(workers=texture_workers, name="tonekit-studio")
        self.gl = GLWorker()
        self.textures = Textures(max_memory=max_memory)
        self._three: tuple[Path, frozenset[str]] | None = None

    def three(self) -> tuple[Path, frozenset[str]]:
        """The cached three.js package and the files of it the pages load (404 while it is
        not installed): only those are served."""
        from tonekit.three_cache import ThreeError, page_files, three_dir

        if self._three is None:
            try:
                root = three_dir(install=False)
                self._three = (root, frozenset(page_files(root)))
            except ThreeError as exc:
                raise not_found("three", str(exc)) from None
        return self._three

    def close(self) -> None:
        self.gl.shutdown()
        self.pool.shutdown()


def _channel(request: Request, view: str) -> str | None:
    """The request's channel for ``view`` (None: the request has none, or a bad one)."""
    value = request.headers.get(CHANNEL_HEADER)
    if value is None or not _CHANNEL.fullmatch(value):
        return None
    return f"{view}:{value}"


async def _body(request: Request) -> dict:
    return parse_body(await request.body())


def _png(data: bytes, started: float) -> Response:
    ms = f"{(time.perf_counter() - started) * 1000:.1f}"
    return Response(
        data,
        media_type="image/png",
        headers={"Cache-Control": "no-store", "X-Tonekit-Server-Ms": ms},
    )


def _attachment(data: bytes, name: str, media_type: str) -> Response:
    return Response(
        data,
        media_type=media_type,
        headers={"Content-Disposition": f'attachment; filename="{name}"'},
    )


def _pop(body: dict, key: str, default=None):
    return body.pop(key) if key in body else default


def _routes(studio: Studio) -> list:
    ws = studio.workspace

    async def index(request: Request):
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-cache"})

    async def info(request: Request):
        from tonekit import __version__

        try:
            studio.three()
            three = True
        except ApiError:
            three = False
        return JSONResponse(
            {"version": __version__, "workspace": str(ws.root), "three": three},
        )

    async def generators_list(request: Request):
        from tonekit.generators import generators_json

        return JSONResponse(generators_json())

    async def look_fields(request: Request):
        return JSONResponse(looks.look_fields_json())

    async def models(request: Request):
        return JSONResponse(looks.models_json(ws))

    async def texture(request: Request):
        started = time.perf_counter()
        req = texture_request(await _body(request))
        studio.textures.check_budget(req)  # refused before it waits for a worker
        data = await studio.pool.run(
            lambda: studio.textures.preview(req), channel=_channel(request, "texture")
        )
        return _png(data, started)

    async def texture_report(request: Request):
        req = texture_request(await _body(request))
        studio.textures.check_budget(req)
        result = await studio.pool.run(
            lambda: studio.textures.report(req), channel=_channel(request, "report")
        )
        return JSONResponse(result, headers={"Cache-Control": "no-store"})

    async def texture_download(request: Request):
        body = await _body(request)
        fmt = _pop(body, "format", "png")
        if fmt not in TEXTURE_FORMATS:
            raise bad("format", f"format: expected one of {', '.join(TEXTURE_FORMATS)}", fmt)
        if fmt == "tam_tiff" and body.get("tam_levels") is None:
            body["tam_levels"] = 6  # tonekit texture --tam's usual level count
        req = texture_request(body)
        studio.textures.check_budget(req)
        data, name = await studio.pool.run(
            lambda: studio.textures.download(req, fmt=fmt, scratch=ws.scratch("tmp"))
        )
        return _attachment(data, name, "image/png" if fmt == "png" else "image/tiff")

    async def look_render(request: Request):
        started = time.perf_counter()
        body = await _body(request)
        req = looks.look_request(body, workspace=ws, extra=("size", "camera"))
        wh = looks.render_size(body)
        cam = camera_options(body.get("camera"))

        def work(renderer):
            scene = looks.build_scene(req, size_wh=wh, camera=cam, max_memory=studio.max_memory)
            return looks.render_png(renderer, scene)

        data = await studio.gl.render(wh, work, channel=_channel(request, "render"))
        return _png(data, started)

    async def look_export(request: Request):
        body = await _body(request)
        req = looks.look_request(body, workspace=ws, extra=("size", "camera"))
        wh = looks.render_size(body)
        cam = camera_options(body.get("camera"))
        key = looks.export_key(req, size_wh=wh, camera=cam, target="threejs")

        def work():
            if looks.existing_export(workspace=ws, key=key) is not None:
                return  # the same state again (an undo, a preset reopened): already written
            scene = looks.build_scene(req, size_wh=wh, camera=cam, max_memory=studio.max_memory)
            looks.view_export(scene, workspace=ws, key=key)

        studio.three()  # the page cannot load without it: say so before the work
        await studio.pool.run(work, channel=_channel(request, "export"))
        return JSONResponse({"key": key, "url": f"/exports/{key}/index.html?interactive=1"})

    async def export_download(request: Request):
        body = await _body(request)
        target = _pop(body, "target", "threejs")
        if target not in TARGET_NAMES:
            raise bad("target", f"target: expected one of {', '.join(TARGET_NAMES)}", target)
        req = looks.look_request(body, workspace=ws, extra=("size", "camera"))
        wh = looks.render_size(body)
        cam = camera_options(body.get("camera"))

        def work():
            scene = looks.build_scene(req, size_wh=wh, camera=cam, max_memory=studio.max_memory)
            return looks.export_zip(scene, workspace=ws, target=target)

        try:
            data = await studio.pool.run(work)
        except ImportError as exc:  # a target whose writer this tonekit does not have
            raise ApiError(501, f"target: {target} export is not available: {exc}") from None
        name = f"tonekit_{target}.zip"
        return _attachment(data, name, "application/zip")

    async def presets_list(request: Request):
        return JSONResponse(presets.listing(ws))

    async def preset_read(request: Request):
        name = request.path_params["name"]
        source = request.query_params.get("source")
        if source is not None:
            if source not in presets.SOURCES:
                raise bad("source", f"source: expected shipped or workspace, got {source!r}")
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
        name = request.path_params["name"]
        ws.preset_file(name, param="name")  # a bad name is refused before anything else
        body = await _body(request)
        summary = _pop(body, "summary")
        overwrite = _pop(body, "overwrite", False)
        if not isinstance(overwrite, bool):
            raise bad("overwrite", f"overwrite: expected true or false, got {overwrite!r}")
        req = looks.look_request(body, workspace=ws, extra=("size", "camera"))
        preset = req.preset
        if summary is not None:
            if not isinstance(summary, str) or not 0 < len(summary) <= 300:
                raise bad("summary", "summary: expected one line of at most 300 characters")
            preset = preset.override({"preset.summary": " ".join(summary.split())})
        path, text = await studio.pool.run(
            lambda: presets.save(ws, name, preset, base=req.base, overwrite=overwrite)
        )
        return JSONResponse(
            {"name": name, "source": "workspace", "path": ws.relative(path), "toml": text},
            status_code=201,
        )

    async def three_file(request: Request):
        root, files = studio.three()
        rel = request.path_params["path"]
        if rel not in files:  # only the module files the pages import
            raise not_found("path", f"three: not one of the served files: {rel!r}", rel)
        path = root / rel
        return FileResponse(path, media_type=_media(path), headers=_immutable())

    async def export_file(request: Request):
        key, rel = request.path_params["key"], request.path_params["path"]
        if not _EXPORT_KEY.fullmatch(key):
            raise not_found("key", f"exports: no export {key!r}", key)
        folder = ws.cache_dir / "exports" / key
        path = ws.resolve(f".studio/exports/{key}/{rel}", param="path")
        if not path.is_relative_to(folder.resolve()) or not path.is_file():
            raise not_found("path", f"exports: no file {rel!r} in export {key}", rel)
        return FileResponse(path, media_type=_media(path))

    return [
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
        Route("/three/{path:path}", three_file),
        Route("/exports/{key}/{path:path}", export_file),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]


def _media(path: Path) -> str:
    return _MEDIA.get(path.suffix.lower()) or mimetypes.guess_type(path.name)[0] or "text/plain"


def _immutable() -> dict:
    return {"Cache-Control": "public, max-age=86400"}  # a pinned version: it never changes


# ---------------------------------------------------------------- error answers
async def _api_error(request: Request, exc: ApiError) -> Response:
    return JSONResponse(exc.to_json(), status_code=exc.status)


async def _http_error(request: Request, exc: HTTPException) -> Response:
    # Starlette's own refusals (no such route, wrong method) in the API's JSON form too.
    return _json_error(exc.status_code, f"{request.url.path}: {exc.detail}")


async def _superseded(request: Request, exc: Superseded) -> Response:
    return _json_error(409, str(exc), "channel")


async def _busy(request: Request, exc: Busy) -> Response:
    return JSONResponse({"error": str(exc), "param": None}, status_code=503)


async def _user_error(request: Request, exc: Exception) -> Response:
    # A user error that no route named a field for (a rule deep in a library): still the
    # user's to fix, so 422 with its one-line message, not a 500.
    return _json_error(422, str(exc))


async def _server_error(request: Request, exc: Exception) -> Response:
    log.error("studio: %s %s failed", request.method, request.url.path, exc_info=exc)
    return _json_error(500, f"internal error: {type(exc).__name__}: {exc}")


def allowed_hosts(host: str) -> list[str]:
    """The ``Host`` names the app answers: loopback names, and the address it binds to
    (any, when it binds every interface: the user chose to serve the network)."""
    if host in ("0.0.0.0", "::", ""):
        return ["*"]
    return sorted({"127.0.0.1", "localhost", "::1", "[::1]", host})


def create_app(
    workspace,
    *,
    max_memory=None,
    host: str = "127.0.0.1",
    max_body: int = MAX_BODY,
    texture_workers: int | None = None,
) -> Starlette:
    """The studio app for ``workspace`` (a folder).

    Parameters
    ----------
    workspace : the folder the app reads and writes (presets, models, ``.studio/``).
    max_memory : the memory budget for each piece of work (:func:`tonekit.budget.max_memory`).
    host : the address the server binds to (for the ``Host`` check).
    max_body : largest request body in bytes.
    texture_workers : threads that make textures and exports (default: up to 4, one per CPU).
    """
    import os

    ws = workspace if isinstance(workspace, Workspace) else Workspace(workspace)
    workers = texture_workers or max(1, min(4, os.cpu_count() or 1))
    studio = Studio(ws, max_memory=max_memory, texture_workers=workers)

    @contextlib.asynccontextmanager
    async def lifespan(app):
        try:
            yield
        finally:
            studio.close()

    from tonekit.errors import user_error_types

    handlers = {
        ApiError: _api_error,
        HTTPException: _http_error,
        Superseded: _superseded,
        Busy: _busy,
    }
    handlers.update({t: _user_error for t in user_error_types()})
    handlers[Exception] = _server_error
    app = Starlette(
        routes=_routes(studio),
        middleware=[
            Middleware(TrustedHostMiddleware, allowed_hosts=allowed_hosts(host)),
            Middleware(Guard, max_body=max_body),
        ],
        exception_handlers=handlers,
        lifespan=lifespan,
    )
    app.state.studio = studio
    return app
