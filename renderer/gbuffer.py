"""G-buffer passes for deferred X-Toon shading: per-pixel surface attributes, not a mesh.

A :class:`GBuffer` holds what another renderer (or tonekit's own AOVs) wrote per pixel:
the world-space normal, the world-space position (or the planar depth, from which the
position is rebuilt with the camera), the texture coordinates, the diffuse colour and the
coverage. :meth:`tonekit.renderer.Renderer.shade` shades it with the same GLSL functions for x and
D as the mesh pass (``shaders/xtoon.glsl``).

Real passes are filtered over the pixel: on silhouette pixels the normal is shorter than 1
and the position is mixed with the background's. A position pass is un-mixed by the
coverage (``P / coverage``, the background's position being 0); a depth pass cannot be
un-mixed (the background holds 1e10), so partially covered pixels take the depth of their
nearest fully covered neighbour. The normal is renormalised where it is one surface's; but
where the filter averaged *different* normals (a crease of a cube, a silhouette against
another face: the normal divided by the coverage is shorter than
:data:`MIXED_NORMAL_LENGTH`) or left none (zero), renormalising gives a direction no
surface has (1-px lit dashes along the creases), so such a pixel takes the normal of a
nearby fully covered pixel instead, the one closest to its average
(:meth:`GBuffer.shading_normals`).

Which attributes a Look needs follows from the source tables (``Source.reads``):
:func:`missing_passes` says what is absent, so that the error names it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .camera import Camera
from .errors import RendererError

#: A normal divided by the coverage shorter than this is an average of different normals
#: (a crease, or a face and another behind a silhouette): at an even split over a 90-degree
#: crease it is 0.71; 0.95 is a 25-degree spread of one surface's normals inside a pixel.
MIXED_NORMAL_LENGTH = 0.95
#: How far (pixels) a mixed pixel looks for a fully covered one to take the normal of.
_REACH = 2

#: Pass name -> channels.
PASS_CHANNELS = {
    "normal": 3,
    "position": 3,
    "depth": 1,
    "uv": 2,
    "diffuse": 4,
    "coverage": 1,
    "shadow": 1,
}

#: What a source reads (``Source.reads``) -> the passes (any one of) that provide it.
_PROVIDERS = {
    "normal": ("normal",),
    "position": ("position", "depth"),
    "eye": ("position", "depth"),  # the view vector needs the point and the eye
    "forward": (),  # the camera's look-at vector: the camera alone
    "lights": (),
}


def _as_pass(name: str, value, shape: tuple[int, int] | None) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float32)
    n = PASS_CHANNELS[name]
    if arr.ndim == 2 and n == 1:
        arr = arr[..., None]
    if name == "diffuse" and arr.ndim == 3 and arr.shape[-1] == 3:
        arr = np.concatenate([arr, np.ones_like(arr[..., :1])], axis=-1)
    if arr.ndim != 3 or arr.shape[-1] != n:
        want = "(H, W)" if n == 1 else f"(H, W, {n})" + (" or (H, W, 3)" * (name == "diffuse"))
        raise RendererError(f"{name} pass must be {want}, got shape {np.shape(value)}")
    if shape is not None and arr.shape[:2] != shape:
        raise RendererError(
            f"{name} pass is {arr.shape[1]}x{arr.shape[0]}, the other passes "
            f"{shape[1]}x{shape[0]}: every pass must have the same size"
        )
    return arr


@dataclass(frozen=True)
class GBuffer:
    """Per-pixel surface attributes in world space, row 0 = top of the image.

    Parameters (keyword-only; each an array of the same height and width)
    ----------
    normal : (H, W, 3) world-space normal; any length (renormalised), zero = background.
    position : (H, W, 3) world-space position, or None.
    depth : (H, W) planar depth along the camera's view axis, or None.
    uv : (H, W, 2) texture coordinates, or None.
    diffuse : (H, W, 3 or 4) linear diffuse (base) colour, straight alpha, or None.
    coverage : (H, W) in [0, 1], or None (then: 1 where the normal is non-zero).
    shadow : (H, W) the key light's visibility in [0, 1] (1 lit, 0 blocked: another
        renderer's shadow pass), or None; it multiplies the key light's term of x as a
        shadow map's visibility does (the x sources in :mod:`tonekit.renderer.sources`).

    Examples
    --------
    >>> n = np.zeros((2, 3, 3), np.float32); n[..., 2] = 1
    >>> GBuffer(normal=n, depth=np.full((2, 3), 4.0)).size
    (3, 2)
    """

    normal: np.ndarray
    position: np.ndarray | None = None
    depth: np.ndarray | None = None
    uv: np.ndarray | None = None
    diffuse: np.ndarray | None = None
    coverage: np.ndarray | None = None
    shadow: np.ndarray | None = None

    def __post_init__(self):
        if self.normal is None:
            raise RendererError("a normal pass is required to shade")
        normal = _as_pass("normal", self.normal, None)
        shape = normal.shape[:2]
        object.__setattr__(self, "normal", normal)
        for name in ("position", "depth", "uv", "diffuse", "coverage", "shadow"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _as_pass(name, value, shape))
        for name in PASS_CHANNELS:
            value = getattr(self, name)
            if value is not None and not np.isfinite(value).all() and name != "depth":
                raise RendererError(f"{name} pass holds NaN or infinity")
        if self.coverage is not None:
            c = self.coverage
            if c.min() < -1e-6 or c.max() > 1 + 1e-6:
                raise RendererError(
                    f"coverage pass must be in [0, 1], got [{c.min():g}, {c.max():g}]"
                )
        self._check_normals()

    def _check_normals(self) -> None:
        """Refuse passes with no usable normal (the image would be the background alone);
        warn when a coverage pass says nothing is covered (an empty frame of a shot)."""
        usable = np.linalg.norm(self.normal, axis=-1) > 1e-6
        if self.coverage is not None:
            covered = self.coverage[..., 0] > 1e-6
            if not covered.any():
                warnings.warn(
                    "the passes cover nothing (coverage 0 everywhere): the image is the background",
                    stacklevel=4,
                )
                return
            if not (usable & covered).any():
                raise RendererError(
                    f"normal pass: no usable normal: it is zero on all {int(covered.sum())} "
                    "covered pixels (was the normal pass rendered?)"
                )
        elif not usable.any():
            raise RendererError(
                "normal pass: no usable normal: it is zero everywhere (was the normal pass "
                "rendered?)"
            )

    @classmethod
    def from_aovs(cls, aovs, camera: Camera) -> GBuffer:
        """The passes in tonekit's own AOVs (:attr:`tonekit.renderer.Frame.aovs`, or an AOV
        EXR read back): the view-space normal turned to world space, the planar depth, uv,
        coverage, and a scene's key light visibility (``shadow``).
        """
        for name in ("normal", "depth", "coverage"):
            if name not in aovs:
                raise RendererError(f"the AOVs have no {name!r}: render with aovs=True")
        rot = np.asarray(camera.view_matrix(), np.float64)[:3, :3]
        normal = np.asarray(aovs["normal"], np.float64) @ rot  # R^T n for each pixel
        return cls(
            normal=normal,
            depth=aovs["depth"],
            uv=aovs.get("uv"),
            coverage=aovs["coverage"],
            shadow=aovs.get("shadow"),
        )

    @property
    def size(self) -> tuple[int, int]:
        """(width, height)."""
        return (self.normal.shape[1], self.normal.shape[0])

    def passes(self) -> tuple[str, ...]:
        """Names of the passes present."""
        return tuple(n for n in PASS_CHANNELS if getattr(self, n) is not None)

    def coverage_or_default(self) -> np.ndarray:
        """(H, W) coverage: the pass, else 1 where the normal is non-zero."""
        if self.coverage is not None:
            return np.clip(self.coverage[..., 0], 0.0, 1.0)
        return (np.linalg.norm(self.normal, axis=-1) > 1e-6).astype(np.float32)

    def shading_normals(self) -> np.ndarray:
        """(H, W, 3) unit normals to shade with: each covered pixel's own normal when it is
        one surface's, else (a zero normal, or an average of different normals: shorter
        than :data:`MIXED_NORMAL_LENGTH` once divided by the coverage) the normal of the
        fully covered pixel within 2 px that is closest to its average (the surface that
        covers most of it; the nearest one for a zero normal); kept (renormalised) when
        there is none. Zero where nothing is covered.
        """
        cache = self.__dict__.setdefault("_normals", [])
        if not cache:
            cache.append(_fill_mixed_normals(self.normal, self.coverage_or_default()))
        return cache[0]

    def filled_depth(self) -> np.ndarray:
        """(H, W) planar depth with partially covered pixels taken from their nearest fully
        covered neighbour (a filtered depth is the surface's mixed with the background's),
        0 where nothing is covered."""
        if self.depth is None:
            raise RendererError("no depth pass")
        cache = self.__dict__.setdefault("_filled", [])
        if not cache:
            cache.append(_fill_partial(self.depth[..., 0], self.coverage_or_default()))
        return cache[0]

    def world_positions(self, camera: Camera) -> np.ndarray | None:
        """(H, W, 3) un-mixed world positions, from the position pass or the depth pass
        (computed once per camera)."""
        cache = self.__dict__.setdefault("_positions", {})
        if camera not in cache:
            cache.clear()
            cache[camera] = self._world_positions(camera)
        return cache[camera]

    def _world_positions(self, camera: Camera) -> np.ndarray | None:
        cov = self.coverage_or_default()
        if self.position is not None:
            scale = np.where(cov > 1e-6, 1.0 / np.maximum(cov, 1e-6), 0.0)[..., None]
            if self.coverage is None:
                scale = np.ones_like(scale)  # unfiltered passes: the position is the point's
            return (self.position * scale).astype(np.float32)
        if self.depth is None:
            return None
        depth = self.filled_depth()
        rays = camera_rays(camera, self.size)  # component along the view axis: 1
        p = np.asarray(camera.eye, np.float32) + rays * depth[..., None]
        return np.where((cov > 1e-6)[..., None], p, 0.0).astype(np.float32)


def _fill_partial(depth: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """Depth of partially covered pixels from their nearest fully covered neighbour (the
    smallest full depth within 2 px: the silhouette's own surface, not what is behind)."""
    full = cov >= 1.0 - 1e-4
    partial = (cov > 1e-6) & ~full
    out = np.where(full, depth, 0.0)
    if not partial.any():
        return out
    near = np.where(full, depth, np.inf).astype(np.float32)
    for _ in range(2):  # grey erosion = min over the 3x3 neighbourhood, twice: 2 px reach
        near = _min_3x3(near)
    filled = np.where(np.isfinite(near), near, depth)  # no full neighbour: keep the mix
    return np.where(partial, filled, out)


def _min_3x3(a: np.ndarray) -> np.ndarray:
    """The minimum over each pixel's 3x3 neighbourhood, the border replicated (a grey
    erosion, as OpenCV's ``erode`` with ``BORDER_REPLICATE``)."""
    p = np.pad(a, 1, mode="edge")
    h, w = a.shape
    return np.min([p[i : i + h, j : j + w] for i in range(3) for j in range(3)], axis=0)


def _fill_mixed_normals(normal: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """See :meth:`GBuffer.shading_normals`."""
    n = normal.astype(np.float64)
    length = np.linalg.norm(n, axis=-1)
    unit = np.where(length[..., None] > 1e-12, n / np.maximum(length, 1e-12)[..., None], 0.0)
    covered = cov > 1e-6
    consistency = np.where(covered, length / np.maximum(cov, 1e-6), 0.0)
    clean = (cov >= 1.0 - 1e-4) & (consistency >= MIXED_NORMAL_LENGTH)
    mixed = covered & (consistency < MIXED_NORMAL_LENGTH)
    out = np.where(covered[..., None], unit, 0.0)
    if not mixed.any() or not clean.any():
        return out.astype(np.float32)
    h, w = cov.shape
    r = _REACH
    pad_unit = np.pad(np.where(clean[..., None], unit, 0.0), ((r, r), (r, r), (0, 0)))
    pad_clean = np.pad(clean, r)
    best = np.full((h, w), -np.inf)
    chosen = out.copy()
    offsets = sorted(
        ((dy, dx) for dy in range(-r, r + 1) for dx in range(-r, r + 1) if dy or dx),
        key=lambda o: (o[0] ** 2 + o[1] ** 2, o),
    )
    for k, (dy, dx) in enumerate(offsets):  # nearest first: ties (a zero normal) go to them
        cand = pad_unit[r + dy : r + dy + h, r + dx : r + dx + w]
        ok = pad_clean[r + dy : r + dy + h, r + dx : r + dx + w] & mixed
        score = np.einsum("ijk,ijk->ij", cand, unit) - 1e-9 * k
        better = ok & (score > best)
        best = np.where(better, score, best)
        chosen = np.where(better[..., None], cand, chosen)
    return chosen.astype(np.float32)


def camera_rays(camera: Camera, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) world-space direction through each pixel centre (not normalised;
    the component along the view axis is 1), row 0 = top."""
    w, h = size
    s, u, f = (np.asarray(v, np.float64) for v in camera.basis())
    t = np.tan(np.radians(camera.fov) / 2.0)
    aspect = w / h
    xs = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * t * aspect
    ys = (1.0 - (np.arange(h) + 0.5) / h * 2.0) * t
    return (f + xs[None, :, None] * s + ys[:, None, None] * u).astype(np.float32)


def missing_passes(look, gbuffer: GBuffer, lights=()) -> str | None:
    """Why ``gbuffer`` cannot shade ``look`` under ``lights`` (naming the source and the
    pass it lacks), or None."""
    have = set(gbuffer.passes())
    labels = {"x": "tone", "D": "detail", "S": "shape"}
    points = any(li.kind == "point" for li in lights)
    for kind, src in zip(("x", "D", "S"), look.sources, strict=False):
        reads = set(src.reads) | ({"position"} if points and "lights" in src.reads else set())
        for need in sorted(reads):
            providers = _PROVIDERS[need]
            if providers and not have & set(providers):
                what = " or ".join(f"a {p} pass" for p in providers)
                extra = " and a camera" if need in ("eye", "position") else ""
                return (
                    f"{labels[kind]} {src.name!r} needs {what}{extra}; the passes have "
                    f"{', '.join(sorted(have)) or 'none'}"
                )
    if look.blend and gbuffer.diffuse is None:
        return "blend needs a diffuse colour pass; the passes have " + ", ".join(sorted(have))
    return None
