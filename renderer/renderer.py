"""The offscreen X-Toon renderer.

Passes of one render (all offscreen, in one EGL context):

1. **AOV pass** (single-sample, so every value is exact per pixel): the nearest surface's
   x, D, alpha, coverage, view-space normal, depth and uv into three float32 targets (MRT).
2. **Colour pass** into a multisampled float target, premultiplied linear colour:
   ``opaque`` (no blending), ``naive`` (alpha blending, depth test + writes, index order:
   the paper's Fig. 11 artefact), ``front`` (depth pre-pass, then blend only fragments at
   the stored depth), ``layered`` (weighted blended OIT: accumulation + revealage).
3. **Resolve** the MSAA target, then a **composite** pass: OIT resolve, outline from the
   AOVs, un-premultiply and sRGB-encode into a float32 target that is read back.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import moderngl
import numpy as np

from .camera import Camera, Light
from .errors import RendererError
from .frame import Frame
from .gbuffer import GBuffer
from .gpu import (
    LRU,
    GpuMesh,
    GpuTexture,
    Tracker,
    allocation_error,
    create_context,
    premultiplied_linear,
    srgb_to_linear,
)
from .look import Look, look_defines, resolve_params
from .mesh import Mesh, model_bounds
from .models import smoothed_normals
from .programs import ProgramCache, UniformSpec
from .sources import BY_DEFINE, MAX_LIGHTS
from .tam import GpuArtMap, TonalArtMap
from .uniforms import ToneShape, composite_defines, frame_uniforms, outline_uniforms

#: The default key light, in camera axes (x right, y up, z toward the viewer): from the
#: upper left, slightly in front. Presets without lights use the same one.
DEFAULT_KEY_LIGHT = (-0.5, 0.7, 0.6)

__all__ = ["DEFAULT_KEY_LIGHT", "MAX_LIGHTS", "Renderer", "look_defines", "xtoon_uniforms"]

_TONE_UNIT, _BASE_UNIT = 0, 1
_BLEND_OVER = (
    moderngl.ONE,
    moderngl.ONE_MINUS_SRC_ALPHA,
    moderngl.ONE,
    moderngl.ONE_MINUS_SRC_ALPHA,
)
# OIT: rgb (and the weight target's r) add up; alpha multiplies dst by (1 - a): revealage.
_BLEND_OIT = (moderngl.ONE, moderngl.ONE, moderngl.ZERO, moderngl.ONE_MINUS_SRC_ALPHA)


def _flag_set(dset) -> set[str]:
    return {k for k, _ in dset}


_PATTERN_FLAGS = frozenset({"PATTERN_UV", "PATTERN_OBJECT", "PATTERN_SCREEN"})


def _animated(tone) -> bool:
    return isinstance(tone, np.ndarray) and tone.ndim == 4


def _tone_uniforms(flags: set[str]) -> set[str]:
    """The tone texture's uniforms: an art map's shape and scale, or an animation's frames."""
    if flags & _PATTERN_FLAGS:
        return {"u_tone", "u_tam_shape", "u_pattern_scale"}
    if "ANIMATED" not in flags:
        return {"u_tone"}
    if "XT_TONE_STRAIGHT" in flags:  # exports: the frames stacked in one image
        return {"u_tone", "u_tone_frames", "u_tone_frame_count"}
    return {"u_tone", "u_tone_frames"}


def _source_uniforms(flags: set[str]) -> set[str]:
    """The uniforms of every source (x, D, shape) a define set selects, from their tables."""
    return {u for flag in flags if flag in BY_DEFINE for u in BY_DEFINE[flag].uniforms}


def xtoon_uniforms(dset) -> UniformSpec:
    """Uniforms the uber-program requires for a define set: each pass's own, plus those of
    every source the set selects (read from the source tables, like the GLSL's #ifdefs)."""
    d = _flag_set(dset)
    req = {"u_view_proj"}
    optional = {"u_eye", "u_forward"}
    if "PASS_DEPTH" in d:
        return UniformSpec(frozenset(req), frozenset())
    req |= _tone_uniforms(d)
    req |= _source_uniforms(d)
    if "XT_MODEL_MATRIX" in d:  # exports
        req |= {"u_model", "u_normal_matrix"}
    if "USE_BLEND" in d:
        req |= {"u_base_texture", "u_base_color"}
    if "PASS_AOV" in d:
        req |= {"u_view", "u_eye", "u_forward"}
    if "PASS_OIT" in d:
        req |= {"u_oit_depth", "u_eye", "u_forward"}
    return UniformSpec(frozenset(req), frozenset(optional - req))


