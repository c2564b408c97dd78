"""Fixtures of the studio tests: a workspace, the app, a test client and a live server.

The studio is in the ``studio`` extra: without starlette these tests skip.
"""

from __future__ import annotations

import contextlib
import socket
import threading
import time
import warnings

import pytest

pytest.importorskip("starlette")
pytest.importorskip("httpx")
with warnings.catch_warnings():  # starlette 1.x prefers httpx2; httpx is what the extra has
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient


@pytest.fixture
def workspace(tmp_path):
    """An empty workspace folder (with a sibling outside it, for the traversal tests)."""
    ws = tmp_path / "ws"
    ws.mkdir()
    return ws


@pytest.fixture
def app(workspace):
    from tonekit.studio.app import create_app

    return create_app(workspace, texture_workers=2)


@pytest.fixture
def client(app):
    with TestClient(app, base_url="http://127.0.0.1") as c:
        yield c


@contextlib.contextmanager
def live_server(app):
    """Serve ``app`` with uvicorn on a free loopback port in a thread; yields its base URL."""
    import uvicorn

    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    server = uvicorn.Server(
        uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning", lifespan="on")
    )
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the studio server did not start")
        time.sleep(0.02)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=20)
        sock.close()


@pytest.fixture
def live(app):
    """The base URL of ``app`` served by uvicorn (a real server: sockets, disconnects)."""
    with live_server(app) as url:
        yield url
