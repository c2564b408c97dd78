"""Camera and lights: plain data with validation, NumPy matrices (float64, row-major)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validate import check_number
from .errors import RendererError


def _vec3(value, name: str) -> tuple[float, float, float]:
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise RendererError(f"{name} must be 3 numbers, got {value!r}") from None
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise RendererError(f"{name} must be 3 finite numbers, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


#: The default key light, in camera axes (x right, y up, z toward the viewer): from the
#: upper left, slightly in front. Presets without lights use the same one.
DEFAULT_KEY_LIGHT = (-0.5, 0.7, 0.6)


@dataclass(frozen=True)
class Camera:
    """Perspective pinhole camera.

    Parameters
    ----------
    eye, target, up : world-space points / direction (right-handed, y up).
    fov : vertical field of view in degrees, in (0, 180).
    near, far : clip distances, ``0 < near < far``.

    Examples
    --------
    >>> cam = Camera(eye=(0, 0, 3), target=(0, 0, 0))
    >>> cam.forward
    (0.0, 0.0, -1.0)
    """

    eye: tuple[float, float, float] = (0.0, 0.0, 3.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 45.0
    near: float = 0.1
    far: float = 100.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "eye", _vec3(self.eye, "camera eye"))
        set_(self, "target", _vec3(self.target, "camera target"))
        set_(self, "up", _vec3(self.up, "camera up"))
        set_(
            self,
            "fov",
            check_number(
                self.fov,
                where="camera fov",
                error=RendererError,
                low=0.0,
                low_open=True,
                high=179.0,
            ),
        )
        set_(
            self,
            "near",
            check_number(
                self.near, where="camera near", error=RendererError, low=0.0, low_open=True
            ),
        )
        set_(
            self,
            "far",
            check_number(self.far, where="camera far", error=RendererError, low=0.0, low_open=True),
        )
        if self.far <= self.near:
            raise RendererError(f"camera far ({self.far:g}) must be > near ({self.near:g})")
        f = np.subtract(self.target, self.eye)
        if np.linalg.norm(f) < 1e-12:
            raise RendererError(f"camera eye and target are the same point {self.eye}")
        up = np.asarray(self.up)
        if np.linalg.norm(up) < 1e-12:
            raise RendererError("camera up must not be the zero vector")
        if np.linalg.norm(np.cross(_unit(f), _unit(up))) < 1e-6:
            raise RendererError(f"camera up {self.up} is parallel to the view direction")

    @property
    def forward(self) -> tuple[float, float, float]:
        """Unit look-at vector f (from the eye toward the target)."""
        return tuple(float(c) for c in _unit(np.subtract(self.target, self.eye)))

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, true up, forward) unit vectors in world space."""
        f = np.asarray(self.forward)
        s = _unit(np.cross(f, self.up))
        u = np.cross(s, f)
        return s, u, f

    def view_matrix(self) -> np.ndarray:
        """(4, 4) world -> eye matrix (eye looks down -z)."""
        s, u, f = self.basis()
        eye = np.asarray(self.eye)
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = s, u, -f
        m[:3, 3] = -m[:3, :3] @ eye
        return m

    def projection_matrix(self, aspect: float) -> np.ndarray:
        """(4, 4) OpenGL perspective matrix for width/height ``aspect``."""
        t = 1.0 / math.tan(math.radians(self.fov) / 2.0)
        n, f = self.near, self.far
        m = np.zeros((4, 4))
        m[0, 0] = t / aspect
        m[1, 1] = t
        m[2, 2] = (f + n) / (n - f)
        m[2, 3] = 2.0 * f * n / (n - f)
        m[3, 2] = -1.0
        return m

    def ray_directions(self, size: tuple[int, int]) -> np.ndarray:
        """(H, W, 3) unit world-space ray directions through pixel centres, row 0 = top."""
        w, h = size
        s, u, f = self.basis()
        t = math.tan(math.radians(self.fov) / 2.0)
        aspect = w / h
        px = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * t * aspect
        py = (1.0 - (np.arange(h) + 0.5) / h * 2.0) * t
        d = f[None, None, :] + px[None, :, None] * s + py[:, None, None] * u
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    @classmethod
    def frame(
        cls,
        bounds,
        *,
        direction=(0.3, 0.2, 1.0),
        fov: float = 40.0,
        up=(0.0, 1.0, 0.0),
        aspect: float = 1.0,
        margin: float = 1.1,
    ) -> Camera:
        """A camera looking at the centre of ``bounds`` (2, 3) from ``direction``, fitting it.

        The bounding sphere fits the narrower of the two fields of view with ``margin``.

        Examples
        --------
        >>> cam = Camera.frame([[-1, -1, -1], [1, 1, 1]], direction=(0, 0, 1))
        >>> round(cam.eye[2], 3) > 1.7
        True
        """
        b = np.asarray(bounds, dtype=np.float64)
        if b.shape != (2, 3) or not np.isfinite(b).all():
            raise RendererError(f"bounds must be a finite (2, 3) array, got shape {b.shape}")
        d = np.asarray(_vec3(direction, "frame direction"))
        if np.linalg.norm(d) < 1e-12:
            raise RendererError("frame direction must not be the zero vector")
        d = _unit(d)
        aspect = check_number(aspect, where="aspect", error=RendererError, low=0.0, low_open=True)
        centre = b.mean(axis=0)
        radius = max(float(np.linalg.norm(b[1] - b[0])) / 2.0, 1e-6)
        half_v = math.radians(fov) / 2.0
        half = min(half_v, math.atan(math.tan(half_v) * aspect))
        dist = radius * margin / math.sin(half)
        eye = centre + d * dist
        upv = np.asarray(_vec3(up, "frame up"))
        if np.linalg.norm(np.cross(d, upv)) < 1e-6 * np.linalg.norm(upv):
            upv = np.array([0.0, 0.0, -1.0]) if abs(d[1]) > 0 else np.array([0.0, 1.0, 0.0])
        near = max(dist - radius * 1.5, dist * 1e-3)
        return cls(
            eye=tuple(eye),
            target=tuple(centre),
            up=tuple(upv),
            fov=fov,
            near=near,
            far=dist + radius * 1.5,
        )


