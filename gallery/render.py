"""Rendering the renders of one scene (preset + model + camera + frames)."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace

import numpy as np
from tonekit.generators.color import linear_to_srgb
from tonekit.renderer.camera import Camera
from tonekit.renderer.frame import Frame
from tonekit.renderer.mesh import model_bounds
from tonekit.renderer.models import load_model

from tonekit import io
from tonekit.passes import camera_from_json, read_passes, to_gbuffer
from tonekit.presets import Preset, RenderSettings, load_preset
from tonekit.scenes import SceneError as WorldError
from tonekit.scenes import load_scene_file
from tonekit.shading import renderer_for

from .scene import RenderSpec, Scene, SceneError


@dataclass
class Rendered:
    """One render of a scene: its frames and everything that made them."""

    spec: RenderSpec
    preset: Preset
    settings: RenderSettings
    frames: list  # tonekit.renderer.Frame, one per animation frame
    camera: object  # tonekit.renderer.Camera
    model: list  # tonekit.renderer.Mesh
    bounds: np.ndarray
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def frame(self):
        """The first (for a still, the only) frame."""
        return self.frames[0]

    @property
    def texture(self):
        """The tone texture (or art map); None for a world's render (each object has its
        own: ``extra["loaded"]``)."""
        return None if self.settings is None else self.settings.texture


def scene_camera(cam: dict, bounds: np.ndarray):
    """The scene's camera: :meth:`tonekit.renderer.Camera.frame` of the bounds, distance scaled."""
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


def orbit_camera(camera, degrees: float):
    """``camera`` turned by ``degrees`` about its up vector through its target (the eye
    moves on a circle around the target; the target, up, fov and clip planes stay)."""
    if degrees == 0.0:
        return camera
    axis = np.asarray(camera.up, np.float64)
    axis = axis / np.linalg.norm(axis)
    a = np.radians(degrees)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    rot = np.eye(3) + np.sin(a) * k + (1.0 - np.cos(a)) * (k @ k)  # Rodrigues
    target = np.asarray(camera.target, np.float64)
    eye = target + rot @ (np.asarray(camera.eye, np.float64) - target)
    return replace(camera, eye=tuple(float(v) for v in eye))


class ModelCache:
    """Models and their bounds, loaded once per gallery run."""

    def __init__(self):
        self._models: dict[tuple, tuple[list, np.ndarray]] = {}

    def get(self, name: str, *, up_axis: str = "y", crease_angle: float | None = None):
        """The model ``name`` loaded with these options, and its bounds."""
        key = (name, up_axis, crease_angle)
        if key not in self._models:
            model = load_model(name, up_axis=up_axis, crease_angle=crease_angle)
            self._models[key] = (model, model_bounds(model))
        return self._models[key]


def scene_preset(scene: Scene, preset: str = "") -> Preset:
    """The scene's preset (or ``preset``, a render's own) with the scene-wide overrides (and
    model options) applied."""
    preset = load_preset(scene.preset_ref(preset))
    changes = dict(scene.overrides)
    if scene.up_axis is not None:
        changes["preset.up_axis"] = scene.up_axis
    if scene.crease is not None:
        changes["preset.crease"] = scene.crease
    return preset.override(changes) if changes else preset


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


@dataclass
class Prepared:
    """What every render of a scene shares: its preset, model, camera and depth range."""

    base: Preset
    model: list
    bounds: np.ndarray
    camera: object
    depth_range: tuple[float, float] | None  # (z_min, z_max) with depth_range = "surface"
    passes: object = None  # tonekit.passes.Passes of a scene that shades passes
    gbuffer: object = None  # their tonekit.renderer.GBuffer


