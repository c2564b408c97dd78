"""The studio's ASGI app: the guards, what the routes share, and the error answers.

:func:`create_app` makes a Starlette app for one workspace, serving the routes of
:mod:`.routes` (the HTTP API of the README, "Studio": what the page uses and what the tests
call); every refusal is JSON ``{"error", "param"[, "value"]}`` (:mod:`.errors`). Guards,
outermost first:

- the ``Host`` header must name this server: a loopback name, the address it binds to
  (unless that is every interface), or a name the operator allows (``--allowed-host``);
  so a web page elsewhere cannot reach it by DNS rebinding, whatever the bind (its
  ``Host`` is the attacker's name);
- a POST must be ``application/json`` (415) and, when the browser says where it comes
  from (``Origin``), come from this server (403): no other site can post a form to it;
- a body is read whole up to ``max_body`` bytes, refused with 413 beyond (the
  ``Content-Length`` is checked before anything is read);
- while a POST is answered the connection is watched: a client that goes away cancels its
  request and the work it asked for (:mod:`.jobs`).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
from pathlib import Path

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response

from tonekit.errors import user_error_types
from tonekit.three_cache import ThreeError, page_files, three_dir

from .errors import NO_VALUE, ApiError, error_body, not_found
from .hosts import allowed_hosts, host_name
from .jobs import Busy, GLWorker, Pool, Superseded
from .routes import ROUTES
from .textures import Textures
from .workspace import Workspace

log = logging.getLogger("tonekit.studio")

#: Largest request body (bytes): a state with every parameter is a few KiB.
MAX_BODY = 256 * 1024


# ------------------------------------------------------------------------ guards
def _json_error(status: int, message: str, param: str | None = None, value=NO_VALUE) -> Response:
    return JSONResponse(error_body(message, param, value), status_code=status)


class Guard:
    """Every request: a ``Host`` it answers (400 otherwise). POST bodies: JSON only, from
    this origin only, at most ``max_body`` bytes (ASGI)."""

    def __init__(self, app, *, max_body: int, hosts: frozenset[str]):
        self.app = app
        self.max_body = max_body
        self.hosts = hosts

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1"): v.decode("latin-1") for k, v in scope["headers"]}
        refusal = self._host_refusal(headers.get("host", ""))
        if refusal is None and scope["method"] in ("GET", "HEAD"):
            await self.app(scope, receive, send)
            return
        refusal = refusal or self._refusal(headers)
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
        await self._answer(scope, body, receive, send)

    async def _answer(self, scope, body: bytes, receive, send) -> None:
        """Run the app on ``body`` while watching the connection: when the client goes away
        before the answer is complete, the request is cancelled, and with it its work
        (:class:`.jobs.Job`): a client that left does not keep the workers busy."""
        gone = asyncio.Event()
        finished = False
        given = False

        async def replay():
            nonlocal given
            if not given:
                given = True
                return {"type": "http.request", "body": body, "more_body": False}
            await gone.wait()  # after the body there is only the disconnect to tell
            return {"type": "http.disconnect"}

        async def tracked(message):
            nonlocal finished
            await send(message)
            if message["type"] == "http.response.body" and not message.get("more_body"):
                finished = True

        async def watch():
            while (await receive())["type"] != "http.disconnect":
                pass
            gone.set()

        app = asyncio.ensure_future(self.app(scope, replay, tracked))
        watcher = asyncio.ensure_future(watch())
        try:
            await asyncio.wait({app, watcher}, return_when=asyncio.FIRST_COMPLETED)
            if not app.done() and not finished:
                app.cancel()  # the client left mid-work: nobody to answer
                await asyncio.wait({app})  # its work is cancelled as it ends
                return
            await app
        finally:
            watcher.cancel()

    def _host_refusal(self, host: str) -> Response | None:
        if host_name(host) in self.hosts:
            return None
        return _json_error(
            400,
            f"host: {host!r} is not a name this studio answers ({', '.join(sorted(self.hosts))}); "
            "to serve it, start the studio with --allowed-host NAME",
            "host",
            host,
        )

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
        if origin is not None and origin.split("://", 1)[-1].lower() != host.lower():
            return _json_error(
                403, f"origin: {origin!r} is not this server ({host})", "origin", origin
            )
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
    return _json_error(503, str(exc))


async def _user_error(request: Request, exc: Exception) -> Response:
    # A user error that no route named a field for (a rule deep in a library): still the
    # user's to fix, so 422 with its one-line message, not a 500.
    return _json_error(422, str(exc))


async def _server_error(request: Request, exc: Exception) -> Response:
    log.error("studio: %s %s failed", request.method, request.url.path, exc_info=exc)
    return _json_error(500, f"internal error: {type(exc).__name__}: {exc}")


_allowed = allowed_hosts  # create_app's parameter of the same name hides the function


def create_app(
    workspace,
    *,
    max_memory=None,
    host: str = "127.0.0.1",
    allowed_hosts: tuple[str, ...] | list[str] = (),
    max_body: int = MAX_BODY,
    texture_workers: int | None = None,
) -> Starlette:
    """The studio app for ``workspace`` (a folder).

    Parameters
    ----------
    workspace : the folder the app reads and writes (presets, models, ``.studio/``).
    max_memory : the memory budget for each piece of work (:func:`tonekit.budget.max_memory`).
    host : the address the server binds to (for the ``Host`` check).
    allowed_hosts : more names the ``Host`` header may give (``--allowed-host``): with
        ``0.0.0.0`` or ``::`` the studio answers only these and the loopback names.
    max_body : largest request body in bytes.
    texture_workers : threads that make textures and exports (default: up to 4, one per CPU).
    """
    ws = workspace if isinstance(workspace, Workspace) else Workspace(workspace)
    hosts = _allowed(host, allowed_hosts)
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
            Middleware(Guard, max_body=max_body, hosts=hosts),
        ],
        exception_handlers=handlers,
        lifespan=lifespan,
    )
    app.state.studio = studio
    return app
