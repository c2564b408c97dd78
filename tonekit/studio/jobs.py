"""Where the studio's work runs: worker threads, a cap on waiting work, and latest-wins channels.

Generating a texture or rendering a view takes tens to hundreds of milliseconds; on the event
loop it would stall every other request, so each runs in a worker thread (:class:`Pool`).
OpenGL contexts belong to one thread, so renders go to :class:`GLWorker`, one thread that
owns the one :class:`tonekit.renderer.Renderer`.

Dragging a slider sends a request per step. A request may name a *channel* (the page sends
``X-Tonekit-Channel``, one per view): while work on a channel runs, only the newest request
sent on it waits; each request it replaces is answered at once with :class:`Superseded`
(HTTP 409), so the work done is the last edit, not a queue of stale ones. Work that has
started is never interrupted (NumPy cannot be), and is answered normally.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

from tonekit.renderer import Renderer


class Superseded(Exception):
    """A newer request on the same channel replaced this one before it started."""


class Busy(Exception):
    """More work is waiting than the pool accepts (HTTP 503)."""


@dataclass
class _Channel:
    pending: tuple[asyncio.Future, Callable[[], Any]] | None = None
    running: bool = False


class Pool:
    """Worker threads with latest-wins channels (see the module docstring).

    Parameters
    ----------
    workers : threads.
    name : thread name prefix (shows in tracebacks and ``py-spy``).
    max_waiting : work submitted and not finished beyond which :meth:`run` raises
        :class:`Busy`: a burst is served, a flood is refused instead of queued for minutes.
    """

    def __init__(self, *, workers: int, name: str, max_waiting: int = 256):
        self._executor = ThreadPoolExecutor(max_workers=workers, thread_name_prefix=name)
        self.max_waiting = max_waiting
        self._waiting = 0
        self._channels: dict[str, _Channel] = {}
        self._drains: set[asyncio.Task] = set()  # strong references: the loop keeps weak ones

    async def run(self, fn: Callable[[], Any], *, channel: str | None = None) -> Any:
        """Run ``fn()`` in a worker and return its result (or raise its exception).

        With ``channel``, a request still waiting there is answered with :class:`Superseded`
        and this one takes its place.
        """
        if channel is None:
            return await self._submit(fn)
        loop = asyncio.get_running_loop()
        ch = self._channels.setdefault(channel, _Channel())
        fut = loop.create_future()
        if ch.pending is not None and not ch.pending[0].done():
            ch.pending[0].set_exception(Superseded(f"superseded by a newer request on {channel!r}"))
        ch.pending = (fut, fn)
        if not ch.running:
            ch.running = True
            task = loop.create_task(self._drain(channel, ch))
            self._drains.add(task)
            task.add_done_callback(self._drains.discard)
        return await fut

    async def _drain(self, name: str, ch: _Channel) -> None:
        try:
            while ch.pending is not None:
                fut, fn = ch.pending
                ch.pending = None
                if fut.done():  # its client went away (cancelled): nothing to do
                    continue
                try:
                    result = await self._submit(fn)
                except Exception as exc:  # handed to the request that asked for this work
                    if not fut.done():
                        fut.set_exception(exc)
                else:
                    if not fut.done():
                        fut.set_result(result)
        finally:
            ch.running = False
            if ch.pending is None and self._channels.get(name) is ch:
                del self._channels[name]

    async def _submit(self, fn: Callable[[], Any]) -> Any:
        if self._waiting >= self.max_waiting:
            raise Busy(f"{self._waiting} requests are waiting; try again")
        self._waiting += 1
        try:
            return await asyncio.get_running_loop().run_in_executor(self._executor, fn)
        finally:
            self._waiting -= 1

    def shutdown(self) -> None:
        """Wait for the running work, then stop the threads. Idempotent."""
        self._executor.shutdown(wait=True, cancel_futures=True)


class GLWorker(Pool):
    """One thread that owns the :class:`tonekit.renderer.Renderer` (GL contexts are per thread).

    The renderer is made on first use, at the size asked for, and made again when a
    request asks for another size (the page asks for one size at a time).
    """

    def __init__(self, *, max_waiting: int = 64):
        super().__init__(workers=1, name="tonekit-gl", max_waiting=max_waiting)
        self._renderer = None  # touched only by the worker thread

    async def render(self, size: tuple[int, int], fn: Callable, *, channel: str | None = None):
        """``fn(renderer)`` in the GL thread, with a renderer of ``size`` = (width, height)."""
        return await self.run(lambda: fn(self._renderer_of(size)), channel=channel)

    def _renderer_of(self, size: tuple[int, int]):
        if self._renderer is not None and self._renderer.size != tuple(size):
            self._renderer.release()
            self._renderer = None
        if self._renderer is None:
            self._renderer = Renderer(size=size)
        return self._renderer

    def _release(self) -> None:
        if self._renderer is not None:
            self._renderer.release()
            self._renderer = None

    def shutdown(self) -> None:
        """Release the renderer in its own thread, then stop the thread. Idempotent."""
        try:
            self._executor.submit(self._release).result()
        except RuntimeError:  # already shut down: the renderer went with it
            return
        super().shutdown()
