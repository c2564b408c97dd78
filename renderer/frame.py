"""The result of a render: colour plus AOV arrays (NumPy only, no GL, no file I/O).

Writing files is the caller's job (the renderer must not import tonekit):
``tonekit.io.write_image(path, frame.color)`` and
``tonekit.io.write_channels(path, frame.aov_channels())``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Channel names of multi-channel AOVs in :meth:`Frame.aov_channels`.
_SUFFIXES = {"normal": ("X", "Y", "Z"), "uv": ("U", "V")}


@dataclass
class Frame:
    """One rendered image.

    Attributes
    ----------
    color : (H, W, 4) float32, sRGB, straight alpha, row 0 = top.
    aovs : dict of float32 arrays, row 0 = top, of the NEAREST surface, unaffected by
        blending: ``alpha`` (H, W) (tone.a, times model.a when blending, whatever the alpha
        mode), ``x`` and ``D`` (H, W) (the texture coordinates used), ``depth`` (H, W)
        (distance along the view axis, 0 where uncovered), ``normal`` (H, W, 3) (view-space
        shading normal), ``coverage`` (H, W) (1 where a surface is, else 0), ``uv`` (H, W, 2);
        a scene's frame (and one with cast shadows) also ``object`` (H, W) (the object's
        index, -1 where none) and ``shadow`` (H, W) (the key light's visibility, 1 lit to 0
        blocked). Uncovered pixels hold 0 in every AOV but ``object``. Empty when rendered
        with ``aovs=False``.
    info : what produced it: ``params`` (every look parameter with automatic values
        resolved), ``time``, ``camera``, ``lights``, ``look``.
    """

    color: np.ndarray
    aovs: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height)."""
        return (self.color.shape[1], self.color.shape[0])

    def aov_channels(self) -> dict[str, np.ndarray]:
        """Every AOV as named (H, W) float32 channels for one multi-channel EXR.

        Names: ``x, D, depth, alpha, coverage, normal.X, normal.Y, normal.Z, uv.U, uv.V``,
        and a scene's ``object, shadow``.

        Examples
        --------
        >>> f = Frame(np.zeros((2, 2, 4), np.float32),
        ...           {"x": np.zeros((2, 2), np.float32), "uv": np.zeros((2, 2, 2), np.float32)})
        >>> sorted(f.aov_channels())
        ['uv.U', 'uv.V', 'x']
        """
        out: dict[str, np.ndarray] = {}
        for name in ("x", "D", "depth", "alpha", "coverage", "normal", "uv", "object", "shadow"):
            if name not in self.aovs:
                continue
            arr = self.aovs[name]
            if arr.ndim == 2:
                out[name] = arr
            else:
                for i, suffix in enumerate(_SUFFIXES[name]):
                    out[f"{name}.{suffix}"] = np.ascontiguousarray(arr[..., i])
        return out
