"""Shading render passes frame by frame: in this process, local workers, or a Dask cluster.

A frame of ``tonekit shade`` is one :class:`ShadeJob`: read its passes, find its
camera, shade them with the preset's look (:meth:`renderer.Renderer.shade`) and write
its outputs (all of a frame's outputs are committed together, or none). Frames are
independent, so :func:`run_jobs` runs them in order here, or as tasks on
``dask.distributed`` workers (``--workers N`` starts a ``LocalCluster`` of N processes;
``--scheduler ADDRESS`` uses a running one): each worker process keeps one EGL
context (one :class:`renderer.Renderer` per image size), and the bytes written are
the same as a local run's.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from tonekit import io, renderer
from tonekit.errors import TonekitError
from tonekit.outputs import Outputs
from tonekit.passes import camera_from_json, camera_to_attributes, read_passes, to_gbuffer
from tonekit.progress import progress
from tonekit.renderer.camera import Camera
from tonekit.renderer.errors import RendererError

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
    raise ShadeError(
        "the passes hold no camera (no worldToCamera/worldToNDC attributes): give "
        "--camera CAMERA.json or --eye/--target/--up/--fov"
    )


def renderer_for(size):
    """This process's :class:`renderer.Renderer` of ``size`` (made once, kept)."""
    r = _RENDERERS.get(size)
    if r is None:
        r = _RENDERERS[size] = renderer.Renderer(size=size)
    return r


def shade_frame(job: ShadeJob, preset, tone: np.ndarray) -> str:
    """Shade one frame and write its outputs; returns the output path."""
    try:
        passes = read_passes(job.passes, passes=job.map, channels=job.channels, space=job.space)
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
    (OpenImageIO) with its share of the threads, instead of every worker using all of them
    at once. The bytes written do not depend on the thread count.
    """
    try:
        from dask.distributed import LocalCluster
    except ImportError:
        raise ShadeError(
            "--workers/--scheduler need dask.distributed: pip install 'tonekit[cluster]'"
        ) from None
    share = str(max(1, (os.cpu_count() or 1) // workers))
    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        env={"LP_NUM_THREADS": share, "OPENIMAGEIO_THREADS": share},
    )


def run_jobs(
    jobs, preset, *, workers: int = 1, scheduler: str | None = None, quiet: bool = False
) -> int:
    """Shade every job (in order here, or on Dask workers); returns how many were written.

    The tone texture is made once, here, and sent to the workers.
    """
    if not jobs:
        return 0
    tone = preset.make_texture()
    if workers == 1 and scheduler is None:
        with progress(total=len(jobs), desc="shade", quiet=quiet or len(jobs) == 1) as bar:
            for job in jobs:
                shade_frame(job, preset, tone)
                bar.update(1)
        return len(jobs)
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ShadeError(
            "--workers/--scheduler need dask.distributed: pip install 'tonekit[cluster]'"
        ) from None
    cluster = local_cluster(workers) if scheduler is None else None
    try:
        with Client(scheduler or cluster) as client:
            shared_tone, shared_preset = client.scatter([tone, preset], broadcast=True)
            futures = [
                client.submit(shade_frame, job, shared_preset, shared_tone, pure=False)
                for job in jobs
            ]
            with progress(total=len(jobs), desc="shade", quiet=quiet) as bar:
                for future in as_completed(futures):
                    future.result()  # a failed frame raises here, with its file's name
                    bar.update(1)
    finally:
        if cluster is not None:
            cluster.close()
    return len(jobs)