def prepare_passes(scene: Scene, base: Preset) -> Prepared:
    """A scene that shades render passes (``tonekit shade``): read them and their camera."""
    passes = read_passes(scene.passes, passes=scene.passes_map)
    camera = passes.camera
    if scene.passes_camera:
        camera, _ = camera_from_json(scene.passes_camera)
    if camera is None:
        raise SceneError(f"{scene.path}: scene.passes_camera: the passes hold no camera")
    gbuffer = to_gbuffer(passes, camera)
    points = gbuffer.world_positions(camera)
    covered = gbuffer.coverage_or_default() > 0
    bounds = np.stack([points[covered].min(axis=0), points[covered].max(axis=0)])
    return Prepared(base, [], bounds.astype(np.float64), camera, None, passes, gbuffer)


def beauty_frame(prepared: Prepared, name: str):
    """The passes file's own beauty pass (``<layer>.<name>.R/G/B/A``, linear) as a Frame."""
    channels, _ = io.read_layers(prepared.passes.path)
    prefix = prepared.passes.bound.prefix + name
    rgba = np.stack([channels[f"{prefix}.{c}"] for c in "RGBA"], axis=-1)
    rgba[..., :3] = linear_to_srgb(np.clip(rgba[..., :3], 0.0, 1.0))
    return Frame(color=np.clip(rgba, 0.0, 1.0).astype(np.float32))


def world_file(scene: Scene, spec: RenderSpec, control=None, *, size=None):
    """The scene file of a world's render (:class:`tonekit.scenes.SceneFile`): the figure's
    overrides, the render's, the control's (dotted keys of the scene file), at ``size``."""
    changes = [scene.overrides, spec.overrides]
    changes += [] if control is None else control.overrides_for(spec.name)
    try:
        world = load_scene_file(scene.world)
        for c in changes:
            if c:
                world = world.override(c)
        if size is not None:
            world = world.override({"render.size": [int(size[0]), int(size[1])]})
    except WorldError as exc:
        raise SceneError(f"{scene.path}: scene.world: {exc}") from None
    return world


def render_world(scene: Scene, renderer, *, control=None, on_frame=None) -> dict:
    """Every render of a world figure: its scene file loaded and drawn at the renderer's
    size, frame by frame, with AOVs. Returns ``{name: Rendered}``; each keeps the loaded
    scene (``extra["loaded"]``) and its file (``extra["world"]``)."""
    out = {}
    for spec in scene.renders:
        world = world_file(scene, spec, control, size=renderer.size)
        t0 = time.perf_counter()
        loaded = world.load()
        frames = []
        for k in range(loaded.frames):
            frames.append(loaded.render(renderer, k, aovs=True))
            if on_frame is not None:
                on_frame()
        out[spec.name] = Rendered(
            spec=spec,
            preset=loaded.objects[0].parts[0].preset,
            settings=None,
            frames=frames,
            camera=loaded.camera,
            model=[m for o in loaded.objects for m in o.meshes],
            bounds=loaded.bounds,
            seconds=time.perf_counter() - t0,
            extra={"loaded": loaded, "world": world},
        )
    return out


def prepare_scene(scene: Scene, renderer, models: ModelCache) -> Prepared:
    """Load the scene's preset and model, frame the camera, measure the surface's depth
    (nothing for a world: its scene file is loaded per render)."""
    if scene.world:
        return Prepared(None, [], np.zeros((2, 3)), None, None)
    base = scene_preset(scene)
    if scene.passes:
        return prepare_passes(scene, base)
    model, bounds = models.get(scene.model or base.model, **base.model_options())
    camera = scene_camera(scene.camera, bounds)
    z = None
    if scene.depth_range == "surface":
        if base.look().detail_source != "depth":
            raise SceneError(
                f"{scene.path}: scene.depth_range = 'surface' sets the depth map's z_min and "
                f"z_max, but the preset's detail_source is {base.look().detail_source!r}"
            )
        z = surface_depth_range(base, renderer, model, camera, bounds, scene.depth_percentiles)
    return Prepared(base, model, bounds, camera, z)


