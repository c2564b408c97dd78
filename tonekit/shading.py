"""Frames as tasks: in this process, local workers, or a Dask cluster (:func:`run_tasks`).

A frame of ``tonekit shade`` is one :class:`ShadeJob`: read its passes, find its
camera, shade them with the preset's look (:meth:`tonekit.renderer.Renderer.shade`) and write
its outputs (all of a frame's outputs are committed together, or none). Frames are
independent, so :func:`run_jobs` runs them in order here, or as tasks on
``dask.distributed`` workers (``--workers N`` starts a ``LocalCluster`` of N processes;
``--scheduler ADDRESS`` uses a running one): each worker process keeps one EGL
context (one :class:`tonekit.renderer.Renderer` per image size), and the bytes written are
the same as a local run's. :func:`run_tasks` is the runner itself, which ``tonekit render``'s
shots of a scene use too (:mod:`tonekit.scenes.shot`).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import os
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tonekit import io
from tonekit.errors import BudgetError, TonekitError, user_error_types
from tonekit.outputs import Outputs
from tonekit.passes import (
    camera_from_json,
    camera_to_attributes,
    read_passes,
    sidecar_camera,
    to_gbuffer,
)
from tonekit.progress import progress
from tonekit.renderer import Camera, Renderer, RendererError

#: One renderer per image size in each process (an EGL context is costly to make).
_RENDERERS: dict = {}


class ShadeError(TonekitError):
    """A frame of ``tonekit shade`` cannot be shaded; the message names the frame's file."""


@dataclass(frozen=True)
class ShadeJob:
    """One frame: its passes file, its outputs and how to read it."""

    passes: str
    output: str
    aov: str | None = None
    index: int = 0  # position in the shot: animated textures and moving lights advance
    map: str = "auto"
    channels: tuple[str, ...] = ()
    space: str | None = None
    camera: dict = field(default_factory=dict)  # camera_json, eye, target, up, fov
    max_memory: int | str | None = None  # the budget (--max-memory), else TONEKIT_MAX_MEMORY


def _camera_for(job: ShadeJob, passes):
    c = job.camera
    if c.get("camera_json"):
        camera, size = camera_from_json(c["camera_json"])
        if size != passes.size:
            raise ShadeError(
                f"--camera: the camera is for {size[0]}x{size[1]}, the passes are "
                f"{passes.size[0]}x{passes.size[1]}"
            )
        return camera
    if c.get("eye") is not None:
        if c.get("target") is None or c.get("fov") is None:
            raise ShadeError("--eye: give --target and --fov too (the passes' camera)")
        try:
            return Camera(
                eye=c["eye"], target=c["target"], up=c.get("up") or (0.0, 1.0, 0.0), fov=c["fov"]
            )
        except RendererError as exc:
            raise ShadeError(f"--eye/--target/--up/--fov: {exc}") from None
    if passes.camera is not None:
        return passes.camera
    beside = sidecar_camera(job.passes)
    if beside is not None:  # e.g. tonekit_passes.py's, one per frame of a Blender shot
        camera, size = camera_from_json(beside)
        if size != passes.size:
            raise ShadeError(
                f"{beside}: the camera is for {size[0]}x{size[1]}, the passes are "
                f"{passes.size[0]}x{passes.size[1]}"
            )
        return camera
    raise ShadeError(
        "the passes hold no camera (no worldToCamera/worldToNDC attributes, no "
        f"{Path(job.passes).stem}.camera.json beside them): give --camera CAMERA.json or "
        "--eye/--target/--up/--fov"
    )


def renderer_for(size):
    """This process's :class:`tonekit.renderer.Renderer` of ``size`` (made once, kept)."""
    r = _RENDERERS.get(size)
    if r is None:
        r = _RENDERERS[size] = Renderer(size=size)
    return r


def shade_frame(job: ShadeJob, preset, tone: np.ndarray) -> str:
    """Shade one frame and write its outputs; returns the output path."""
    try:
        passes = read_passes(
            job.passes,
            passes=job.map,
            channels=job.channels,
            space=job.space,
            max_memory=job.max_memory,
        )
        camera = _camera_for(job, passes)
        gbuffer = to_gbuffer(passes, camera)
        points = gbuffer.world_positions(camera)
        covered = gbuffer.coverage_or_default() > 0
        if passes.bounds is not None:  # the render's own model bounds
            bounds = passes.bounds
        elif points is not None and covered.any():
            bounds = np.stack([points[covered].min(axis=0), points[covered].max(axis=0)])
        else:
            bounds = np.zeros((2, 3))
        lights = preset.lights(job.index % preset.frames, camera=camera, bounds=bounds)
        animated = isinstance(tone, np.ndarray) and tone.ndim == 4  # not a TAM's levels
        time = float(job.index) if animated else 0.0  # one texture frame a frame
        frame = renderer_for(passes.size).shade(
            gbuffer,
            tone,
            camera=camera,
            lights=lights,
            look=preset.look(),
            time=time,
            aovs=job.aov is not None,
            bounds=bounds,
        )
    except BudgetError as exc:  # names the file already
        raise ShadeError(str(exc)) from None
    except (TonekitError, RendererError) as exc:
        raise ShadeError(f"{job.passes}: {exc}") from None
    outputs = Outputs(inputs={"PASSES": job.passes})
    outputs.add(job.output, option="-o/--output")
    if job.aov is not None:
        outputs.add(job.aov, option="--aov", formats=(".exr",))
    with outputs.commit():
        io.write_image(outputs.stage(job.output), frame.color)
        if job.aov is not None:
            io.write_channels(
                outputs.stage(job.aov),
                frame.aov_channels(),
                attributes=camera_to_attributes(camera, passes.size),
            )
    return job.output


