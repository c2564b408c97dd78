"""Rendering the renders of one scene (preset + model + camera + frames)."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field

import numpy as np

from tonekit.presets import Preset, RenderSettings, load_preset

from .scene import RenderSpec, Scene, SceneError


@dataclass
class Rendered:
    """One render of a scene: its frames and everything that made them."""

    spec: RenderSpec
    preset: Preset
    settings: RenderSettings
    frames: list  # renderer.Frame, one per animation frame
    camera: object  # renderer.Camera
    model: list  # renderer.Mesh
    bounds: np.ndarray
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def frame(self):
        """The first (for a still, the only) frame."""
        return self.frames[0]

    @property
    def texture(self) -> np.ndarray:
        return self.settings.texture


def scene_camera(cam: dict, bounds: np.ndarray):
    """The scene's camera: :meth:`renderer.Camera.frame` of the bounds, distance scaled."""
    from renderer import Camera

    base = Camera.frame(
        bounds, direction=cam["direction"], fov=cam["fov"], up=cam["up"], margin=cam["margin"]
    )
    if cam["distance"] == 1.0:
        return base
    centre = np.asarray(base.target)
    offset = (np.asarray(base.eye) - centre) * cam["distance"]
    dist = float(np.linalg.norm(offset))
    radius = max(float(np.linalg.norm(bounds[1] - bounds[0])) / 2.0, 1e-6)
    return Camera(
        eye=tuple(centre + offset),
        target=base.target,
        up=base.up,
        fov=base.fov,
        near=max(dist - 1.5 * radius, dist * 1e-3),
        far=dist + 1.5 * radius,
    )


class ModelCache:
    """Models and their bounds, loaded once per gallery run."""

    def __init__(self):
        self._models: dict[str, tuple[list, np.ndarray]] = {}

    def get(self, name: str):
        from renderer import load_model, model_bounds

        if name not in self._models:
            model = load_model(name)
            self._models[name] = (model, model_bounds(model))
        return self._models[name]


def scene_preset(scene: Scene) -> Preset:
    """The scene's preset with the scene-wide overrides applied."""
    preset = load_preset(scene.preset_ref())
    return preset.override(scene.overrides) if scene.overrides else preset


def surface_depth_range(
    preset: Preset, renderer, model, camera, bounds, percentiles=(1.0, 99.0)
) -> tuple[float, float]:
    """Two percentiles of the visible surface's view depth (one AOV render)."""
    flat = np.ones((1, 1, 4), np.float32)  # depth does not depend on the texture
    s = preset.render_settings(camera=camera, bounds=bounds, texture=flat)
    fr = renderer.render(model, s.texture, camera=camera, lights=list(s.lights[0]), look=s.look)
    depth = fr.aovs["depth"][fr.aovs["coverage"] > 0.5]
    if depth.size == 0:
        raise SceneError("scene.depth_range: the model is not in view")
    lo, hi = np.percentile(depth, list(percentiles))
    return float(lo), float(max(hi, lo * 1.001))


def render_scene(scene: Scene, renderer, models: ModelCache, *, on_frame=None) -> dict:
    """Render every render of ``scene``; returns ``{name: Rendered}`` in file order."""
    base = scene_preset(scene)
    model, bounds = models.get(scene.model or base.model)
    camera = scene_camera(scene.camera, bounds)
    if scene.depth_range == "surface":
        z_min, z_max = surface_depth_range(
            base, renderer, model, camera, bounds, scene.depth_percentiles
        )
        base = base.override({"look.params.z_min": z_min, "look.params.z_max": z_max})
    textures: dict[str, np.ndarray] = {}
    out = {}
    for spec in scene.renders:
        preset = base.override(spec.overrides) if spec.overrides else base
        key = json.dumps(preset.to_dict()["texture"], sort_keys=True)
        if key not in textures:  # renders that share a recipe share the texture
            textures[key] = preset.make_texture(scene.texture_shape, seed=scene.seed)
        settings = preset.render_settings(camera=camera, bounds=bounds, texture=textures[key])
        t0 = time.perf_counter()
        frames = []
        for k in range(settings.frames):
            frames.append(
                renderer.render(
                    model,
                    settings.texture,
                    camera=camera,
                    lights=list(settings.lights[k]),
                    look=settings.look,
                    time=settings.times[k],
                )
            )
            if on_frame is not None:
                on_frame()
        out[spec.name] = Rendered(
            spec=spec,
            preset=preset,
            settings=settings,
            frames=frames,
            camera=camera,
            model=model,
            bounds=bounds,
            seconds=time.perf_counter() - t0,
        )
    return out


def frame_count(scene: Scene) -> int:
    """How many frames the scene renders (for the progress bar), without rendering."""
    base = scene_preset(scene)
    total = 0
    for spec in scene.renders:
        preset = base.override(spec.overrides) if spec.overrides else base
        total += preset.frames
    return total


def view_rotation(camera) -> np.ndarray:
    """(3, 3) world -> view rotation (rows: right, up, -forward)."""
    return np.asarray(camera.view_matrix())[:3, :3]


def world_positions(frame, camera) -> np.ndarray:
    """(H, W, 3) world position of the nearest surface per pixel, from the depth AOV."""
    depth = frame.aovs["depth"]
    h, w = depth.shape
    rays = camera.ray_directions((w, h))
    f = np.asarray(camera.forward)
    t = depth / np.clip(rays @ f, 1e-6, None)  # depth is along the view axis
    return np.asarray(camera.eye)[None, None, :] + rays * t[..., None]


def world_normals(frame, camera) -> np.ndarray:
    """(H, W, 3) world-space unit normal from the view-space normal AOV."""
    n = frame.aovs["normal"] @ view_rotation(camera)  # R^T n for each pixel
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    return n / np.clip(norm, 1e-9, None)


def angle_of_view(frame) -> np.ndarray:
    """X^2-Toon Eq. 1 per pixel, degrees: a = acos(-f . n); in view space -f . n = n_z."""
    return np.degrees(np.arccos(np.clip(frame.aovs["normal"][..., 2], -1.0, 1.0)))