def render_preset(scene: Scene, prepared: Prepared, spec: RenderSpec, control=None) -> Preset:
    """The preset of one render: the scene's, then the render's overrides, then the
    control's; the surface depth range goes to every render that still uses depth."""
    preset = scene_preset(scene, spec.preset) if spec.preset else prepared.base
    changes = [spec.overrides] + ([] if control is None else control.overrides_for(spec.name))
    for c in changes:
        if c:
            preset = preset.override(c)
    if prepared.depth_range is not None and preset.look().detail_source == "depth":
        z_min, z_max = prepared.depth_range
        preset = preset.override({"look.params.z_min": z_min, "look.params.z_max": z_max})
    return preset


class TextureCache:
    """Tone textures by recipe, shape and seed: renders and controls that share one share it."""

    def __init__(self):
        self._textures: dict[str, np.ndarray] = {}

    def get(self, preset: Preset, shape, seed) -> np.ndarray:
        key = json.dumps([preset.to_dict()["texture"], shape, seed], sort_keys=True)
        if key not in self._textures:
            self._textures[key] = preset.make_texture(shape, seed=seed)
        return self._textures[key]


def render_scene(
    scene: Scene,
    renderer,
    models: ModelCache,
    *,
    control=None,
    prepared: Prepared | None = None,
    textures: TextureCache | None = None,
    on_frame=None,
) -> dict:
    """Render every render of ``scene`` (with ``control``'s overrides when given).

    Returns ``{name: Rendered}`` in file order.
    """
    if scene.world:
        return render_world(scene, renderer, control=control, on_frame=on_frame)
    prepared = prepared or prepare_scene(scene, renderer, models)
    textures = textures or TextureCache()
    model = prepared.model
    out = {}
    for spec in scene.renders:
        camera = orbit_camera(prepared.camera, spec.orbit)
        preset = render_preset(scene, prepared, spec, control)
        tex = textures.get(preset, scene.texture_shape, scene.seed)
        settings = preset.render_settings(camera=camera, bounds=prepared.bounds, texture=tex)
        t0 = time.perf_counter()
        frames = []
        for k in range(settings.frames):
            if prepared.gbuffer is not None:  # tonekit shade: the passes' own size
                frame = renderer_for(prepared.passes.size).shade(
                    prepared.gbuffer,
                    settings.texture,
                    camera=camera,
                    lights=list(settings.lights[k]),
                    look=settings.look,
                    time=settings.times[k],
                    bounds=prepared.bounds,
                )
            else:
                frame = renderer.render(
                    model,
                    settings.texture,
                    camera=camera,
                    lights=list(settings.lights[k]),
                    look=settings.look,
                    time=settings.times[k],
                )
            frames.append(frame)
            if on_frame is not None:
                on_frame()
        out[spec.name] = Rendered(
            spec=spec,
            preset=preset,
            settings=settings,
            frames=frames,
            camera=camera,
            model=model,
            bounds=prepared.bounds,
            seconds=time.perf_counter() - t0,
            extra={"gbuffer": prepared.gbuffer} if prepared.gbuffer is not None else {},
        )
    if scene.beauty and control is None:  # the other renderer's own picture, shown first
        first = next(iter(out.values()))
        beauty = Rendered(
            spec=RenderSpec(
                name="beauty", label=f"the passes' own {scene.beauty} pass", overrides={}, show=True
            ),
            preset=first.preset,
            settings=first.settings,
            frames=[beauty_frame(prepared, scene.beauty)],
            camera=prepared.camera,
            model=model,
            bounds=prepared.bounds,
        )
        out = {"beauty": beauty, **out}
    return out


def frame_count(scene: Scene) -> int:
    """How many frames the scene and its controls render (for the progress bar)."""
    if scene.world:
        return sum(
            world_file(scene, spec, control).frames
            for control in (None, *scene.controls)
            for spec in scene.renders
        )
    base = scene_preset(scene)
    total = 0
    for control in (None, *scene.controls):
        for spec in scene.renders:
            preset = scene_preset(scene, spec.preset) if spec.preset else base
            preset = preset.override(spec.overrides) if spec.overrides else preset
            for c in [] if control is None else control.overrides_for(spec.name):
                preset = preset.override(c)
            total += preset.frames
    return total
