"""The offscreen X-Toon renderer: it runs render plans (:mod:`tonekit.renderer.plan`).

:meth:`Renderer.render` and :meth:`Renderer.shade` build the plan of the frame (its passes,
targets, programs and uniforms, some of them rules of the frame context) and run it in one
EGL context: each pass draws into its targets with its state; a multisampled target is
resolved once per frame, only when a later pass samples it; the output and the AOV targets
are read back once each, into the arrays the :class:`Frame` holds.

The passes of a render (see :func:`tonekit.renderer.plan.render_plan`): the AOV pass
(single-sample, exact per pixel), the colour pass into a multisampled float target
(``opaque``, ``naive``, ``front`` with its depth pre-pass, ``layered`` OIT), and the output
pass: OIT resolve, outline from the AOVs, un-premultiply, sRGB.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import moderngl
import numpy as np

from .camera import DEFAULT_KEY_LIGHT, Camera, Light
from .drawable import Drawable, batches
from .errors import RendererError
from .frame import Frame
from .gbuffer import GBuffer, missing_passes
from .gpu import (
    LRU,
    GpuMesh,
    GpuTexture,
    Tracker,
    allocation_error,
    check_size_limits,
    create_context,
    premultiplied_linear,
    srgb_to_linear,
)
from .look import Look, LookError, look_defines, resolve_params
from .mesh import Mesh, model_bounds
from .models import smoothed_normals
from .plan import (
    SPECS,
    STANDARD_TARGETS,
    Draw,
    FrameContext,
    FrameSettings,
    Pass,
    PerMesh,
    Plan,
    PlanPart,
    Target,
    color_pass_defines,
    evaluate_rules,
    render_plan,
    scene_plan,
    shade_plan,
    shadow_slots,
    uniform_values,
    xtoon_uniforms,
)
from .programs import ProgramCache
from .rules import RuleError
from .sources import MAX_LIGHTS
from .tam import GpuArtMap, TonalArtMap
from .uniforms import ToneShape

__all__ = [
    "DEFAULT_KEY_LIGHT",
    "MAX_LIGHTS",
    "Renderer",
    "color_pass_defines",
    "look_defines",
    "xtoon_uniforms",
]

#: moderngl's blend factors by the plan's names.
_FACTORS = {
    "zero": moderngl.ZERO,
    "one": moderngl.ONE,
    "src_alpha": moderngl.SRC_ALPHA,
    "one_minus_src_alpha": moderngl.ONE_MINUS_SRC_ALPHA,
}
_DEPTH_FUNCS = {"less": "<", "lequal": "<="}
#: Output programs that write only the pixel they shade (no screen position read, no
#: derivatives): they can write the image upside down for a read-back without a flip.
_ROW_FREE = {"composite.frag.glsl"}
_PATTERNS = ("PATTERN_UV", "PATTERN_OBJECT", "PATTERN_SCREEN")


def _row_free(d: Draw) -> bool:
    """Whether a full-screen program reads nothing of its screen position but the pixel it
    writes (so it may write the image upside down): the output pass, and the deferred pass
    of a tone-space look (pattern spaces sample at the screen position, with derivatives)."""
    if d.fragment == "gbuffer.frag.glsl":
        return not any(f in d.defines for f in _PATTERNS)
    return d.fragment in _ROW_FREE


def _tone_shape(gtone) -> ToneShape:
    """What the plan needs of an uploaded tone texture or art map."""
    if isinstance(gtone, GpuArtMap):
        return ToneShape(tam=(gtone.levels, gtone.rows), tam_size=tuple(gtone.source.size))
    return ToneShape(frames=gtone.frames)


def _per_mesh_value(mesh: Mesh, what: str, obj: int):
    if what == "base_color":  # the material colour, linear rgb and alpha
        bc = np.asarray(mesh.base_color, dtype=np.float64)
        return (*srgb_to_linear(bc[:3]), bc[3])
    if what == "object_index":
        return float(obj)
    return np.eye(4) if what == "model_matrix" else np.eye(3)  # world-space vertices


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


def _check_scene(drawables, frame) -> tuple[list, FrameSettings]:
    """A scene's drawables (a non-empty list, unique names) and its frame settings."""
    if isinstance(drawables, Drawable) or not isinstance(drawables, Sequence):
        raise RendererError("drawables must be a list of tonekit.renderer.Drawable")
    if not drawables or not all(isinstance(d, Drawable) for d in drawables):
        raise RendererError("drawables must be a non-empty list of tonekit.renderer.Drawable")
    names = [d.name for d in drawables]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise RendererError(f"drawable names must be unique, got {', '.join(dup)} twice")
    frame = FrameSettings() if frame is None else frame
    if not isinstance(frame, FrameSettings):
        raise RendererError(f"frame must be a FrameSettings, got {type(frame).__name__}")
    return list(drawables), frame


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
        self._targets: dict[tuple, object] = {}  # (name, Target) -> texture / renderbuffer
        self._resolved: dict[tuple, object] = {}  # (name, Target) -> its resolve texture
        self._fbos: dict[tuple, moderngl.Framebuffer] = {}
        self._fullscreen: dict[tuple, moderngl.VertexArray] = {}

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
        """The single-sample targets every frame may use, made at once so that a size the
        driver cannot hold fails here, before any work."""
        white = np.ones((1, 1, 4), np.float32)
        self._white = self._own("texture", self.ctx.texture((1, 1), 4, white.tobytes(), dtype="f4"))
        for name, target in STANDARD_TARGETS.items():
            self._target(name, target)

    def _target(self, name: str, target: Target):
        """The GL object of a plan target (made on first use, kept): a texture for a
        single-sample colour target, a renderbuffer for a multisampled or depth one."""
        key = (name, target)
        obj = self._targets.get(key)
        if obj is not None:
            return obj
        ctx, size = self.ctx, tuple(target.size or self.size)
        if target.samples > ctx.max_samples:
            raise RendererError(
                f"samples={target.samples} exceeds this GPU's maximum of {ctx.max_samples}"
            )
        ms = 0 if target.samples == 1 else target.samples
        try:
            if target.kind == "shadow":  # sampled with depth comparison (sampler2DShadow)
                obj = self._own("texture", ctx.depth_texture(size))
                obj.compare_func = "<="
                obj.filter = (moderngl.LINEAR, moderngl.LINEAR)  # bilinear comparisons
                obj.repeat_x = obj.repeat_y = False
            elif target.kind == "depth":
                obj = self._own("renderbuffer", ctx.depth_renderbuffer(size, samples=ms))
            elif ms:
                obj = self._own(
                    "renderbuffer",
                    ctx.renderbuffer(size, target.components, samples=ms, dtype=target.dtype),
                )
            else:
                obj = self._own("texture", ctx.texture(size, target.components, dtype=target.dtype))
                obj.filter = (moderngl.NEAREST, moderngl.NEAREST)
        except moderngl.Error as exc:  # llvmpipe refuses single resources of a few GiB
            what = f"{target.samples}x multisampled colour target" if ms else "render targets"
            raise allocation_error(exc, size, what) from None
        self._targets[key] = obj
        return obj

    def _framebuffer(self, plan: Plan, colors: tuple[str, ...], depth: str | None):
        """A framebuffer of plan targets (cached): ``colors`` in attachment order, ``depth``."""
        key = (tuple((n, plan.targets[n]) for n in colors), depth and (depth, plan.targets[depth]))
        fbo = self._fbos.get(key)
        if fbo is None:
            attachments = [self._target(n, t) for n, t in key[0]]
            depth_obj = self._target(*key[1]) if depth else None
            fbo = self._own("framebuffer", self.ctx.framebuffer(attachments, depth_obj))
            self._fbos[key] = fbo
        return fbo

    def _sampled_texture(self, plan: Plan, name: str, resolved: set):
        """The texture a pass samples for target ``name``: itself, or for a multisampled
        target its resolve, made once per frame (``resolved`` holds this frame's)."""
        target = plan.targets[name]
        if target.samples == 1:
            return self._target(name, target)
        key = (name, target)
        tex = self._resolved.get(key)
        if tex is None:
            single = Target(target.kind, target.components, target.dtype, 1)
            tex = self._own("texture", self.ctx.texture(self.size, single.components,
                            dtype=single.dtype))  # fmt: skip
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._resolved[key] = tex
            self._fbos[("resolve", key)] = self._own("framebuffer", self.ctx.framebuffer([tex]))
        if name not in resolved:
            source = self._framebuffer(plan, (name,), None)
            self.ctx.copy_framebuffer(self._fbos[("resolve", key)], source)
            resolved.add(name)
        return tex

    def _gpu_mesh(self, mesh: Mesh) -> GpuMesh:
        # Keyed by the identity of the mesh's arrays, not of the Mesh: the model cache hands
        # out a new Mesh over the same read-only arrays for every load (a studio request),
        # and those are the same geometry. The cached GpuMesh holds its Mesh, so the arrays
        # stay alive and their ids cannot be reused while cached.
        fp = GpuMesh.fingerprint_of(mesh)
        return self._meshes.get(
            fp,
            lambda: GpuMesh(self.ctx, self.tracker, mesh),
            valid=lambda g: g.fingerprint == fp and GpuMesh.fingerprint_of(g.mesh) == fp,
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
        """Read the output and the AOV targets of the plan just run, each once, into the
        arrays the frame keeps: the AOVs are views into their target's array (rows
        flipped by the view when the target holds GL's bottom-up rows)."""
        plan = state.pop("plan")
        color = self._read_target(plan, plan.output)
        if color.strides[0] < 0:  # a program that keeps GL's row order wrote it
            color = np.ascontiguousarray(color)
        out_aovs = {}
        if aovs:
            raw: dict[str, np.ndarray] = {}
            for name, (target, first, count) in plan.aovs.items():
                if target not in raw:
                    raw[target] = self._read_target(plan, target)
                arr = raw[target]
                out_aovs[name] = arr[..., first] if count == 1 else arr[..., first : first + count]
        return Frame(color=color, aovs=out_aovs, info=state)

    def _read_target(self, plan: Plan, name: str) -> np.ndarray:
        """(H, W, C) float32 of a single-sample target, row 0 = top of the image."""
        target = plan.targets[name]
        w, h = self.size
        arr = np.empty((h, w, target.components), dtype=np.float32)
        self._target(name, target).read_into(arr)
        return arr if self._top_first.get(name) else arr[::-1]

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
        over ``gbuffer`` (:class:`tonekit.renderer.gbuffer.GBuffer`, world space, the renderer's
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
        if not isinstance(gbuffer, GBuffer):
            raise RendererError(
                f"gbuffer must be a tonekit.renderer.GBuffer, got {type(gbuffer).__name__}"
            )
        if gbuffer.size != self.size:
            raise RendererError(
                f"the passes are {gbuffer.size[0]}x{gbuffer.size[1]}, this renderer "
                f"{self.size[0]}x{self.size[1]}: make the Renderer at the passes' size"
            )
        if not isinstance(camera, Camera):
            raise RendererError(
                f"camera must be a tonekit.renderer.Camera, got {type(camera).__name__}"
            )
        look = Look() if look is None else look
        if not isinstance(look, Look):
            raise RendererError(f"look must be a tonekit.renderer.Look, got {type(look).__name__}")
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
            raise RendererError("lights must be a non-empty list of tonekit.renderer.Light")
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
        planes = {"gbuffer.normal": gbuffer.shading_normals(), "gbuffer.coverage": cov}
        if gbuffer.depth is not None:
            planes["gbuffer.depth"] = gbuffer.filled_depth()
        elif gbuffer.position is not None:
            planes["gbuffer.position"] = gbuffer.world_positions(camera)
        if look.pattern_space == "uv" and gbuffer.uv is None:
            raise RendererError("pattern_space 'uv' needs a uv pass; the passes have none")
        if gbuffer.uv is not None:
            planes["gbuffer.uv"] = gbuffer.uv
        if look.blend:
            planes["gbuffer.diffuse"] = gbuffer.diffuse
        if gbuffer.shadow is not None:
            planes["gbuffer.shadow"] = np.clip(gbuffer.shadow[..., 0], 0.0, 1.0)
        given = frozenset(k.split(".")[1] for k in planes)
        plan = shade_plan(look, _tone_shape(gtone), aovs=aovs, passes=given)
        textures = {k: self._pass_texture(planes[k]) for k in plan.inputs if k in planes}
        try:
            ctx = FrameContext(camera, bounds, tuple(lights), time, self.size)
            self._run(plan, ctx, {**textures, "tone": gtone.tex})
        finally:
            for tex in textures.values():
                tex.release()
        return {
            "params": params,
            "time": time,
            "camera": camera,
            "lights": lights,
            "look": look,
            "plan": plan,
        }

    def _pass_texture(self, arr: np.ndarray):
        h, w = arr.shape[:2]
        comps = 1 if arr.ndim == 2 else arr.shape[2]
        data = np.ascontiguousarray(arr, dtype=np.float32)  # as stored: the shader flips rows
        tex = self.ctx.texture((w, h), comps, data, dtype="f4")
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        return tex

    def _fullscreen_vao(self, prog):
        vao = self._fullscreen.get(prog.key)
        if vao is None:
            vao = self.tracker.made("vertex_array", self.ctx.vertex_array(prog.mglo, []))
            self._fullscreen[prog.key] = vao
        return vao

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
            raise RendererError(f"look must be a tonekit.renderer.Look, got {type(look).__name__}")
        return self._draw_frame(
            [Drawable(tuple(meshes), tone_texture, look)],
            camera=camera,
            lights=lights,
            time=time,
            aovs=aovs,
            frame=None,
        )

    @_in_context
    def render_scene(
        self,
        drawables: Sequence[Drawable],
        *,
        camera: Camera | None = None,
        lights: Sequence[Light] | None = None,
        time: float = 0.0,
        aovs: bool = True,
        frame: FrameSettings | None = None,
    ) -> Frame:
        """Render several objects, each with its own look and tone texture, in one frame.

        ``drawables`` (:class:`tonekit.renderer.drawable.Drawable`, world-space meshes) are
        drawn in one depth buffer: each with its own programs, tone texture or art map and
        shape abstraction; the frame's rules (depth and focus ranges, OIT depth, object-space
        pattern scale) read the scene's bounds, so one look means the same on every object.
        Drawables with an equal look and the same tone texture are one batch
        (:func:`tonekit.renderer.drawable.batches`). ``frame``
        (:class:`tonekit.renderer.plan.FrameSettings`): background, MSAA samples, outline
        (between objects too), shadow map size; the drawables' looks' own are not used.
        Lights with ``shadows`` cast them (at most four): each light's term of x is
        multiplied by its visibility (see the x sources in :mod:`tonekit.renderer.sources`),
        D is unchanged. ``camera``: default, every object framed.

        The frame's AOVs add ``object`` (the drawable's ``object`` index, -1 where none) and
        ``shadow`` (the key light's visibility at the nearest surface: 1 lit, 0 blocked;
        0 where none) to :meth:`render`'s.
        """
        drawables, frame = _check_scene(drawables, frame)
        state = self._draw_frame(
            drawables, camera=camera, lights=lights, time=time, aovs=aovs, frame=frame
        )
        return self._read_frame(state, aovs=aovs)

    @_in_context
    def draw_scene(
        self,
        drawables: Sequence[Drawable],
        *,
        camera: Camera | None = None,
        lights: Sequence[Light] | None = None,
        time: float = 0.0,
        aovs: bool = True,
        frame: FrameSettings | None = None,
        finish: bool = False,
    ) -> dict:
        """Run every GPU pass of :meth:`render_scene` without reading back (benchmarks).

        Returns the frame info dict. ``finish=True`` waits for the GPU (glFinish).
        """
        drawables, frame = _check_scene(drawables, frame)
        info = self._draw_frame(
            drawables, camera=camera, lights=lights, time=time, aovs=aovs, frame=frame
        )
        if finish:
            self.ctx.finish()
        return info

    def _draw_frame(self, drawables, *, camera, lights, time, aovs, frame) -> dict:
        """Draw ``drawables``; ``frame`` None: one object, the look's frame (:meth:`render`)."""
        single = frame is None
        tones = [self._tone_for(d.look, d.tone) for d in drawables]
        for d in drawables:
            if d.look.pattern_space == "uv" and any(m.uvs is None for m in d.meshes):
                names = ", ".join(m.name for m in d.meshes if m.uvs is None)
                raise RendererError(
                    f"pattern_space 'uv' needs texture coordinates; {names} has none "
                    "(pattern_space 'object' needs no UVs)"
                )
        every = [m for d in drawables for m in d.meshes]
        bounds = model_bounds(every).astype(np.float64)
        w, h = self.size
        if camera is None:
            camera = Camera.frame(bounds, aspect=w / h)
        elif not isinstance(camera, Camera):
            raise RendererError(
                f"camera must be a tonekit.renderer.Camera, got {type(camera).__name__}"
            )
        lights = default_lights(camera) if lights is None else list(lights)
        if not lights or not all(isinstance(li, Light) for li in lights):
            raise RendererError("lights must be a non-empty list of tonekit.renderer.Light")
        for d in drawables:
            if "u_light_count" in d.look.sources[0].uniforms and len(lights) > MAX_LIGHTS:
                raise RendererError(
                    f"x_source={d.look.x_source!r} loops over at most {MAX_LIGHTS} lights, got "
                    f"{len(lights)} (light_direction sources take any number)"
                )
        try:
            time = float(time)
        except (TypeError, ValueError):
            raise RendererError(f"time must be a number, got {time!r}") from None
        if not math.isfinite(time):
            raise RendererError(f"time must be finite, got {time!r}")
        if single:
            frame_settings = FrameSettings.of_look(drawables[0].look)
        else:
            frame_settings = frame
        try:
            slots = shadow_slots(lights, frame_settings.shadow_map_side(self.size))
        except LookError as exc:
            raise RendererError(str(exc)) from None
        groups = [[drawables[0]]] if single else batches(drawables)
        # Every mesh and tone texture of the frame stays uploaded while it is drawn.
        self._meshes.capacity = max(self._meshes.capacity, len(every))
        self._tones.capacity = max(self._tones.capacity, len(groups))
        tone_of = {id(d): t for d, t in zip(drawables, tones, strict=True)}
        parts, inputs, geometry, objects, params = [], {}, {}, {}, {}
        casters = []
        for group in groups:
            first = group[0]
            look = first.look
            gtone = self._gpu_tone(tone_of[id(first)])
            name = first.name
            tone_input = "tone" if single else f"tone.{name}"
            inputs[tone_input] = gtone.tex
            items = []
            for d in group:
                gmeshes = [self._gpu_mesh(m) for m in d.meshes]
                if look.shape == "smooth":
                    iterations = resolve_params(look, camera=camera, bounds=bounds)[
                        "smooth_iterations"
                    ]
                    self._upload_smooth(list(d.meshes), gmeshes, iterations)
                pairs = list(zip(d.meshes, gmeshes, [d.object] * len(gmeshes), strict=True))
                items += pairs
                if d.casts_shadows:
                    casters += pairs
            geometry[name] = items
            objects[name] = model_bounds([m for d in group for m in d.meshes]).astype(np.float64)
            params[name] = resolve_params(look, camera=camera, bounds=bounds)
            parts.append(
                PlanPart(name, look, _tone_shape(gtone), receives_shadows=first.receives_shadows)
            )
        geometry["casters"] = casters
        if not single:  # the shadow views are fitted to what casts (all of it, if nothing does)
            objects["casters"] = (
                model_bounds([m for m, _, _ in casters]).astype(np.float64) if casters else bounds
            )
        if single:
            look = drawables[0].look
            plan = render_plan(look, parts[0].tone, aovs=aovs, shadows=slots)
            geometry = {"model": geometry["model"], "casters": casters}
            objects = None
        else:
            plan = scene_plan(parts, frame_settings, aovs=aovs, shadows=slots)
        ctx = FrameContext(camera, bounds, tuple(lights), time, self.size)
        self._run(plan, ctx, inputs, meshes=geometry, objects=objects)
        info = {
            "params": params[parts[0].name] if single else params,
            "time": time,
            "camera": camera,
            "lights": lights,
            "look": drawables[0].look if single else frame_settings,
            "plan": plan,
        }
        if not single:
            info["batches"] = [[d.name for d in g] for g in groups]
        return info

    def _upload_smooth(self, meshes, gmeshes, iterations: int) -> None:
        for mesh, g in zip(meshes, gmeshes, strict=True):
            if g.smooth_key != iterations:
                g.set_smooth_normals(iterations, smoothed_normals(mesh, iterations=iterations))

    # ---- the plan executor ---------------------------------------------------------------
    def _run(
        self, plan: Plan, ctx: FrameContext, inputs: dict, *, meshes=None, objects=None
    ) -> None:
        """Run ``plan`` for the frame ``ctx``: ``inputs`` maps its input resources to GL
        textures, ``meshes`` each draw geometry (an object name) to its (Mesh, GpuMesh) or
        (Mesh, GpuMesh, object index) items, ``objects`` an object name to its bounds (for
        rule calls on that object)."""
        meshes = {
            k: [item if len(item) == 3 else (*item, 0) for item in items]
            for k, items in (meshes or {}).items()
        }
        try:
            results = evaluate_rules(plan, ctx, objects)
        except RuleError as exc:
            raise LookError(exc.where, exc.reason) from None
        resolved: set[str] = set()
        self._top_first = {}
        later: set[str] = set()
        sampled_after = []
        for p in reversed(plan.passes):  # what the passes after each one sample
            sampled_after.append(set(later))
            later |= p.samples()
        sampled_after.reverse()
        for p, after in zip(plan.passes, sampled_after, strict=True):
            # A full-screen pass whose targets are only read back writes them top row first.
            flip = (
                p.depth is None
                and not (set(p.targets) & after)
                and all(d.fullscreen and _row_free(d) for d in p.draws)
            )
            fbo = self._begin_pass(plan, p)
            for d in p.draws:
                self._run_draw(plan, d, results, inputs, resolved, meshes, flip=flip)
            if p.depth is not None and not p.state.depth_write:
                fbo.depth_mask = True
            for t in p.targets:
                self._top_first[t] = flip

    def _begin_pass(self, plan: Plan, p: Pass):
        """Bind the pass's framebuffer, clear it, set its state; returns what it draws into."""
        st, ctx = p.state, self.ctx
        fbo = self._framebuffer(plan, p.targets, p.depth)
        fbo.use()
        if st.clear_color is not None and st.clear_depth is None and p.depth is not None:
            # Colour only: the depth buffer holds the earlier passes' surfaces.
            colors = self._framebuffer(plan, p.targets, None)
            colors.use()
            colors.clear(*st.clear_color)
            fbo.use()
        elif st.clear_color is not None or st.clear_depth is not None:
            if p.depth is not None:
                fbo.depth_mask = True
            depth = 1.0 if st.clear_depth is None else st.clear_depth
            fbo.clear(*(st.clear_color or (0.0, 0.0, 0.0, 0.0)), depth=depth)
        if st.clear_color is not None:
            own = [t for t in p.targets if plan.targets[t].clear is not None]
            for t in own:  # a target with its own clear value (the object AOV's -1)
                single = self._framebuffer(plan, (t,), None)
                single.use()
                single.clear(*plan.targets[t].clear)
            if own:
                fbo.use()
        if not st.color_write:
            # Into the same depth buffer with no colour attachment (moderngl's color_mask
            # did not take effect on llvmpipe).
            fbo = self._framebuffer(plan, (), p.depth)
            fbo.use()
        flags = moderngl.NOTHING
        if st.depth_test is not None:
            flags |= moderngl.DEPTH_TEST
        if st.blend is not None:
            flags |= moderngl.BLEND
        if st.cull is not None:
            flags |= moderngl.CULL_FACE
        ctx.enable_only(flags)
        if st.depth_test is not None:
            ctx.depth_func = _DEPTH_FUNCS[st.depth_test]
        if p.depth is not None:
            fbo.depth_mask = st.depth_write
        if st.blend is not None:
            ctx.blend_func = tuple(_FACTORS[f] for f in st.blend)
        if st.cull is not None:
            ctx.cull_face = st.cull
        if st.viewport is not None:
            fbo.viewport = st.viewport
        elif fbo.viewport != (0, 0, *fbo.size):
            fbo.viewport = (0, 0, *fbo.size)
        return fbo

    def _run_draw(self, plan, d: Draw, results, inputs, resolved, meshes, *, flip: bool) -> None:
        defines = {**d.defines, "READBACK_TOP_FIRST": None} if flip else d.defines
        prog = self.programs.get(d.vertex, d.fragment, defines, SPECS[d.fragment])
        values = uniform_values(d, results)
        base_unit = None
        for unit, (sampler, res) in enumerate(d.textures.items()):
            values[sampler] = unit
            if res == "material.base_texture":
                base_unit = unit  # each mesh's own, bound below
            elif res in inputs:
                inputs[res].use(location=unit)
            else:
                self._sampled_texture(plan, res, resolved).use(location=unit)
        if d.fullscreen:
            prog.set(values)
            self._fullscreen_vao(prog).render(moderngl.TRIANGLES, vertices=3)
            return
        per_mesh = {k: v.what for k, v in d.uniforms.items() if isinstance(v, PerMesh)}
        for mesh, g, obj in meshes[d.geometry]:
            for name, what in per_mesh.items():
                values[name] = _per_mesh_value(mesh, what, obj)
            if base_unit is not None:
                (g.texture.tex if g.texture is not None else self._white).use(location=base_unit)
            prog.set(values)
            g.vao(prog).render(moderngl.TRIANGLES)
