"""GPU-side wrappers: the EGL context, uploaded meshes and textures, an LRU that releases.

Every wrapper has an idempotent ``release()``; nothing relies on ``__del__``.
Uploads are cached by the *identity* of the input object (a strong reference is kept,
so the id cannot be reused while cached): pass the same array again, or a Mesh over the
same arrays (the same Mesh, or a new one the model cache made), and nothing is
re-uploaded. Arrays are treated as immutable while cached -- after changing one in
place call :meth:`tonekit.renderer.Renderer.clear_cache`.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable

import moderngl
import numpy as np

from .errors import EGL_PACKAGES, RendererError
from .mesh import Mesh


def create_context(backend: str | None = "egl") -> moderngl.Context:
    """A headless OpenGL 3.3+ context; :class:`RendererError` naming the packages if none."""
    kwargs = {"require": 330, "standalone": True}
    if backend is not None:
        kwargs["backend"] = backend
    try:
        ctx = moderngl.create_context(**kwargs)
    except Exception as exc:  # moderngl/glcontext raise bare Exception subclasses
        raise RendererError(
            f"cannot create a headless OpenGL 3.3 context (backend={backend!r}): {exc}. "
            f"Install EGL and Mesa: {EGL_PACKAGES}"
        ) from exc
    return ctx


#: Bytes per pixel of the renderer's single-sample targets
#: (``tonekit.renderer.plan.STANDARD_TARGETS``, made by the constructor): the AOV MRT (2 RGBA + 1 RG
#: float32) and its depth, the RGBA float32 output. Depth buffers count 4 bytes (24-bit depth,
#: padded).
SINGLE_TARGET_BYTES_PER_PIXEL = 2 * 16 + 8 + 4 + 16
#: Bytes per pixel *per sample* of the colour-pass targets of a sample count: colour and OIT
#: weight (RGBA float32) and depth (``samples=1``: single-sample, sampled directly).
MSAA_TARGET_BYTES_PER_SAMPLE = 2 * 16 + 4
#: Bytes per pixel of the resolve textures of a multisampled colour pass (colour, OIT weight).
RESOLVE_BYTES_PER_PIXEL = 2 * 16
#: Bytes per pixel of one read-back :class:`~tonekit.renderer.frame.Frame`: the colour (RGBA
#: float32) and the AOV targets' arrays its AOVs are views of (RGBA + RGBA + RG float32).
FRAME_BYTES_PER_PIXEL = 16 + 16 + 16 + 8
#: Transient bytes per pixel while reading back: none, the targets are read straight into
#: the frame's arrays.
READBACK_BYTES_PER_PIXEL = 0


def _size_pixels(size) -> int:
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError):
        raise RendererError(f"size must be (width, height), got {size!r}") from None
    if w < 1 or h < 1:
        raise RendererError(f"size must be (width, height) >= 1, got {size!r}")
    return w * h


def gpu_target_bytes(size, *, samples: int = 4) -> int:
    """Bytes of the GL render targets alone (constructor's + multisampled of ``samples``).

    >>> gpu_target_bytes((512, 512), samples=4) / 2**20  # MiB
    59.0
    """
    px = _size_pixels(size)
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 0:
        raise RendererError(f"samples must be an integer >= 0, got {samples!r}")
    resolve = RESOLVE_BYTES_PER_PIXEL if samples > 1 else 0
    return int(
        px
        * (SINGLE_TARGET_BYTES_PER_PIXEL + MSAA_TARGET_BYTES_PER_SAMPLE * max(samples, 1) + resolve)
    )


def render_target_bytes(size, *, samples: int = 4, aovs: bool = True) -> int:
    """Bytes a :class:`~tonekit.renderer.Renderer` of ``size`` allocates for one render.

    A pure estimate (no GL): the single-sample targets made by the constructor, the
    multisampled targets of ``samples`` (allocated on the first render with that
    count), and the read-back of one frame (the transient buffers and the returned
    :class:`~tonekit.renderer.frame.Frame`; colour only when ``aovs`` is False). On a GPU the
    targets live in its memory, on llvmpipe in the process's: both are counted.
    ``tonekit.budget.render_bytes`` builds on this, so there is one source of truth;
    keep the constants above in step with the renderer's targets.

    Examples
    --------
    >>> render_target_bytes((512, 512), samples=4) / 2**20  # MiB
    73.0
    >>> render_target_bytes((8192, 8192)) > 16 * 2**30
    True
    """
    gpu = gpu_target_bytes(size, samples=samples)
    px = _size_pixels(size)
    readback = px * READBACK_BYTES_PER_PIXEL
    kept = px * (FRAME_BYTES_PER_PIXEL if aovs else 16)
    return int(gpu + readback + kept)


#: ``ctx.info`` keys that bound the framebuffer size: (key, what it limits, axes it bounds).
_SIZE_LIMITS = (
    ("GL_MAX_TEXTURE_SIZE", "texture size", "wh"),
    ("GL_MAX_RENDERBUFFER_SIZE", "renderbuffer size", "wh"),
    ("GL_MAX_VIEWPORT_DIMS", "viewport size", "wh"),
    ("GL_MAX_FRAMEBUFFER_WIDTH", "framebuffer width", "w"),
    ("GL_MAX_FRAMEBUFFER_HEIGHT", "framebuffer height", "h"),
)


def gl_limits(info) -> dict[str, tuple[int | None, int | None]]:
    """The size limits in a context's ``info`` as ``{key: (max width, max height)}``.

    ``None`` for an axis the key does not bound; keys the driver does not report
    (or reports unreadably) are left out.

    Examples
    --------
    >>> gl_limits({"GL_MAX_TEXTURE_SIZE": 16384, "GL_MAX_VIEWPORT_DIMS": (8192, 4096)})
    {'GL_MAX_TEXTURE_SIZE': (16384, 16384), 'GL_MAX_VIEWPORT_DIMS': (8192, 4096)}
    """
    limits: dict[str, tuple[int | None, int | None]] = {}
    for key, _, axes in _SIZE_LIMITS:
        value = info.get(key)
        try:
            pair = (int(value[0]), int(value[1])) if isinstance(value, tuple | list) else None
            pair = pair or (int(value), int(value))
        except (TypeError, ValueError, IndexError):
            continue
        limits[key] = (pair[0] if "w" in axes else None, pair[1] if "h" in axes else None)
    return limits


def check_size_limits(size: tuple[int, int], info) -> None:
    """Raise :class:`RendererError` when ``size`` exceeds a GL limit in ``info`` (``ctx.info``).

    Checked before anything is allocated, so an oversized render fails at once naming
    the limit instead of with moderngl's ``INCOMPLETE_ATTACHMENT``.
    """
    w, h = size
    for key, (max_w, max_h) in gl_limits(info).items():
        if (max_w is not None and w > max_w) or (max_h is not None and h > max_h):
            what = next(t for k, t, _ in _SIZE_LIMITS if k == key)
            shown = "x".join(str(v) for v in (max_w, max_h) if v is not None)
            if max_w == max_h:
                shown = str(max_w)
            raise RendererError(
                f"size={w}x{h} exceeds this OpenGL driver's maximum {what} "
                f"({key} = {shown}, {info.get('GL_RENDERER', 'unknown renderer')}); "
                "render smaller"
            )


def allocation_error(exc: BaseException, size: tuple[int, int], what: str) -> RendererError:
    """A :class:`RendererError` for a failed target allocation (moderngl's bare ``Error``).

    llvmpipe refuses single resources past a few GiB with ``INCOMPLETE_ATTACHMENT``
    even below ``GL_MAX_TEXTURE_SIZE``; the message names ``size`` and the estimate.
    """
    need = gpu_target_bytes(size, samples=1) / 2**30
    return RendererError(
        f"size={size[0]}x{size[1]}: the OpenGL driver could not allocate the {what} "
        f"(about {need:.1f} GiB of render targets without multisampling): {exc}; render smaller"
    )


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 decoding (same curve as the shaders and tonekit.generators.color)."""
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def premultiplied_linear(rgba: np.ndarray) -> np.ndarray:
    """sRGB straight-alpha (..., 4) -> linear premultiplied float32, the GPU storage form."""
    rgba = np.asarray(rgba, dtype=np.float64)
    out = np.empty(rgba.shape, dtype=np.float32)
    a = np.clip(rgba[..., 3:4], 0.0, 1.0)
    out[..., :3] = srgb_to_linear(rgba[..., :3]) * a
    out[..., 3:4] = a
    return out


class LRU:
    """Bounded cache whose evicted values are released."""

    def __init__(self, capacity: int):
        self.capacity = capacity
        self._items: OrderedDict = OrderedDict()

    def __len__(self) -> int:
        return len(self._items)

    def values(self):
        return list(self._items.values())

    def get(self, key, make: Callable, valid: Callable | None = None):
        item = self._items.get(key)
        if item is not None and valid is not None and not valid(item):
            self._items.pop(key).release()
            item = None
        if item is None:
            item = make()
            self._items[key] = item
            while len(self._items) > self.capacity:
                _, old = self._items.popitem(last=False)
                old.release()
        else:
            self._items.move_to_end(key)
        return item

    def release(self) -> None:
        while self._items:
            _, item = self._items.popitem(last=False)
            item.release()


class Tracker:
    """Counts live GL objects made through it, by kind (the leak tests read it)."""

    def __init__(self):
        self.live: dict[str, int] = {}

    def made(self, kind: str, obj):
        self.live[kind] = self.live.get(kind, 0) + 1
        return obj

    def freed(self, kind: str) -> None:
        self.live[kind] -= 1


#: GL_SRGB8_ALPHA8: 8-bit sRGB colour, linear alpha, decoded by the sampler.
SRGB8_ALPHA8 = 0x8C43


class GpuTexture:
    """A tone texture (2D or 2D array) or a base-colour texture on the GPU."""

    def __init__(self, ctx, tracker: Tracker, source: np.ndarray, *, kind: str):
        self.source = source  # strong ref: keeps id(source) unique while cached
        self.kind = kind
        self._tracker = tracker
        data = premultiplied_linear(source)
        if kind == "tone":
            h, w = data.shape[-3], data.shape[-2]
            if data.ndim == 4:
                tex = ctx.texture_array((w, h, data.shape[0]), 4, data.tobytes(), dtype="f4")
            else:
                tex = ctx.texture((w, h), 4, data.tobytes(), dtype="f4")
            # Linear filtering between texel centres, clamp-to-edge (no wrap of x or D).
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = False
        else:  # base colour: image row 0 = top; GL t = 0 must be the image bottom (v = 0)
            h, w = data.shape[:2]
            scaled = source * 255.0
            levels = np.rint(scaled)
            if np.all(source[..., 3] >= 1.0) and np.abs(scaled - levels).max() < 1e-3:
                # Opaque 8-bit images (what model files hold): stored as 8-bit sRGB, decoded
                # to linear by the sampler before filtering, with no loss. A quarter of the
                # float texture's memory traffic, which is what texture blending costs on a
                # software rasteriser; premultiplying is the identity at alpha 1, so the
                # shader is the same. Other textures keep exact float storage.
                srgb = np.clip(levels[::-1], 0, 255).astype(np.uint8)
                tex = ctx.texture(
                    (w, h), 4, np.ascontiguousarray(srgb).tobytes(), internal_format=SRGB8_ALPHA8
                )
            else:
                rows = np.ascontiguousarray(data[::-1]).tobytes()
                tex = ctx.texture((w, h), 4, rows, dtype="f4")
            tex.build_mipmaps()
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = True
        self.frames = data.shape[0] if data.ndim == 4 else 1
        self.tex = tracker.made("texture", tex)

    def release(self) -> None:
        if self.tex is not None:
            self.tex.release()
            self._tracker.freed("texture")
            self.tex = None
            self.source = None


class GpuMesh:
    """Vertex/index buffers of one :class:`Mesh`, its base texture and its VAOs per program."""

    #: The Mesh fields an upload is made of (their identities are its cache key).
    FINGERPRINT_FIELDS = ("positions", "normals", "indices", "uvs", "colors", "texture")
    #: attribute name -> (Mesh field, components)
    ATTRIBUTES = {
        "in_position": 3,
        "in_normal": 3,
        "in_uv": 2,
        "in_color": 4,
        "in_smooth_normal": 3,
    }

    def __init__(self, ctx, tracker: Tracker, mesh: Mesh):
        self.ctx = ctx
        self.mesh = mesh  # strong ref, see module docstring
        self.fingerprint = self.fingerprint_of(mesh)
        # The arrays themselves too: the cache key is their ids, which must not be reused
        # by other arrays while this upload is cached (even if the Mesh's fields change).
        self._sources = tuple(getattr(mesh, f) for f in self.FINGERPRINT_FIELDS)
        self._tracker = tracker
        self.count = int(mesh.indices.size)
        n = len(mesh.positions)
        uvs = mesh.uvs if mesh.uvs is not None else np.zeros((n, 2), np.float32)
        colors = mesh.colors if mesh.colors is not None else np.ones((n, 4), np.float32)
        self.buffers: dict[str, moderngl.Buffer] = {}
        for name, arr in (
            ("in_position", mesh.positions),
            ("in_normal", mesh.normals),
            ("in_uv", uvs),
            ("in_color", colors),
        ):
            self.buffers[name] = self._buffer(np.ascontiguousarray(arr, dtype=np.float32))
        self.ibo = self._buffer(np.ascontiguousarray(mesh.indices, dtype=np.uint32))
        self.smooth_key = None
        self.texture = (
            GpuTexture(ctx, tracker, mesh.texture, kind="base")
            if mesh.texture is not None
            else None
        )
        self.vaos: dict[tuple, moderngl.VertexArray] = {}

    @staticmethod
    def fingerprint_of(mesh: Mesh) -> tuple:
        # Reassigning an attribute of the Mesh (not mutating in place) invalidates the cache.
        return tuple(id(getattr(mesh, f)) for f in GpuMesh.FINGERPRINT_FIELDS)

    def _buffer(self, arr: np.ndarray) -> moderngl.Buffer:
        return self._tracker.made("buffer", self.ctx.buffer(arr.tobytes()))

    def set_smooth_normals(self, key, normals: np.ndarray) -> None:
        """Upload the smoothed normals for shape abstraction (once per ``key``)."""
        if self.smooth_key == key:
            return
        old = self.buffers.pop("in_smooth_normal", None)
        if old is not None:
            old.release()
            self._tracker.freed("buffer")
            self._drop_vaos()
        self.buffers["in_smooth_normal"] = self._buffer(
            np.ascontiguousarray(normals, dtype=np.float32)
        )
        self.smooth_key = key

    def vao(self, program) -> moderngl.VertexArray:
        vao = self.vaos.get(program.key)
        if vao is None:
            content = []
            for name, comps in self.ATTRIBUTES.items():
                if name in program.mglo:  # the program's active attributes only
                    if name not in self.buffers:
                        raise RendererError(f"{self.mesh.name}: no data for attribute {name}")
                    content.append((self.buffers[name], f"{comps}f", name))
            vao = self.ctx.vertex_array(program.mglo, content, self.ibo, index_element_size=4)
            self.vaos[program.key] = self._tracker.made("vertex_array", vao)
        return vao

    def _drop_vaos(self) -> None:
        for vao in self.vaos.values():
            vao.release()
            self._tracker.freed("vertex_array")
        self.vaos.clear()

    def release(self) -> None:
        if self.ibo is None:
            return
        self._drop_vaos()
        for buf in self.buffers.values():
            buf.release()
            self._tracker.freed("buffer")
        self.buffers.clear()
        self.ibo.release()
        self._tracker.freed("buffer")
        self.ibo = None
        if self.texture is not None:
            self.texture.release()
            self.texture = None
        self.mesh = None
