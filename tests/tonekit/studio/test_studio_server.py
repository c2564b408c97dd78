"""The studio under load: latest-wins channels, a burst of requests, clients that go away,
and the ``tonekit studio`` command."""

from __future__ import annotations

import asyncio
import socket
import threading
import time

import httpx
import pytest
from click.testing import CliRunner

from tonekit.cli import cli
from tonekit.studio.jobs import Pool, Superseded


# ------------------------------------------------------------------ channels
def test_a_channel_runs_the_running_job_and_the_newest_only():
    ran = []
    gate = threading.Event()

    def job(n):
        def work():
            if n == 0:
                gate.wait(5)  # the first edit is still being made when the others arrive
            ran.append(n)
            return n

        return work

    async def scenario():
        pool = Pool(workers=2, name="test")
        try:
            first = asyncio.ensure_future(pool.run(job(0), channel="c"))
            await asyncio.sleep(0.05)
            stale = [asyncio.ensure_future(pool.run(job(n), channel="c")) for n in (1, 2, 3)]
            other = asyncio.ensure_future(pool.run(job(9), channel="d"))  # another view
            await asyncio.sleep(0.05)
            gate.set()
            results = await asyncio.gather(first, *stale, other, return_exceptions=True)
        finally:
            pool.shutdown()
        return results

    results = asyncio.run(scenario())
    assert results[0] == 0 and results[3] == 3 and results[4] == 9
    assert all(isinstance(r, Superseded) for r in results[1:3])
    assert sorted(ran) == [0, 3, 9]  # the stale edits 1 and 2 never ran


def test_errors_reach_the_request_that_asked():
    def boom():
        raise ValueError("bad")

    async def scenario():
        pool = Pool(workers=1, name="test")
        try:
            return await asyncio.gather(pool.run(boom, channel="c"), return_exceptions=True)
        finally:
            pool.shutdown()

    (result,) = asyncio.run(scenario())
    assert isinstance(result, ValueError)


def test_a_stale_request_on_a_channel_is_409(live):
    """Requests of one channel sent together: the server answers the stale ones at once."""
    headers = {"X-Tonekit-Channel": "texture-test"}

    async def burst():
        async with httpx.AsyncClient(base_url=live, timeout=60) as c:

            async def send(seed):
                # 50 ms apart: they arrive in the order sent (the newest is the last sent),
                # well within the first one's work (about a second), so the others wait.
                await asyncio.sleep(0.05 * seed)
                body = {"generator": "stipple", "size": [512, 256], "seed": seed}
                return await c.post("/api/texture", json=body, headers=headers)

            return await asyncio.gather(*(send(s) for s in range(6)))

    codes = [r.status_code for r in asyncio.run(burst())]
    assert codes[-1] == 200
    assert set(codes) <= {200, 409} and 409 in codes
    assert codes.count(200) <= 3  # the running one, maybe one more, and the newest


# ------------------------------------------------------------------- bursts
def test_the_server_survives_a_burst_of_50(live):
    kinds = ["cel", "hatching", "noise", "xtoon_lod", "gradient"]

    async def burst():
        async with httpx.AsyncClient(base_url=live, timeout=120) as c:
            reqs = []
            for i in range(50):
                if i % 10 == 9:
                    reqs.append(c.get("/api/generators"))
                elif i % 10 == 8:
                    reqs.append(c.post("/api/texture/report", json={"generator": "cel"}))
                else:
                    body = {"generator": kinds[i % len(kinds)], "size": [128, 64], "seed": i}
                    reqs.append(c.post("/api/texture", json=body))
            return await asyncio.gather(*reqs)

    started = time.perf_counter()
    answers = asyncio.run(burst())
    assert [r.status_code for r in answers] == [200] * 50
    assert time.perf_counter() - started < 60
    assert httpx.get(f"{live}/api/presets", timeout=10).status_code == 200


def test_a_client_that_disconnects_mid_response(live):
    host, port = live.removeprefix("http://").split(":")
    # ~5 MB of noisy PNG: far more than the socket buffers, so the server is still writing
    body = b'{"generator": "hologram", "size": [1536, 1536]}'
    request = (
        b"POST /api/texture HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        + f"Content-Length: {len(body)}\r\n\r\n".encode()
        + body
    )
    for _ in range(2):
        with socket.create_connection((host, int(port)), timeout=30) as s:
            s.sendall(request)
            assert s.recv(64).startswith(b"HTTP/1.1 200")  # the answer has begun...
        # ...and the client is gone before the rest of it
    with socket.create_connection((host, int(port)), timeout=30) as s:
        s.sendall(request[: len(request) - 10])  # and one that leaves mid-body
    r = httpx.post(f"{live}/api/texture", json={"generator": "cel", "size": [32, 16]}, timeout=30)
    assert r.status_code == 200 and r.content.startswith(b"\x89PNG")


def test_raw_dot_dot_paths_are_refused(live):
    host, port = live.removeprefix("http://").split(":")
    for path in (b"/api/presets/..", b"/api/presets/%2E%2E", b"/api/presets/..%2F..%2Fsecret"):
        with socket.create_connection((host, int(port)), timeout=10) as s:
            s.sendall(b"GET " + path + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
            head = s.recv(64)
        assert head.startswith(b"HTTP/1.1 403"), (path, head)


# ---------------------------------------------------------------- the command
def test_studio_help_names_its_options():
    res = CliRunner().invoke(cli, ["studio", "--help"])
    assert res.exit_code == 0, res.output
    for option in ("--workspace", "--host", "--port", "--open", "127.0.0.1", "8765"):
        assert option in res.output


def test_without_the_extra_the_command_says_what_to_install(monkeypatch):
    import tonekit.cli.studio as studio_cli

    monkeypatch.setattr(studio_cli, "missing_modules", lambda: ["starlette", "uvicorn"])
    res = CliRunner().invoke(cli, ["studio"])
    assert res.exit_code == 1
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "pip install 'tonekit[studio]'" in lines[0], res.output


def test_a_missing_workspace_is_one_line(tmp_path):
    res = CliRunner().invoke(cli, ["studio", "--workspace", str(tmp_path / "nope")])
    assert res.exit_code == 1
    assert res.output.strip().splitlines() == [
        f"Error: --workspace: not a folder: '{tmp_path / 'nope'}'"
    ]


@pytest.mark.parametrize("host", ["127.0.0.1", "0.0.0.0", "::"])
def test_hosts_the_server_answers(host):
    from tonekit.studio.hosts import allowed_hosts

    # every interface is no licence to answer any name (DNS rebinding): loopback only
    assert allowed_hosts(host) == {"127.0.0.1", "localhost", "::1"}
    assert allowed_hosts(host, ["studio.lan"]) == {"127.0.0.1", "localhost", "::1", "studio.lan"}
