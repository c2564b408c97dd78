"""The studio's ASGI app: the guards, what the routes share, and the error answers.

:func:`create_app` makes a Starlette app for one workspace, serving the routes of
:mod:`.routes` (the HTTP API of the README, "Studio": what the page uses and what the tests
call); every refusal is JSON ``{"error", "param"[, "value"]}`` (:mod:`.errors`). Guards,
outermost first:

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
import os
from pathlib import Path

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response

from tonekit.errors import user_error_types
from tonekit.three_cache import ThreeError, page_files, three_dir

from .errors import ApiError, not_found
from .jobs import Busy, GLWorker, Pool, Superseded
from .routes import ROUTES
from .textures import Textures
from .workspace import Workspace

log = logging.getLogger("tonekit.studio")

#: Largest request body (bytes): a state with every parameter is a few KiB.
MAX_BODY = 256 * 1024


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
    """What the routes share (``app.state.studio``): the workspace, the memory budget, the
    worker pools and the texture service."""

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
    ws = workspace if isinstance(workspace, Workspace) else Workspace(workspace)
    workers = texture_workers or max(1, min(4, os.cpu_count() or 1))
    studio = Studio(ws, max_memory=max_memory, texture_workers=workers)

    @contextlib.asynccontextmanager
    async def lifespan(app):
        try:
            yield
        finally:
            studio.close()

    handlers = {
        ApiError: _api_error,
        HTTPException: _http_error,
        Superseded: _superseded,
        Busy: _busy,
    }
    handlers.update({t: _user_error for t in user_error_types()})
    handlers[Exception] = _server_error
    app = Starlette(
        routes=ROUTES,
        middleware=[
            Middleware(TrustedHostMiddleware, allowed_hosts=allowed_hosts(host)),
            Middleware(Guard, max_body=max_body),
        ],
        exception_handlers=handlers,
        lifespan=lifespan,
    )
    app.state.studio = studio
    return app