def gbuffer_uniforms(dset) -> UniformSpec:
    """Uniforms of the deferred pass: the passes, and those of the sources it selects."""
    d = _flag_set(dset)
    req = {"u_gb_normal", "u_gb_coverage", "u_view", "u_background"} | _tone_uniforms(d)
    if "GB_DEPTH" in d:
        req |= {"u_gb_depth", "u_ray_x", "u_ray_y", "u_eye", "u_forward"}
    elif "GB_POSITION" in d:
        req.add("u_gb_position")
    if "GB_UV" in d:
        req.add("u_gb_uv")
    req |= _source_uniforms(d)
    if "USE_BLEND" in d:
        req.add("u_gb_diffuse")
    return UniformSpec(frozenset(req), frozenset({"u_eye", "u_forward"} - req))


def composite_uniforms(dset) -> UniformSpec:
    d = _flag_set(dset)
    req = {"u_color"}
    if "COMPOSITE_OIT" in d:
        req |= {"u_oit_weight", "u_background"}
    if "USE_OUTLINE" in d:
        req |= {
            "u_aov_a",
            "u_aov_b",
            "u_outline_radius",
            "u_outline_r2",
            "u_outline_color",
            "u_depth_threshold",
            "u_normal_cos",
        }
    return UniformSpec(frozenset(req))


def color_pass_defines(look) -> dict[str, None]:
    """The colour pass's own defines (the exports write the same program): blended alpha
    modes write the tone's alpha, the opaque one alpha 1; layered writes the weighted
    blended OIT targets."""
    if look.alpha == "layered":
        return {"PASS_OIT": None}
    blended = look.alpha in ("naive", "front")
    return {"PASS_COLOR": None, **({"USE_ALPHA": None} if blended else {})}


def _as_meshes(model) -> list[Mesh]:
    if isinstance(model, Mesh):
        return [model]
    if isinstance(model, Sequence) and model and all(isinstance(m, Mesh) for m in model):
        return list(model)
    raise RendererError(
        f"model must be a Mesh or a non-empty list of Mesh (see renderer.load_model), "
        f"got {type(model).__name__}"
    )


def check_tone_texture(tex) -> np.ndarray:
    """Validate a tone texture: (H, W, 4) or (F, H, W, 4) float in [0, 1], finite."""
    if not isinstance(tex, np.ndarray):
        raise RendererError(f"tone texture must be a NumPy array, got {type(tex).__name__}")
    if tex.dtype.kind != "f":
        raise RendererError(f"tone texture must be float in [0, 1], got dtype {tex.dtype}")
    if tex.ndim not in (3, 4) or tex.shape[-1] != 4 or min(tex.shape[:-1]) < 1:
        raise RendererError(
            f"tone texture must be (H, W, 4) or (F, H, W, 4), got shape {tex.shape}"
        )
    if not np.isfinite(tex).all():
        raise RendererError("tone texture contains NaN or infinity")
    lo, hi = float(tex.min()), float(tex.max())
    if lo < -1e-6 or hi > 1 + 1e-6:
        raise RendererError(f"tone texture values must be in [0, 1], got [{lo:g}, {hi:g}]")
    return tex


def default_lights(camera: Camera) -> list[Light]:
    """A directional key light from the camera's upper left, slightly in front."""
    s, u, f = camera.basis()
    x, y, z = DEFAULT_KEY_LIGHT
    return [Light.directional(tuple(x * s + y * u - z * f))]