#: Largest percentage-closer filter step of a shadow, in shadow-map texels.
MAX_SHADOW_SOFTNESS = 8.0


@dataclass(frozen=True)
class Light:
    """A light. ``kind`` is ``"directional"`` (``vector`` = direction FROM the surface TOWARD
    the light) or ``"point"`` (``vector`` = position). The first light of a list is the key light.

    ``shadows``: the light casts shadows (a shadow map of the plan's shadow pass: an
    orthographic one fitted to the scene's bounds for a directional light, six cube faces for
    a point light); ``shadow_softness``: the percentage-closer filter's step in shadow-map
    texels (a 2 x 2 grid of bilinear depth comparisons that far apart, filtering 3 x 3
    texels at 1; 0 = one comparison, the hardest edge).

    Examples
    --------
    >>> Light.directional((0, 1, 1)).vector[1] > 0.7
    True
    >>> Light.point((0, 3, 0), shadows=True).shadows
    True
    """

    kind: str
    vector: tuple[float, float, float]
    intensity: float = 1.0
    shadows: bool = False
    shadow_softness: float = 1.0

    def __post_init__(self):
        if self.kind not in ("directional", "point"):
            raise RendererError(f"light kind must be 'directional' or 'point', got {self.kind!r}")
        v = _vec3(self.vector, f"{self.kind} light vector")
        if self.kind == "directional":
            n = math.sqrt(sum(c * c for c in v))
            if n < 1e-12:
                raise RendererError("directional light direction must not be the zero vector")
            v = tuple(c / n for c in v)
        object.__setattr__(self, "vector", v)
        object.__setattr__(
            self,
            "intensity",
            check_number(self.intensity, where="light intensity", error=RendererError, low=0.0),
        )
        if not isinstance(self.shadows, bool):
            raise RendererError(f"light shadows must be true or false, got {self.shadows!r}")
        object.__setattr__(
            self,
            "shadow_softness",
            check_number(
                self.shadow_softness,
                where="light shadow_softness",
                error=RendererError,
                low=0.0,
                high=MAX_SHADOW_SOFTNESS,
            ),
        )

    @classmethod
    def directional(cls, direction, intensity: float = 1.0, **shadow) -> Light:
        """A directional light (``shadow``: ``shadows``, ``shadow_softness``)."""
        return cls("directional", direction, intensity, **shadow)

    @classmethod
    def point(cls, position, intensity: float = 1.0, **shadow) -> Light:
        """A point light (``shadow``: ``shadows``, ``shadow_softness``)."""
        return cls("point", position, intensity, **shadow)

    def to_vec4(self) -> tuple[float, float, float, float]:
        """xyz + w: w = 0 direction, w = 1 position, so ``l = normalize(xyz - w * P)``."""
        return (*self.vector, 1.0 if self.kind == "point" else 0.0)
