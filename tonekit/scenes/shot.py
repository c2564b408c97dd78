"""A shot of a scene: its frames rendered as independent tasks, here or on Dask workers.

``tonekit render SCENE.toml --frames N [--workers K | --scheduler ADDRESS]`` runs here:
each frame is a :class:`ShotJob` run by :func:`tonekit.shading.run_tasks` (the machinery
``tonekit shade`` uses). Each process loads the scene once (its models and textures) and
keeps one renderer per size; a frame pattern output (``shot.####.png``) is written by the
task that renders the frame, an animation (GIF, MP4, multi-frame TIFF/EXR) is assembled
here from the frames the tasks return. The bytes are the same however the frames ran.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass

import numpy as np

from tonekit import io
from tonekit.frames import expand as frame_path
from tonekit.frames import is_pattern as is_frame_pattern
from tonekit.outputs import Outputs
from tonekit.passes import camera_to_attributes
from tonekit.shading import renderer_for, run_tasks

from .errors import SceneError
from .scenefile import SceneFile

#: The scene each process loaded last: (token, LoadedScene).
_LOADED: dict[str, object] = {}


@dataclass(frozen=True)
class ShotJob:
    """Frame ``frame`` of a shot: written to ``output`` by the task (a frame of a pattern)
    or, ``output`` None, returned; ``aov`` also writes its AOVs (EXR)."""

    frame: int
    output: str | None = None
    aov: str | None = None


def _loaded(token: str, scene: SceneFile, options: dict):
    hit = _LOADED.get(token)
    if hit is None:
        _LOADED.clear()  # one scene a process: a new shot replaces the last
        hit = _LOADED[token] = scene.load(**options)
    return hit


def render_shot_frame(job: ShotJob, *, scene: SceneFile, options: dict, token: str):
    """Render one frame: write its files (returns the output path) or return its colour
    ((H, W, 4) float32, straight-alpha sRGB)."""
    loaded = _loaded(token, scene, options)
    frame = loaded.render(renderer_for(loaded.size), job.frame, aovs=job.aov is not None)
    if job.output is None and job.aov is None:
        return frame.color
    outputs = Outputs(inputs={"SCENE": str(scene.path) if scene.path else "scene"})
    if job.output is not None:
        outputs.add(job.output, option="-o/--output")
    if job.aov is not None:
        outputs.add(job.aov, option="--aov", formats=(".exr",))
    with outputs.commit():
        if job.output is not None:
            io.write_image(outputs.stage(job.output), frame.color)
        if job.aov is not None:
            io.write_channels(
                outputs.stage(job.aov),
                frame.aov_channels(),
                attributes=camera_to_attributes(loaded.camera, loaded.size, loaded.bounds),
            )
    return job.output if job.output is not None else frame.color


def render_shot(
    scene: SceneFile,
    *,
    output: str,
    aov: str | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    quiet: bool = False,
    options: dict | None = None,
) -> int:
    """Render every frame of ``scene`` (``[animation] frames``) to ``output``: an image
    (one frame), a frame pattern (each frame its file), or an animation file. ``aov``: the
    AOVs of the first frame (EXR). ``options``: :func:`tonekit.scenes.load_scene`'s. Returns
    the number of frames."""
    options = dict(options or {})
    n = scene.frames
    token = uuid.uuid4().hex
    pattern = is_frame_pattern(output)
    if pattern:
        jobs = [ShotJob(k, frame_path(output, k), aov if k == 0 else None) for k in range(n)]
    else:
        jobs = [ShotJob(k, None, None) for k in range(n)]
    results = run_tasks(
        render_shot_frame,
        jobs,
        {"scene": scene, "options": options, "token": token},
        name_of=lambda job: f"frame {job.frame}" + (f" ({job.output})" if job.output else ""),
        workers=workers,
        scheduler=scheduler,
        quiet=quiet,
        desc="render",
        error=SceneError,
        verb="rendered",
    )
    if pattern:
        return n
    frames = [np.asarray(r) for r in results]
    outputs = Outputs(inputs={"SCENE": str(scene.path) if scene.path else "scene"})
    outputs.add(output, option="-o/--output")
    if aov is not None:
        outputs.add(aov, option="--aov", formats=(".exr",))
    first = None
    if aov is not None:  # the first frame's AOVs, rendered again here with them
        loaded = _loaded(token, scene, options)
        first = loaded.render(renderer_for(loaded.size), 0, aovs=True)
    with outputs.commit():
        if n > 1:
            io.write_frames(outputs.stage(output), np.stack(frames), fps=scene.animation["fps"])
        else:
            io.write_image(outputs.stage(output), frames[0])
        if first is not None:
            io.write_channels(
                outputs.stage(aov),
                first.aov_channels(),
                attributes=camera_to_attributes(loaded.camera, loaded.size, loaded.bounds),
            )
    return n