def _in_context(method):
    """Run a method with this renderer's context current (several renderers may coexist:
    creating or releasing one changes the current context of the thread)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        if self._released:
            raise RendererError("this Renderer has been released")
        with self.ctx:
            return method(self, *args, **kwargs)

    return wrapper


def _check_size(size) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in size)
        ok = (w, h) == tuple(size)
    except (TypeError, ValueError):
        ok = False
    if not ok or not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise RendererError(f"size must be (width, height), integers in [1, 16384], got {size!r}")
    return w, h


class Renderer:
    """Offscreen X-Toon renderer with a fixed framebuffer size. A context manager.

    Parameters
    ----------
    size : (width, height) in pixels.
    backend : moderngl context backend, ``"egl"`` (headless; default) or None (platform default).
    mesh_cache, texture_cache : how many meshes / tone textures stay uploaded (LRU).

    Examples
    --------
    >>> import numpy as np
    >>> from tonekit.renderer import Renderer, Mesh
    >>> quad = Mesh(positions=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
    ...             normals=[[0, 0, 1]] * 4, indices=[[0, 1, 2], [0, 2, 3]])
    >>> tone = np.ones((4, 8, 4), np.float32)
    >>> with Renderer(size=(16, 16)) as r:
    ...     frame = r.render(quad, tone)
    >>> frame.color.shape
    (16, 16, 4)
    """

    def __init__(
        self,
        size=(512, 512),
        *,
        backend: str | None = "egl",
        mesh_cache: int = 32,
        texture_cache: int = 8,
    ):
        self.size = _check_size(size)
        self._released = False
        self.ctx = create_context(backend)
        self.tracker = Tracker()
        self.programs = ProgramCache(self.ctx)
        self._meshes = LRU(mesh_cache)
        self._tones = LRU(texture_cache)
        self._objs: list[tuple[str, object]] = []
        self._msaa: dict[int, dict] = {}
        self._fullscreen: dict[tuple, moderngl.VertexArray] = {}
        from .gpu import allocation_error, check_size_limits

        try:
            with self.ctx:
                # The driver's limits first, so nothing is allocated for an impossible size.
                check_size_limits(self.size, self.ctx.info)
                try:
                    self._make_targets()
                except moderngl.Error as exc:
                    raise allocation_error(exc, self.size, "render targets") from None
        except BaseException:
            self.release()
            raise

    # ---- resources -------------------------------------------------------------------------
    def _own(self, kind: str, obj):
        self._objs.append((kind, obj))
        return self.tracker.made(kind, obj)

    def _make_targets(self) -> None:
        ctx, size = self.ctx, self.size
        self._aov_tex = [self._own("texture", ctx.texture(size, 4, dtype="f4")) for _ in range(3)]
        for t in self._aov_tex:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._aov_fbo = self._own(
            "framebuffer",
            ctx.framebuffer(self._aov_tex, self._own("renderbuffer", ctx.depth_renderbuffer(size))),
        )
        self._resolve_tex = [
            self._own("texture", ctx.texture(size, 4, dtype="f4")) for _ in range(2)
        ]
        for t in self._resolve_tex:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._resolve_color = self._own("framebuffer", ctx.framebuffer(self._resolve_tex[:1]))
        self._resolve_oit = self._own("framebuffer", ctx.framebuffer(self._resolve_tex))
        self._out_tex = self._own("texture", ctx.texture(size, 4, dtype="f4"))
        self._out_fbo = self._own("framebuffer", ctx.framebuffer([self._out_tex]))
        white = np.ones((1, 1, 4), np.float32)
        self._white = self._own("texture", ctx.texture((1, 1), 4, white.tobytes(), dtype="f4"))

    def _msaa_targets(self, samples: int) -> dict:
        t = self._msaa.get(samples)
        if t is None:
            if samples > self.ctx.max_samples:
                raise RendererError(
                    f"samples={samples} exceeds this GPU's maximum of {self.ctx.max_samples}"
                )
            ctx, size, ms = self.ctx, self.size, (0 if samples == 1 else samples)
            try:
                color = self._own("renderbuffer", ctx.renderbuffer(size, 4, samples=ms, dtype="f4"))
                weight = self._own(
                    "renderbuffer", ctx.renderbuffer(size, 4, samples=ms, dtype="f4")
                )
                depth = self._own("renderbuffer", ctx.depth_renderbuffer(size, samples=ms))
                t = {
                    "color": self._own("framebuffer", ctx.framebuffer([color], depth)),
                    "oit": self._own("framebuffer", ctx.framebuffer([color, weight])),
                    # The depth pre-pass draws into this (same depth buffer, no colour):
                    # moderngl's color_mask did not take effect on llvmpipe.
                    "depth": self._own("framebuffer", ctx.framebuffer(depth_attachment=depth)),
                }
            except moderngl.Error as exc:  # llvmpipe refuses single resources of a few GiB
                raise allocation_error(
                    exc, size, f"{samples}x multisampled colour target"
                ) from None
            self._msaa[samples] = t
        return t

    def _gpu_mesh(self, mesh: Mesh) -> GpuMesh:
        fp = GpuMesh.fingerprint_of(mesh)
        return self._meshes.get(
            id(mesh),
            lambda: GpuMesh(self.ctx, self.tracker, mesh),
            valid=lambda g: g.mesh is mesh and g.fingerprint == fp,
        )

    def _gpu_tone(self, tex):
        if isinstance(tex, TonalArtMap):
            make = lambda: GpuArtMap(  # noqa: E731
                self.ctx, self.tracker, tex, premultiply=premultiplied_linear
            )
        else:
            make = lambda: GpuTexture(self.ctx, self.tracker, tex, kind="tone")  # noqa: E731
        return self._tones.get(id(tex), make, valid=lambda g: g.source is tex)

    @staticmethod
    def _tone_for(look, tone_texture):
        """The tone texture a look samples: a tonal art map in the pattern spaces."""
        if look.pattern_space == "tone":
            if isinstance(tone_texture, TonalArtMap):
                raise RendererError(
                    "a tonal art map is sampled in a pattern space: give pattern_space "
                    "'uv', 'object' or 'screen' (tone space takes an (H, W, 4) texture)"
                )
            return check_tone_texture(tone_texture)
        if isinstance(tone_texture, TonalArtMap):
            return tone_texture
        if isinstance(tone_texture, np.ndarray) and tone_texture.ndim in (4, 5):
            return TonalArtMap(tone_texture)
        raise RendererError(
            f"pattern_space {look.pattern_space!r} samples a tonal art map (a TonalArtMap, or "
            f"(L, H, W, 4) levels), got {type(tone_texture).__name__} "
            f"{getattr(tone_texture, 'shape', '')}"
        )

    @_in_context
    def clear_cache(self) -> None:
        """Forget every uploaded mesh and texture (after changing inputs in place)."""
        self._meshes.release()
        self._tones.release()

    @property
    def gl_info(self) -> dict[str, str]:
        """GL_RENDERER, GL_VERSION, ... of this renderer's context."""
        with self.ctx:
            return dict(self.ctx.info)

    def live_objects(self) -> dict[str, int]:
        """Live GL objects this renderer made, by kind (programs included)."""
        out = {k: v for k, v in self.tracker.live.items() if v}
        out["program"] = len(self.programs)
        return out

    def release(self) -> None:
        """Free every GL object and the context. Idempotent."""
        if self._released:
            return
        self._released = True
        with self.ctx:
            self._meshes.release()
            self._tones.release()
            for vao in self._fullscreen.values():
                vao.release()
                self.tracker.freed("vertex_array")
            self._fullscreen.clear()
            self.programs.release()
            for kind, obj in reversed(self._objs):
                obj.release()
                self.tracker.freed(kind)
            self._objs = []
        self.ctx.release()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    # ---- rendering -------------------------------------------------------------------------
    @_in_context
    def render(
        self,
        model,
        tone_texture,
        *,
        camera: Camera | None = None,
        lights: Sequence[Light] | None = None,
        look: Look | None = None,
        time: float = 0.0,
        aovs: bool = True,
    ) -> Frame:
        """Render ``model`` (Mesh or list of Mesh) with ``tone_texture``; returns a :class:`Frame`.

        Parameters
        ----------
        tone_texture : (H, W, 4) float sRGB straight alpha (row 0 = full detail, column 0 =
            unlit), or (F, H, W, 4) animated, sampled at ``time`` (in frames, linear between
            frames floor(t) and floor(t)+1, wrapping so sequences loop).
        camera : default :meth:`Camera.frame` of the model bounds.
        lights : default :func:`default_lights`; the first is the key light.
        look : default ``Look()``.
        aovs : also render and read back the AOVs.
        """
        state = self._draw(
            model, tone_texture, camera=camera, lights=lights, look=look, time=time, aovs=aovs
        )
        return self._read_frame(state, aovs=aovs)

    def _read_frame(self, state: dict, *, aovs: bool) -> Frame:
        color = self._read(self._out_fbo, 0)
        out_aovs = {}
        if aovs:
            a, b, c = (self._read(self._aov_fbo, i) for i in range(3))
            out_aovs = {
                "alpha": a[..., 2].copy(),
                "x": a[..., 0].copy(),
                "D": a[..., 1].copy(),
                "depth": b[..., 3].copy(),
                "normal": b[..., :3].copy(),
                "coverage": a[..., 3].copy(),
                "uv": c[..., :2].copy(),
            }
        return Frame(color=color, aovs=out_aovs, info=state)

    @_in_context
    def shade(
        self,
        gbuffer: GBuffer,
        tone_texture,
        *,
        camera: Camera,
        lights: Sequence[Light] | None = None,
        look: Look | None = None,
        time: float = 0.0,
        aovs: bool = True,
        bounds=None,
    ) -> Frame:
        """Deferred X-Toon: shade G-buffer passes instead of a mesh; returns a :class:`Frame`.

        The same x and D functions as :meth:`render` (``xtoon.glsl``), a full-screen pass
        over ``gbuffer`` (:class:`renderer.gbuffer.GBuffer`, world space, the renderer's
        size). ``camera`` is the camera the passes were rendered with. The passes are the
        front surface only, so ``look.alpha`` is ``opaque`` (alpha = coverage) or ``front``
        (alpha = tone alpha x coverage); ``naive`` and ``layered`` need the hidden
        surfaces and are refused. Shape abstraction and per-vertex evaluation need a mesh.
        ``look.blend`` multiplies by the diffuse colour pass in linear light.
        ``bounds`` ((2, 3) world min/max) sets the automatic parameters (depth range,
        focus) as :meth:`render` does from the model's bounds; default: the bounds of
        the covered pixels' points.

        Examples
        --------
        >>> import numpy as np
        >>> from tonekit.renderer import Camera, GBuffer, Renderer
        >>> n = np.zeros((8, 8, 3), np.float32); n[..., 2] = 1
        >>> cam = Camera(eye=(0, 0, 3), target=(0, 0, 0))
        >>> with Renderer(size=(8, 8)) as r:
        ...     f = r.shade(GBuffer(normal=n, depth=np.full((8, 8), 3.0)),
        ...                 np.ones((4, 8, 4), np.float32), camera=cam)
        >>> f.color.shape, float(f.aovs["coverage"].min())
        ((8, 8, 4), 1.0)
        """
        state = self._shade(
            gbuffer,
            tone_texture,
            camera=camera,
            lights=lights,
            look=look,
            time=time,
            bounds=bounds,
            aovs=aovs,
        )
        return self._read_frame(state, aovs=aovs)

    def _shade(self, gbuffer, tone_texture, *, camera, lights, look, time, bounds, aovs) -> dict:
        from .gbuffer import missing_passes

        if not isinstance(gbuffer, GBuffer):
            raise RendererError(f"gbuffer must be a renderer.GBuffer, got {type(gbuffer).__name__}")
        if gbuffer.size != self.size:
            raise RendererError(
                f"the passes are {gbuffer.size[0]}x{gbuffer.size[1]}, this renderer "
                f"{self.size[0]}x{self.size[1]}: make the Renderer at the passes' size"
            )
        if not isinstance(camera, Camera):
            raise RendererError(f"camera must be a renderer.Camera, got {type(camera).__name__}")
        look = Look() if look is None else look
        if not isinstance(look, Look):
            raise RendererError(f"look must be a renderer.Look, got {type(look).__name__}")
        if look.alpha in ("naive", "layered"):
            raise RendererError(
                f"alpha {look.alpha!r} blends the hidden surfaces, which passes do not have "
                "(they hold the front surface): use 'front' (or 'opaque')"
            )
        if look.shape is not None or look.per_vertex:
            what = f"shape {look.shape!r}" if look.shape else "per_vertex"
            raise RendererError(f"{what} needs a mesh; passes are shaded per pixel")
        tone = self._tone_for(look, tone_texture)
        lights = default_lights(camera) if lights is None else list(lights)
        if not lights or not all(isinstance(li, Light) for li in lights):
            raise RendererError("lights must be a non-empty list of renderer.Light")
        why = missing_passes(look, gbuffer, lights)
        if why is not None:
            raise RendererError(why)
        time = float(time)
        if not math.isfinite(time):
            raise RendererError(f"time must be finite, got {time!r}")
        cov = gbuffer.coverage_or_default()
        if bounds is None:
            positions = gbuffer.world_positions(camera)
            valid = positions[cov > 0] if positions is not None else np.zeros((0, 3))
            bounds = (
                np.stack([valid.min(axis=0), valid.max(axis=0)]) if valid.size else np.zeros((2, 3))
            )
        bounds = np.asarray(bounds, dtype=np.float64)
        if bounds.shape != (2, 3) or not np.isfinite(bounds).all():
            raise RendererError(f"bounds must be (2, 3) finite world min/max, got {bounds!r}")
        params = resolve_params(look, camera=camera, bounds=bounds)
        gtone = self._gpu_tone(tone)
        uniforms = self._uniforms(look, params, camera, lights, bounds, gtone, time)
        defines = {**look_defines(look, animated=_animated(tone))}
        if look.alpha == "front":
            defines["USE_ALPHA"] = None
        planes = {"u_gb_normal": gbuffer.shading_normals(), "u_gb_coverage": cov}
        if gbuffer.depth is not None:  # the shader rebuilds P = eye + depth * ray
            defines["GB_DEPTH"] = None
            planes["u_gb_depth"] = gbuffer.filled_depth()
            s, u, _ = camera.basis()
            t = math.tan(math.radians(camera.fov) / 2.0)
            uniforms["u_ray_x"] = s * t * (self.size[0] / self.size[1])
            uniforms["u_ray_y"] = u * t
        elif gbuffer.position is not None:
            defines["GB_POSITION"] = None
            planes["u_gb_position"] = gbuffer.world_positions(camera)
        direct = look.outline is None  # no outline: the pass writes the final colour itself
        if direct:
            defines["GB_DIRECT"] = None
        if look.pattern_space == "uv" and gbuffer.uv is None:
            raise RendererError("pattern_space 'uv' needs a uv pass; the passes have none")
        if gbuffer.uv is not None and (aovs or not direct or look.pattern_space == "uv"):
            defines["GB_UV"] = None
            planes["u_gb_uv"] = gbuffer.uv
        if look.blend:
            planes["u_gb_diffuse"] = gbuffer.diffuse
        textures = [self._pass_texture(arr) for arr in planes.values()]
        try:
            for unit, tex in enumerate(textures, start=2):
                tex.use(location=unit)
            gtone.tex.use(location=_TONE_UNIT)
            bg = np.asarray(look.background, dtype=np.float64)
            bg_premult = (*(srgb_to_linear(bg[:3]) * bg[3]), bg[3])
            prog = self.programs.get(
                "fullscreen.vert.glsl", "gbuffer.frag.glsl", defines, gbuffer_uniforms
            )
            wanted = prog.spec.required | prog.spec.optional
            values = {k: v for k, v in uniforms.items() if k in wanted}
            values.update({name: unit for unit, name in enumerate(planes, start=2)})
            values["u_background"] = bg_premult
            prog.set(values)
            fbo = self._gbuffer_fbo(direct=direct, aovs=aovs)
            fbo.use()
            self.ctx.enable_only(moderngl.NOTHING)
            self._fullscreen_vao(prog).render(moderngl.TRIANGLES, vertices=3)
            if not direct:
                self._composite(look, bg_premult)
        finally:
            for tex in textures:
                tex.release()
        return {"params": params, "time": time, "camera": camera, "lights": lights, "look": look}

    def _pass_texture(self, arr: np.ndarray):
        h, w = arr.shape[:2]
        comps = 1 if arr.ndim == 2 else arr.shape[2]
        data = np.ascontiguousarray(arr, dtype=np.float32)  # as stored: the shader flips rows
        tex = self.ctx.texture((w, h), comps, data, dtype="f4")
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        return tex

    def _gbuffer_fbo(self, *, direct: bool, aovs: bool):
        """Targets of the deferred pass: the output itself (direct) or the composite's input,
        and the AOV targets when they are read back or drawn from (outline)."""
        fbos = self.__dict__.setdefault("_gb_fbos", {})
        key = (direct, aovs or not direct)
        if key not in fbos:
            first = self._out_tex if direct else self._resolve_tex[0]
            attachments = [first, *self._aov_tex] if key[1] else [first]
            fbos[key] = self._own("framebuffer", self.ctx.framebuffer(attachments))
        return fbos[key]

    def _fullscreen_vao(self, prog):
        vao = self._fullscreen.get(prog.key)
        if vao is None:
            vao = self.tracker.made("vertex_array", self.ctx.vertex_array(prog.mglo, []))
            self._fullscreen[prog.key] = vao
        return vao

    def _read(self, fbo, attachment: int) -> np.ndarray:
        w, h = self.size
        raw = fbo.read(components=4, dtype="f4", attachment=attachment)
        # glReadPixels returns the bottom row first: flip so row 0 = top.
        return np.frombuffer(raw, dtype=np.float32).reshape(h, w, 4)[::-1].copy()

    @_in_context
    def draw(
        self,
        model,
        tone_texture,
        *,
        camera: Camera | None = None,
        lights: Sequence[Light] | None = None,
        look: Look | None = None,
        time: float = 0.0,
        aovs: bool = True,
        finish: bool = False,
    ) -> dict:
        """Run every GPU pass of :meth:`render` without reading back (benchmarks).

        Returns the frame info dict. ``finish=True`` waits for the GPU (glFinish).
        """
        info = self._draw(
            model, tone_texture, camera=camera, lights=lights, look=look, time=time, aovs=aovs
        )
        if finish:
            self.ctx.finish()
        return info

    def _draw(self, model, tone_texture, *, camera, lights, look, time, aovs) -> dict:
        meshes = _as_meshes(model)
        look = Look() if look is None else look
        if not isinstance(look, Look):
            raise RendererError(f"look must be a renderer.Look, got {type(look).__name__}")
        tone = self._tone_for(look, tone_texture)
        if look.pattern_space == "uv" and any(m.uvs is None for m in meshes):
            names = ", ".join(m.name for m in meshes if m.uvs is None)
            raise RendererError(
                f"pattern_space 'uv' needs texture coordinates; {names} has none "
                "(pattern_space 'object' needs no UVs)"
            )
        bounds = model_bounds(meshes).astype(np.float64)
        w, h = self.size
        if camera is None:
            camera = Camera.frame(bounds, aspect=w / h)
        elif not isinstance(camera, Camera):
            raise RendererError(f"camera must be a renderer.Camera, got {type(camera).__name__}")
        lights = default_lights(camera) if lights is None else list(lights)
        if not lights or not all(isinstance(li, Light) for li in lights):
            raise RendererError("lights must be a non-empty list of renderer.Light")
        if "u_light_count" in look.sources[0].uniforms and len(lights) > MAX_LIGHTS:
            raise RendererError(
                f"x_source={look.x_source!r} loops over at most {MAX_LIGHTS} lights, got "
                f"{len(lights)} (light_direction sources take any number)"
            )
        try:
            time = float(time)
        except (TypeError, ValueError):
            raise RendererError(f"time must be a number, got {time!r}") from None
        if not math.isfinite(time):
            raise RendererError(f"time must be finite, got {time!r}")
        params = resolve_params(look, camera=camera, bounds=bounds)
        animated = _animated(tone)
        gtone = self._gpu_tone(tone)
        gmeshes = [self._gpu_mesh(m) for m in meshes]
        if look.shape == "smooth":
            self._upload_smooth(meshes, gmeshes, params["smooth_iterations"])

        uniforms = self._uniforms(look, params, camera, lights, bounds, gtone, time)
        base = look_defines(look, animated=animated)
        gtone.tex.use(location=_TONE_UNIT)
        ctx = self.ctx
        if aovs or look.outline is not None:
            self._aov_fbo.use()
            self._aov_fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            ctx.enable_only(moderngl.DEPTH_TEST)
            ctx.depth_func = "<"
            self._aov_fbo.depth_mask = True
            self._draw_meshes({**base, "PASS_AOV": None}, meshes, gmeshes, uniforms)

        targets = self._msaa_targets(look.samples)
        bg = np.asarray(look.background, dtype=np.float64)
        bg_premult = (*(srgb_to_linear(bg[:3]) * bg[3]), bg[3])
        if look.alpha == "layered":
            fbo = targets["oit"]
            fbo.use()
            fbo.clear(0.0, 0.0, 0.0, 1.0)  # accum 0, revealage 1; weight target r = 0
            ctx.enable_only(moderngl.BLEND)
            ctx.blend_func = _BLEND_OIT
            self._draw_meshes({**base, **color_pass_defines(look)}, meshes, gmeshes, uniforms)
            ctx.copy_framebuffer(self._resolve_oit, fbo)
        else:
            fbo = targets["color"]
            fbo.use()
            fbo.clear(*bg_premult, depth=1.0)
            fbo.depth_mask = True
            ctx.depth_func = "<"
            defines = {**base, **color_pass_defines(look)}
            if look.alpha == "opaque":
                ctx.enable_only(moderngl.DEPTH_TEST)
            else:
                if look.alpha == "front":
                    # Depth pre-pass: only the nearest surface survives the LEQUAL test below.
                    ctx.enable_only(moderngl.DEPTH_TEST)
                    targets["depth"].use()
                    targets["depth"].depth_mask = True
                    self._draw_meshes({"PASS_DEPTH": None}, meshes, gmeshes, uniforms)
                    fbo.use()
                    fbo.depth_mask = False
                    ctx.depth_func = "<="
                ctx.enable_only(moderngl.DEPTH_TEST | moderngl.BLEND)
                ctx.blend_func = _BLEND_OVER
            self._draw_meshes(defines, meshes, gmeshes, uniforms)
            fbo.depth_mask = True
            ctx.copy_framebuffer(self._resolve_color, fbo)

        self._composite(look, bg_premult)
        return {"params": params, "time": time, "camera": camera, "lights": lights, "look": look}

    def _upload_smooth(self, meshes, gmeshes, iterations: int) -> None:
        for mesh, g in zip(meshes, gmeshes, strict=True):
            if g.smooth_key != iterations:
                g.set_smooth_normals(iterations, smoothed_normals(mesh, iterations=iterations))

    def _draw_meshes(self, defines, meshes, gmeshes, uniforms) -> None:
        prog = self.programs.get("xtoon.vert.glsl", "xtoon.frag.glsl", defines, xtoon_uniforms)
        wanted = prog.spec.required | prog.spec.optional
        common = {k: v for k, v in uniforms.items() if k in wanted}
        for mesh, g in zip(meshes, gmeshes, strict=True):
            values = dict(common)
            if "u_base_color" in wanted:
                bc = np.asarray(mesh.base_color, dtype=np.float64)
                values["u_base_color"] = (*srgb_to_linear(bc[:3]), bc[3])
                (g.texture.tex if g.texture is not None else self._white).use(location=_BASE_UNIT)
            prog.set(values)
            g.vao(prog).render(moderngl.TRIANGLES)

    def _uniforms(self, look, params, camera, lights, bounds, gtone, time) -> dict:
        if isinstance(gtone, GpuArtMap):
            tone = ToneShape(tam=(gtone.levels, gtone.rows), tam_size=tuple(gtone.source.size))
        else:
            tone = ToneShape(frames=gtone.frames)
        u = frame_uniforms(look, params, camera, lights, bounds, self.size, tone=tone, time=time)
        u["u_tone"], u["u_base_texture"] = _TONE_UNIT, _BASE_UNIT
        return u

    def _composite(self, look: Look, bg_premult) -> None:
        prog = self.programs.get(
            "fullscreen.vert.glsl",
            "composite.frag.glsl",
            composite_defines(look),
            composite_uniforms,
        )
        values: dict[str, object] = {"u_color": 0}
        self._resolve_tex[0].use(location=0)
        if look.alpha == "layered":
            self._resolve_tex[1].use(location=1)
            values.update(u_oit_weight=1, u_background=bg_premult)
        if look.outline is not None:
            self._aov_tex[0].use(location=2)
            self._aov_tex[1].use(location=3)
            values.update(u_aov_a=2, u_aov_b=3, **outline_uniforms(look.outline))
        prog.set(values)
        self._out_fbo.use()
        self.ctx.enable_only(moderngl.NOTHING)
        self._fullscreen_vao(prog).render(moderngl.TRIANGLES, vertices=3)
