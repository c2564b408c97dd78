"""Where the studio's work runs: worker threads, a cap on waiting work, and latest-wins channels.

Generating a texture or rendering a view takes tens to hundreds of milliseconds; on the event
loop it would stall every other request, so each runs in a worker thread (:class:`Pool`).
OpenGL contexts belong to one thread, so renders go to :class:`GLWorker`, one thread that
owns the one :class:`tonekit.renderer.Renderer`.

Dragging a slider sends a request per step. A request may name a *channel* (the page sends
``X-Tonekit-Channel``, one per view): while work on a channel runs, only the newest request
sent on it waits; each request it replaces is answered at once with :class:`Superseded`
(HTTP 409), so the work done is the last edit, not a queue of stale ones. A superseded
request whose work has started is answered normally.

**Work for a client that left is cancelled.** When the request awaiting it is cancelled
(the app's guard cancels a request whose client disconnects), work still queued is dropped
and work that runs is stopped inside its *interruptible* regions (:func:`interruptible`:
making a texture, measuring it, loading a model): the worker thread gets :class:`Cancelled`
raised in it at the next Python instruction (CPython's ``PyThreadState_SetAsyncExc``; a
single NumPy call finishes first). Outside those regions nothing is interrupted (OpenGL
calls, file writes): a region's end raises :class:`Cancelled` at that safe point instead,
so work for a client that left stops there. Each piece of work is a :class:`Job`, whose lock
makes sure the exception is raised only while the job is inside a region, and cleared if it
has not been delivered when the region ends: it never reaches the pool's own code or the
next job.
"""

from __future__ import annotations

import asyncio
import contextlib
import ctypes
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

from tonekit.renderer import Renderer


class Superseded(Exception):
    """A newer request on the same channel replaced this one before it started."""


class Cancelled(Exception):
    """The client that asked for this work went away: the work stopped."""


def _raise_in(thread_id: int, exc: type[BaseException] | None) -> None:
    """Raise ``exc`` in the thread ``thread_id`` at its next instruction (None: clear one not
    yet delivered). The GIL is held throughout (``ctypes.pythonapi`` does not release it)."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(
        ctypes.c_ulong(thread_id), None if exc is None else ctypes.py_object(exc)
    )


_current = threading.local()  # the Job the worker thread runs (see interruptible())


class Job:
    """One piece of work, run in a worker thread (:meth:`run`), that :meth:`cancel` stops.

    ``cancel`` marks it cancelled and, while the worker is inside an :func:`interruptible`
    region of it, raises :class:`Cancelled` in that thread. ``_lock`` orders the two: the
    exception is sent only inside a region, and a region's end (under the lock) clears one
    that has not been delivered yet, so it cannot land in code after the region.
    """

    def __init__(self, fn: Callable[[], Any]):
        self.fn = fn
        self.cancelled = False
        self._lock = threading.Lock()
        self._thread: int | None = None
        self._inside = False
        self._sent = False

    def run(self) -> Any:
        """Run ``fn`` (in the worker thread); :class:`Cancelled` if it was cancelled first."""
        if self.cancelled:
            raise Cancelled("the client went away before the work started")
        self._thread = threading.get_ident()
        _current.job = self
        try:
            return self.fn()
        finally:
            _current.job = None
            self._leave()

    def cancel(self) -> None:
        """Stop the work: now, inside a region; at the region's end or before it starts,
        otherwise. Idempotent; any thread."""
        with self._lock:
            self.cancelled = True
            if self._inside and not self._sent and self._thread is not None:
                _raise_in(self._thread, Cancelled)
                self._sent = True

    def _enter(self) -> bool:
        """Start a region (False: one is open already); :class:`Cancelled` if cancelled."""
        with self._lock:
            if self.cancelled:
                raise Cancelled("the client went away")
            opened, self._inside = not self._inside, True
            return opened

    def _leave(self) -> None:
        """End the region: no exception is sent after this, and one not yet delivered is
        cleared. Delivered while getting here, it is caught and the end is made again."""
        while True:
            try:
                with self._lock:
                    self._inside = False
                    if self._sent:
                        _raise_in(threading.get_ident(), None)
                        self._sent = False
                return
            except Cancelled:
                continue


@contextlib.contextmanager
def interruptible() -> Iterator[None]:
    """Mark the block as work :meth:`Job.cancel` may stop at any Python instruction: pure
    computation whose only effects are its results (no GL calls, no files being written).

    Outside a :class:`Job` (a test, the CLI) it does nothing. Leaving the block of a
    cancelled job raises :class:`Cancelled`, so what follows (a render, a write) is not done.
    """
    job = getattr(_current, "job", None)
    if job is None or not job._enter():
        yield
        return
    try:
        yield
    finally:
        job._leave()
    if job.cancelled:
        raise Cancelled("the client went away")


class Busy(Exception):
    """More work is waiting than the pool accepts (HTTP 503)."""


@dataclass
class _Channel:
    pending: tuple[asyncio.Future, Job] | None = None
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
        and this one takes its place. Cancelled (its client went away), the work is
        cancelled too (:meth:`Job.cancel`).
        """
        job = Job(fn)
        if channel is None:
            return await self._submit(job)
        loop = asyncio.get_running_loop()
        ch = self._channels.setdefault(channel, _Channel())
        fut = loop.create_future()
        if ch.pending is not None and not ch.pending[0].done():
            ch.pending[0].set_exception(Superseded(f"superseded by a newer request on {channel!r}"))
        ch.pending = (fut, job)
        if not ch.running:
            ch.running = True
            task = loop.create_task(self._drain(channel, ch))
            self._drains.add(task)
            task.add_done_callback(self._drains.discard)
        try:
            return await fut
        except asyncio.CancelledError:
            job.cancel()  # queued on the channel: never started; running: stopped
            raise

    async def _drain(self, name: str, ch: _Channel) -> None:
        try:
            while ch.pending is not None:
                fut, job = ch.pending
                ch.pending = None
                if fut.done():  # its client went away (cancelled): nothing to do
                    continue
                try:
                    result = await self._submit(job)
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

    async def _submit(self, job: Job) -> Any:
        if self._waiting >= self.max_waiting:
            raise Busy(f"{self._waiting} requests are waiting; try again")
        self._waiting += 1
        try:
            # Cancelled while queued, the executor's future is cancelled and never runs.
            return await asyncio.get_running_loop().run_in_executor(self._executor, job.run)
        except asyncio.CancelledError:
            job.cancel()
            raise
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
