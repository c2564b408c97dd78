"""Work for a client that left is cancelled: a live uvicorn server, real sockets that reset.

The trial of issue 18: 12 requests for 2048 x 2048 textures whose clients reset the
connection, then a 64 x 32 preview, which must answer at its usual speed (measured on the
same server just before). Without cancellation the preview waits behind minutes of work.
"""

from __future__ import annotations

import asyncio
import json
import socket
import statistics
import struct
import threading
import time

import httpx
import pytest

from tonekit.studio.jobs import Cancelled, Pool, interruptible

PREVIEW = {"generator": "cel", "size": [64, 32], "seed": 1}


def _request(path: str, body: dict) -> bytes:
    data = json.dumps(body).encode()
    head = (
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(data)}\r\n\r\n"
    )
    return head.encode() + data


def send_and_reset(url: str, path: str, body: dict) -> None:
    """Send the whole request, then reset the connection (RST, no FIN) without reading."""
    host, port = url.removeprefix("http://").split(":")
    s = socket.create_connection((host, int(port)), timeout=10)
    s.sendall(_request(path, body))
    time.sleep(0.05)  # the server has read the body and started on it
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    s.close()


def preview_seconds(url: str, n: int) -> list[float]:
    times = []
    with httpx.Client(base_url=url, timeout=120) as c:
        for i in range(n):
            started = time.perf_counter()
            r = c.post("/api/texture", json={**PREVIEW, "seed": i})
            assert r.status_code == 200, r.text
            times.append(time.perf_counter() - started)
    return times


def test_twelve_abandoned_big_textures_do_not_slow_a_preview(live):
    usual = statistics.median(preview_seconds(live, 5))
    big = [
        {"generator": g, "size": [2048, 2048], "seed": i}
        for i, g in enumerate(["hatching", "stipple", "quantize"] * 4)
    ]
    for body in big:
        send_and_reset(live, "/api/texture", body)
    time.sleep(0.5)  # the server sees the resets
    after = preview_seconds(live, 3)
    # "its usual speed": within a few times the median of the same server's previews just
    # before (the machine is shared; an uncancelled flood costs a minute or more)
    assert max(after) < 4 * usual + 0.5, (usual, after)


@pytest.mark.gl
def test_an_abandoned_render_frees_the_gl_thread(live):
    with httpx.Client(base_url=live, timeout=120) as c:
        small = {"preset": "classic_toon", "model": "builtin:sphere", "size": [32, 32]}
        assert c.post("/api/look/render", json=small).status_code == 200  # warm up
        started = time.perf_counter()
        assert c.post("/api/look/render", json=small).status_code == 200
        usual = time.perf_counter() - started
        heavy = {
            "preset": "classic_toon",
            "model": "builtin:sphere",
            "size": [64, 64],
            "texture": {"generator": "stipple", "size": [2048, 2048]},
        }
        for seed in range(3):
            send_and_reset(
                live, "/api/look/render", {**heavy, "texture": {**heavy["texture"], "seed": seed}}
            )
        time.sleep(0.5)
        started = time.perf_counter()
        assert c.post("/api/look/render", json=small).status_code == 200
        assert time.perf_counter() - started < 4 * usual + 1.0, usual


# --------------------------------------------------------------- the mechanism
def test_a_running_job_stops_inside_its_region_and_the_pool_goes_on():
    started, stopped, after_region = threading.Event(), threading.Event(), []

    def long_work():
        with interruptible():
            started.set()
            try:
                while True:  # pure Python: stops at the next instruction
                    sum(range(1000))
            except Cancelled:
                stopped.set()
                raise
        after_region.append("ran")  # never: the region's end stops a cancelled job

    async def scenario():
        pool = Pool(workers=1, name="test")
        try:
            task = asyncio.ensure_future(pool.run(long_work))
            while not started.is_set():
                await asyncio.sleep(0.01)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            await asyncio.sleep(0.2)
            return await asyncio.wait_for(pool.run(lambda: 42), 5)  # the thread is free
        finally:
            pool.shutdown()

    assert asyncio.run(scenario()) == 42
    assert stopped.is_set() and after_region == []


def test_outside_a_region_nothing_is_interrupted():
    started, finished = threading.Event(), threading.Event()

    def careful_work():
        started.set()
        deadline = time.monotonic() + 0.5
        while time.monotonic() < deadline:  # a GL call, a file being written...
            pass
        finished.set()
        with interruptible():
            raise AssertionError("a cancelled job does not enter another region")

    async def scenario():
        pool = Pool(workers=1, name="test")
        try:
            task = asyncio.ensure_future(pool.run(careful_work))
            while not started.is_set():
                await asyncio.sleep(0.01)
            task.cancel()
            await asyncio.gather(task, return_exceptions=True)
            await asyncio.sleep(0.8)
            return await asyncio.wait_for(pool.run(lambda: "next"), 5)
        finally:
            pool.shutdown()

    assert asyncio.run(scenario()) == "next"
    assert finished.is_set()


def test_a_queued_job_whose_client_left_never_runs():
    gate, ran = threading.Event(), []

    async def scenario():
        pool = Pool(workers=1, name="test")
        try:
            first = asyncio.ensure_future(pool.run(lambda: gate.wait(5)))
            queued = asyncio.ensure_future(pool.run(lambda: ran.append("queued")))
            await asyncio.sleep(0.05)
            queued.cancel()
            await asyncio.gather(queued, return_exceptions=True)
            gate.set()
            await first
            await asyncio.sleep(0.1)
        finally:
            pool.shutdown()

    asyncio.run(scenario())
    assert ran == []