def local_cluster(workers: int):
    """A ``dask.distributed`` LocalCluster of ``workers`` processes for shading.

    The workers share this machine's cores: each rasterises (llvmpipe) and decodes
    (OpenImageIO) with its share of the threads (:func:`worker_env`), instead of every
    worker using all of them at once, and keeps glibc's own memory tuning. The bytes
    written do not depend on the thread count.
    """
    try:
        from dask.distributed import LocalCluster
    except ImportError:
        raise ShadeError(
            "--workers/--scheduler need dask.distributed: pip install 'tonekit[cluster]'"
        ) from None
    import dask

    # The nanny sets these in its own environment before it spawns a worker (C libraries
    # read them at load time). Not dask's MALLOC_TRIM_THRESHOLD_ (65536): setting it also
    # fixes glibc's mmap threshold at 128 KiB, so every large NumPy temporary of a frame
    # is mapped, page-faulted and unmapped again; a worker spent about 1.8 times the CPU
    # of the same frame shaded in process (measured: 960 x 540 passes, 24 frames).
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    trim = environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    if trim is not None and os.environ.get("MALLOC_TRIM_THRESHOLD_") == str(trim):
        os.environ.pop("MALLOC_TRIM_THRESHOLD_")  # put there by an earlier dask cluster
    environ.update((k, v) for k, v in worker_env(workers).items() if k in _PRE_SPAWN)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            # no dashboard, and the scheduler's HTTP server on a free port: a busy 8787 is
            # not worth a warning on every run
            scheduler_kwargs={"dashboard_address": ":0"},
            silence_logs=logging.CRITICAL,  # a failed frame is our one line, not Dask's log
            env=worker_env(workers),
        )


