"""Tonal art maps on the GPU: the tone texture of the pattern spaces (uv, object, screen).

A :class:`TonalArtMap` is a grid of pattern images indexed like an X-Toon texture: by
tone level (``L`` levels, lightest first, x picks and blends the two nearest) and by
detail row (``V`` rows, row 0 full detail, D picks and blends the two nearest), each an
image of marks sampled at the surface's own pattern coordinate. Its mip chain is
*drawn*, not filtered (Praun et al. 2001): level ``m`` of the chain has the same stroke
width in texels at half the resolution, so strokes keep their width in pixels as a
surface recedes. ``tonekit.generators.make_art_maps`` makes such a chain; a plain
``(L, H, W, 4)`` TAM is a one-row map whose coarser mips the GPU filters.

On the GPU it is one ``sampler2DArray`` (layer ``v * L + k``) whose mip levels are the
drawn chain, written with a compute copy (OpenGL 4.3; on older contexts the GPU filters
the mips and a warning says so).
"""

from __future__ import annotations

import warnings

import moderngl
import numpy as np

from .errors import RendererError
from .gpu import srgb_to_linear


class TonalArtMap:
    """Tone levels x detail rows of pattern images, with a drawn mip chain.

    Parameters
    ----------
    maps : ``(L, H, W, 4)`` (one detail row), ``(V, L, H, W, 4)``, or a list of those
        arrays halving in size (the drawn mip chain, finest first), float in [0, 1], sRGB
        colour, straight alpha, tileable in both axes.

    Examples
    --------
    >>> import numpy as np
    >>> tam = TonalArtMap(np.ones((6, 32, 32, 4), np.float32))
    >>> tam.levels, tam.rows, tam.size, len(tam.mips)
    (6, 1, (32, 32), 1)
    """

    def __init__(self, maps):
        if isinstance(maps, TonalArtMap):
            maps = maps.mips
        chain = list(maps) if isinstance(maps, list | tuple) else [maps]
        if not chain:
            raise RendererError("tonal art map: expected at least one level of the mip chain")
        mips = []
        for m, arr in enumerate(chain):
            a = np.asarray(arr)
            if a.ndim == 4:
                a = a[None]
            if a.ndim != 5 or a.shape[-1] != 4 or a.dtype.kind != "f":
                raise RendererError(
                    "tonal art map must be float (L, H, W, 4) or (V, L, H, W, 4) (a list for "
                    f"the mip chain), got {a.dtype} {np.shape(arr)} at mip {m}"
                )
            if not np.isfinite(a).all() or a.min() < -1e-6 or a.max() > 1 + 1e-6:
                raise RendererError(f"tonal art map values must be finite, in [0, 1] (mip {m})")
            if m and (
                a.shape[:2] != mips[0].shape[:2]
                or a.shape[2:4] != (mips[m - 1].shape[2] // 2, mips[m - 1].shape[3] // 2)
            ):
                raise RendererError(
                    f"tonal art map mip {m} must be half of mip {m - 1} with the same rows and "
                    f"levels, got {a.shape[:4]} after {mips[m - 1].shape[:4]}"
                )
            mips.append(np.ascontiguousarray(a, dtype=np.float32))
        if mips[0].shape[1] < 2:
            raise RendererError(
                f"tonal art map needs at least 2 tone levels, got {mips[0].shape[1]}"
            )
        self.mips = mips

    @property
    def rows(self) -> int:
        return self.mips[0].shape[0]

    @property
    def levels(self) -> int:
        return self.mips[0].shape[1]

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the finest level."""
        return (self.mips[0].shape[3], self.mips[0].shape[2])

    def level_darkness(self) -> np.ndarray:
        """(V, L) mean darkness (1 - mean luminance over alpha-composited white) per image."""
        a = self.mips[0]
        lum = srgb_to_linear(a[..., :3].astype(np.float64)) @ np.array([0.2126, 0.7152, 0.0722])
        over = lum * a[..., 3] + (1.0 - a[..., 3])
        return 1.0 - over.mean(axis=(2, 3))


_COPY = """
#version 430
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(rgba16f, binding = 0) writeonly uniform image2DArray u_dst;
uniform sampler2DArray u_src;
void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    ivec3 size = textureSize(u_src, 0);
    if (any(greaterThanEqual(p, size))) return;
    imageStore(u_dst, p, texelFetch(u_src, p, 0));
}
"""


class GpuArtMap:
    """A :class:`TonalArtMap` uploaded: premultiplied linear, mip levels = the drawn chain."""

    def __init__(self, ctx, tracker, tam: TonalArtMap, *, premultiply):
        self.source = tam
        self.frames = 1
        self.levels, self.rows = tam.levels, tam.rows
        self._tracker = tracker
        first = premultiply(tam.mips[0])
        v, lv, h, w, _ = first.shape
        layers = v * lv
        # Half floats: enough for marks (premultiplied linear, 11-bit mantissa), and half the
        # memory traffic of float32, which is what sampling costs on a software rasteriser.
        tex = ctx.texture_array(
            (w, h, layers), 4, first.reshape(layers, h, w, 4).astype(np.float16), dtype="f2"
        )
        tex.repeat_x = tex.repeat_y = True
        drawn = len(tam.mips)
        if drawn > 1 and ctx.version_code < 430:
            warnings.warn(
                "tonal art map: drawn mip levels need OpenGL 4.3 (a compute copy); this context "
                f"is {ctx.version_code}, so the GPU filters the coarser levels",
                stacklevel=3,
            )
            drawn = 1
        tex.build_mipmaps(0, max(drawn - 1, 0) if drawn > 1 else 1000)
        if drawn > 1:
            copy = ctx.compute_shader(_COPY)
            try:
                for m in range(1, drawn):
                    data = premultiply(tam.mips[m])
                    mh, mw = data.shape[2], data.shape[3]
                    src = ctx.texture_array(
                        (mw, mh, layers), 4, data.reshape(layers, mh, mw, 4).tobytes(), dtype="f4"
                    )
                    src.filter = (moderngl.NEAREST, moderngl.NEAREST)
                    try:
                        src.use(location=0)
                        copy["u_src"] = 0
                        tex.bind_to_image(0, read=False, write=True, level=m)
                        copy.run((mw + 7) // 8, (mh + 7) // 8, layers)
                        ctx.memory_barrier()
                    finally:
                        src.release()
            finally:
                copy.release()
        # Trilinear, no anisotropic filtering: llvmpipe's spreads its taps over the footprint
        # even when it is round, which softens every mark (measured: a facing quad is no
        # longer texel-exact); the drawn mips keep marks crisp where the surface recedes.
        tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self.tex = tracker.made("texture", tex)

    def release(self) -> None:
        if self.tex is not None:
            self.tex.release()
            self._tracker.freed("texture")
            self.tex = None