#: Variables a worker process must have when it starts (the nanny sets them before it
#: spawns the process: read by the C libraries at load time).
_PRE_SPAWN = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def worker_env(workers: int) -> dict[str, str]:
    """The environment of each of ``workers`` local shading worker processes.

    Each gets its share of the cores for llvmpipe (``LP_NUM_THREADS``, read when its GL
    context is made) and OpenImageIO (``OPENIMAGEIO_THREADS``, its pool and the EXR
    decoder's), and one thread for NumPy's BLAS and OpenMP, so that the workers share
    the cores instead of each using all of them at once.
    """
    share = str(max(1, (os.cpu_count() or 1) // workers))
    return {
        "LP_NUM_THREADS": share,
        "OPENIMAGEIO_THREADS": share,
        "OMP_NUM_THREADS": share,
        "OPENBLAS_NUM_THREADS": share,
        "MKL_NUM_THREADS": share,
    }


def run_jobs(
    jobs, preset, *, workers: int = 1, scheduler: str | None = None, quiet: bool = False
) -> int:
    """Shade every job (in order here, or on Dask workers); returns how many were written.

    The tone texture is made once, here, and sent to the workers.
    """
    if not jobs:
        return 0
    tone = preset.make_texture()
    run_tasks(
        _shade_task,
        jobs,
        {"preset": preset, "tone": tone},
        name_of=lambda job: job.passes,
        workers=workers,
        scheduler=scheduler,
        quiet=quiet,
        desc="shade",
        error=ShadeError,
        verb="shaded",
    )
    return len(jobs)


def run_tasks(
    task,
    jobs,
    shared: dict,
    *,
    name_of,
    workers: int = 1,
    scheduler: str | None = None,
    quiet: bool = False,
    desc: str = "frames",
    error: type[Exception] = TonekitError,
    verb: str = "done",
) -> list:
    """``task(job, **shared)`` for every job, returning the results in job order: in this
    process, in order, with ``workers=1`` and no ``scheduler``; else as tasks of a
    ``dask.distributed`` cluster (``workers`` local processes, or the running one at
    ``scheduler``), ``shared`` scattered once to every worker. ``tonekit shade``'s frames
    and ``tonekit render``'s shots both run here.

    A progress bar counts the finished jobs (``desc``). A job's user error
    (:func:`tonekit.errors.user_error_types`) stops the run as ``error`` with its one line,
    naming the job (``name_of(job)``); a bug raises its traceback; workers that die end it
    as ``error``, naming the jobs not ``verb``.
    """
    jobs = list(jobs)
    if not jobs:
        return []
    if workers == 1 and scheduler is None:
        out = []
        with progress(total=len(jobs), desc=desc, quiet=quiet or len(jobs) == 1) as bar:
            for job in jobs:
                out.append(task(job, **shared))
                bar.update(1)
        return out
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise error(
            "--workers/--scheduler need dask.distributed: pip install 'tonekit[cluster]'"
        ) from None
    results: dict[int, object] = {}
    try:
        with _quiet_dask():
            cluster = local_cluster(workers) if scheduler is None else None
            try:
                with Client(scheduler or cluster) as client:
                    names = list(shared)
                    scattered = client.scatter([shared[k] for k in names], broadcast=True)
                    remote = dict(zip(names, scattered, strict=True))
                    futures = {
                        client.submit(_run_task, task, job, name_of(job), remote, pure=False): i
                        for i, job in enumerate(jobs)
                    }
                    with progress(total=len(jobs), desc=desc, quiet=quiet) as bar:
                        for future in as_completed(futures):
                            outcome = future.result()
                            if isinstance(outcome, FrameFailure):
                                client.cancel(list(futures))
                                outcome.reraise(error)
                            results[futures[future]] = outcome
                            bar.update(1)
            finally:
                if cluster is not None:
                    cluster.close()
    except _cluster_errors() as exc:
        left = [name_of(job) for i, job in enumerate(jobs) if i not in results]
        raise error(f"{_frames(left)} not {verb}: {_cluster_reason(exc)}") from None
    return [results[i] for i in range(len(jobs))]


@dataclass(frozen=True)
class FrameFailure:
    """A job that failed on a Dask worker, sent back as data (not as an exception, which
    Dask would log on the worker and might not unpickle): the user error's message, or a
    bug's traceback."""

    name: str
    message: str
    traceback: str | None = None  # None: a user error (one line)

    def reraise(self, error: type[Exception] = TonekitError):
        if self.traceback is None:
            raise error(self.message)
        raise RuntimeError(f"{self.name} failed on a Dask worker:\n{self.traceback}")


def _run_task(task, job, name: str, shared: dict):
    """``task(job, **shared)`` on a worker: its result, or a :class:`FrameFailure`."""
    try:
        return task(job, **shared)
    except user_error_types() as exc:
        return FrameFailure(name, str(exc))
    except Exception:  # a bug: its traceback goes back to the client, which raises it
        return FrameFailure(name, "", traceback.format_exc())


def _shade_task(job: ShadeJob, *, preset, tone):
    """:func:`shade_frame` as a task."""
    return shade_frame(job, preset, tone)


def _cluster_errors() -> tuple[type[BaseException], ...]:
    """What Dask raises when its workers or its connections die (not a frame's error: those
    come back as :class:`FrameFailure`): a task whose workers kept dying, a future the
    scheduler cancelled or forgot, a closed comm, a nanny that could not start a worker."""
    from distributed import KilledWorker
    from distributed.comm.core import CommClosedError

    return (
        KilledWorker,
        CommClosedError,
        asyncio.CancelledError,
        concurrent.futures.CancelledError,
        TimeoutError,
        OSError,
        _NannyFailed,
    )


class _NannyFailed(RuntimeError):
    """A LocalCluster whose worker processes died while starting (see :func:`_quiet_dask`)."""


@contextlib.contextmanager
def _quiet_dask():
    """Dask's loggers silenced in this process for the run (a worker restarted after a
    crash is not the user's news; the failure, if any, is one line), and its "failed to
    start" RuntimeError made recognisable."""
    loggers = [logging.getLogger(name) for name in ("distributed", "tornado", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    except RuntimeError as exc:
        if "failed to start" in str(exc):
            raise _NannyFailed(str(exc)) from exc
        raise
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _cluster_reason(exc: BaseException) -> str:
    """What went wrong with the cluster, in the user's words: Dask's own text ("Attempted
    to run task ... on 4 different workers", "... already forgotten") names its futures,
    not the frames, and means nothing to someone who asked for frames."""
    from distributed import KilledWorker
    from distributed.comm.core import CommClosedError

    if isinstance(exc, KilledWorker):
        return "the Dask workers died while running it, again and again (out of memory? killed?)"
    if isinstance(exc, _NannyFailed):
        return "the Dask worker processes could not start"
    if isinstance(exc, asyncio.CancelledError | concurrent.futures.CancelledError):
        return "the Dask scheduler dropped the work after its workers died"
    if isinstance(exc, CommClosedError):
        return "the connection to the Dask workers closed"
    if isinstance(exc, TimeoutError):
        return "the Dask workers did not answer in time"
    return f"the Dask workers failed ({type(exc).__name__}: {_first_line(exc)})"  # an OSError


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:200] if text else "no message"


def _frames(paths: list[str]) -> str:
    """``'p.0003.exr'``, or ``'4 frames (p.0003.exr, p.0004.exr, ... and 1 more)'``."""
    if len(paths) == 1:
        return f"frame {paths[0]}"
    shown = ", ".join(paths[:3]) + (f", ... and {len(paths) - 3} more" if len(paths) > 3 else "")
    return f"{len(paths)} frames ({shown})"
