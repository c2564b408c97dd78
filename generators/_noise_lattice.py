"""Lattice noise kernels behind :mod:`tonekit.generators.noise` (private).

One :class:`_Octave` evaluates one octave of one noise kind on a pixel grid
and returns a *signed* layer in [-1, 1] for a loop phase ``t`` in [0, 1).

Why the pieces look the way they do:

- Lattice attributes come from an integer hash of the lattice coordinates
  (not a permutation table), so any period works and ``wrap`` is only a
  modulo on the coordinates before hashing.
- Animation moves every lattice attribute along a circle: a gradient's
  angle, a value's phase, a Worley feature point's position all turn by
  ``2*pi*spin*t`` with an integer ``spin`` in {-2, -1, 1, 2} drawn per
  lattice point (Perlin & Neyret's "flow noise" idea). ``t = 1`` is the
  same state as ``t = 0``, so a sequence sampled at ``t = f / F`` loops
  seamlessly, and frame 0 equals the still field. Mixed spins make the
  pattern evolve instead of rotating as a whole.
- Perlin and value noise are separable on the pixel grid (x depends on the
  column, y on the row only), so the lattice is interpolated along x on the
  small table first and then gathered by rows: two cheap passes instead of
  per-pixel 2D gathers.
- Every kind is divided by its exact supremum, so a layer never leaves
  [-1, 1] and layers of different seeds are comparable.
"""

from __future__ import annotations

import numpy as np

TWO_PI = np.float32(2.0 * np.pi)
SQRT3_2 = np.sqrt(3.0) / 2.0

#: Supremum of 2D Perlin noise with unit gradients and the quintic fade:
#: reached at a cell centre with every gradient pointing away from it.
PERLIN_SUP = np.float32(np.sqrt(0.5))
#: Simplex on a triangular lattice with unit edges, kernel (3/4 - d^2)^4:
#: the supremum 2 * (1/2)^4 * 1/2 = 1/16 sits at an edge midpoint.
SIMPLEX_R2 = np.float32(0.75)
SIMPLEX_SUP = np.float32(1.0 / 16.0)
#: Worley feature points lie in a disc of this radius around the cell centre.
#: 0.39 < (1.5 - sqrt(0.5)) / 2 makes the 3x3 neighbourhood search exact: the
#: own cell's point is at most sqrt(0.5) + 0.39 = 1.097 away, any point
#: outside the 3x3 block at least 1 + (0.5 - 0.39) = 1.11 away.
WORLEY_JITTER = 0.39
WORLEY_SUP = np.float32(np.sqrt(0.5) + WORLEY_JITTER)

_SPINS = np.array([1, 2, -1, -2], dtype=np.float32)
_M1 = np.uint32(0x7FEB352D)
_M2 = np.uint32(0x846CA68B)
_GOLD = np.uint32(0x9E3779B9)


def _mix(h: np.ndarray) -> np.ndarray:
    """lowbias32 (C. Wellons): a fast, well-distributed 32-bit integer hash."""
    h = h ^ (h >> np.uint32(16))
    h = h * _M1
    h = h ^ (h >> np.uint32(15))
    h = h * _M2
    return h ^ (h >> np.uint32(16))


def _u32(a) -> np.ndarray:
    return (np.asarray(a, dtype=np.int64) & 0xFFFFFFFF).astype(np.uint32)


def hash2(i, j, seed: int) -> np.ndarray:
    """Hash integer lattice coordinates (broadcast arrays) to uint32."""
    return _mix(_mix(_u32(i) ^ np.uint32(seed)) + _u32(j) * _GOLD)


def _unit(h: np.ndarray) -> np.ndarray:
    """Top 24 bits of a hash as float32 in [0, 1)."""
    return (h >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / (1 << 24))


def _spin(h: np.ndarray) -> np.ndarray:
    return _SPINS[(h & np.uint32(3)).astype(np.intp)]


def _fade(t: np.ndarray) -> np.ndarray:
    """Perlin's quintic fade 6t^5 - 15t^4 + 10t^3 (C2 continuous)."""
    return t * t * t * (t * (t * np.float32(6) - np.float32(15)) + np.float32(10))


class _Axis:
    """Lattice coordinates of the pixel centres along one image axis."""

    def __init__(self, n_pixels: int, cells: float, offset: float):
        pos = (np.arange(n_pixels, dtype=np.float64) + 0.5) * (cells / n_pixels) + offset
        cell = np.floor(pos).astype(np.int64)
        self.origin = int(cell.min())
        self.local = (cell - self.origin).astype(np.intp)  # index into tables
        self.count = int(self.local.max()) + 1  # cells touched
        self.frac = (pos - cell).astype(np.float32)
        self.pos = pos  # float64, for the non-separable simplex


class SimplexBlocks:
    """Row blocks for simplex evaluation and the scratch buffers they share.

    Simplex noise is not separable: every pixel needs about 40 float32 operations and
    three table gathers. Done on whole (H, W) arrays, each operation streams through
    memory (and page-faults fresh temporaries); on blocks of :data:`PIXELS` pixels the
    dozen temporaries stay in the CPU cache. Values do not depend on the block size.
    """

    #: Pixels of one block (a whole number of rows, at least one).
    PIXELS = 1 << 16

    def __init__(self, width: int):
        self.rows = max(1, self.PIXELS // width)
        self._float = [np.empty((self.rows, width), dtype=np.float32) for _ in range(7)]
        self._float[-1][...] = 0  # the zeros of max(., 0)
        self._index = np.empty((self.rows, width), dtype=np.intp)
        self._grads = np.empty((self.rows, width), dtype=np.complex64)

    def ranges(self, height: int):
        return [(r0, min(height, r0 + self.rows)) for r0 in range(0, height, self.rows)]

    def buffers(self, n_rows: int) -> list[np.ndarray]:
        return [b[:n_rows] for b in (*self._float, self._index, self._grads)]


class _Octave:
    """One octave of one noise kind, ready to evaluate at any loop phase.

    ``period`` is ``(px, py)`` lattice cells per image when tiling, else None.
    For ``simplex`` the units are triangle edges along x and ``2 * py`` triangle
    rows along y (py must then be the vertical period in ``sqrt(3)`` units).
    """

    def __init__(self, kind, shape, cells_x, cells_y, seed, offset, period):
        self.kind = kind
        self.shape = shape
        self.seed = int(seed)
        h, w = shape
        if kind == "white":
            ii, jj = np.meshgrid(np.arange(w), np.arange(h))
            hh = hash2(ii, jj, self.seed)
            self.base = _unit(hh)
            self.spins = _spin(_mix(hh ^ _GOLD))
            return
        if kind == "simplex":
            self._init_simplex(shape, cells_x, cells_y, offset, period)
            return
        self.ax = _Axis(w, cells_x, offset[0])
        self.ay = _Axis(h, cells_y, offset[1])
        pad = 1 if kind == "worley" else 0  # Worley looks one cell beyond
        ci = np.arange(self.ax.count + 1 + 2 * pad) + self.ax.origin - pad
        cj = np.arange(self.ay.count + 1 + 2 * pad) + self.ay.origin - pad
        if period is not None:
            ci, cj = np.mod(ci, period[0]), np.mod(cj, period[1])
        hh = hash2(ci[None, :], cj[:, None], self.seed)
        self._table_from_hash(hh)

    def _table_from_hash(self, hh):
        h2 = _mix(hh ^ _GOLD)
        self.phase = _unit(hh)
        self.spins = _spin(h2)
        if self.kind == "worley":
            self.radius = np.float32(WORLEY_JITTER) * np.sqrt(_unit(_mix(h2)))

    def _init_simplex(self, shape, cells_x, cells_y, offset, period):
        h, w = shape
        x = (np.arange(w) + 0.5) * (cells_x / w) + offset[0]
        if period is not None:
            y = (np.arange(h) + 0.5) * (period[1] * 2.0 * SQRT3_2 / h) + offset[1]
        else:
            y = (np.arange(h) + 0.5) * (cells_y / h) + offset[1]
        v = y / SQRT3_2  # triangle-row coordinate: constant along a pixel row
        j0 = np.floor(v).astype(np.int64)
        fv = v - j0
        # Skewed column coordinate u = x - v / 2, in float32: after the
        # offset it stays below ~5000, where float32 resolves 5e-4 cells, and
        # the triangle choice and the offsets come from the same rounded u.
        # Only the per-column and per-row parts are kept; the (H, W) arrays are
        # made block by block in _simplex (see there).
        self.x32 = x.astype(np.float32)
        self.half_v = (0.5 * v).astype(np.float32)[:, None]
        self.fv32 = fv.astype(np.float32)[:, None]
        self.half_fv = np.float32(0.5) * self.fv32
        # Offsets from corner (i0, j0) in real space; Y is per row only.
        self.Y = self.fv32 * np.float32(SQRT3_2)
        # float32 subtraction is monotone in each operand: the extreme u (hence the
        # extreme cells) are those of the extreme x and v.
        ilo = int(np.floor(self.x32.min() - self.half_v.max()))
        ihi = int(np.floor(self.x32.max() - self.half_v.min()))
        jlo = int(j0.min())
        ni, nj = ihi - ilo + 2, int(j0.max()) - jlo + 2
        ci, cj = np.meshgrid(np.arange(ni) + ilo, np.arange(nj) + jlo)
        if period is not None:
            # Translating by the vertical period moves (i, j) to (i - M, j + 2M);
            # fold j into [0, 2M) and shift i to match, then wrap i.
            n_x, m = period
            k = np.floor_divide(cj, 2 * m)
            cj = cj - 2 * m * k
            ci = np.mod(ci + m * k, n_x)
        self._table_from_hash(hash2(ci, cj, self.seed))
        self.ntab = ni
        # Table index of corner (i0, j0) is i0 + row_base: the row's part, per row.
        self.row_base = ((j0 - jlo) * ni - ilo).astype(np.intp)[:, None]

    # ------------------------------------------------------------------ eval
    def layer(self, t: float) -> np.ndarray:
        """Signed layer in [-1, 1] at loop phase ``t`` (``t`` and ``t + 1`` agree)."""
        t = np.float32(t)
        if self.kind == "white":
            p = self.base + self.spins * t
            return np.float32(1) - np.float32(2) * np.abs(np.float32(2) * (p - np.floor(p)) - 1)
        ang = TWO_PI * (self.phase + self.spins * t)
        if self.kind == "value":
            return self._value(np.cos(ang))
        if self.kind == "gradient":
            return self._perlin(np.cos(ang), np.sin(ang))
        if self.kind == "simplex":
            return self._simplex(np.cos(ang).ravel(), np.sin(ang).ravel())
        return self._worley(ang)

    def _value(self, vals):
        ax, ay = self.ax, self.ay
        wx1 = _fade(ax.frac)
        wx0 = np.float32(1) - wx1
        row = vals[:, ax.local] * wx0 + vals[:, ax.local + 1] * wx1  # (rows+1, W)
        wy1 = _fade(ay.frac)[:, None]
        return row[ay.local] * (np.float32(1) - wy1) + row[ay.local + 1] * wy1

    def _perlin(self, gx, gy):
        ax, ay = self.ax, self.ay
        fx = ax.frac
        wx1 = _fade(fx)
        wx0 = np.float32(1) - wx1
        c0, c1 = ax.local, ax.local + 1
        # Interpolate along x on the lattice rows first: p holds the x part of
        # g.d, q the y-gradient weights still to be multiplied by dy.
        p = gx[:, c0] * (wx0 * fx) + gx[:, c1] * (wx1 * (fx - np.float32(1)))
        q = gy[:, c0] * wx0 + gy[:, c1] * wx1
        fy = ay.frac[:, None]
        wy1 = _fade(ay.frac)[:, None]
        r0, r1 = ay.local, ay.local + 1
        lo = p[r0] + q[r0] * fy
        hi = p[r1] + q[r1] * (fy - np.float32(1))
        out = lo * (np.float32(1) - wy1) + hi * wy1
        out *= np.float32(1.0) / PERLIN_SUP
        return out

    def _simplex(self, gx, gy):
        h, w = self.shape
        out = np.empty((h, w), dtype=np.float32)
        block = SimplexBlocks(w)
        grads = self._simplex_grads(gx, gy)
        for r0, r1 in block.ranges(h):
            self._simplex_rows(grads, r0, r1, out[r0:r1], block.buffers(r1 - r0))
        out *= np.float32(1) / SIMPLEX_SUP
        return out

    def simplex_rows(self, t: float):
        """``rows(r0, r1, buffers)``: rows r0..r1 of :meth:`layer` at phase ``t`` (the same
        values), for callers that combine octaves block by block (:class:`SimplexBlocks`)."""
        ang = TWO_PI * (self.phase + self.spins * np.float32(t))
        grads = self._simplex_grads(np.cos(ang).ravel(), np.sin(ang).ravel())

        def rows(r0, r1, buffers):
            out = np.empty((r1 - r0, self.shape[1]), dtype=np.float32)
            self._simplex_rows(grads, r0, r1, out, buffers)
            out *= np.float32(1) / SIMPLEX_SUP
            return out

        return rows

    @staticmethod
    def _simplex_grads(gx, gy):
        # Both gradient components in one complex table: one gather per corner, not two.
        grads = np.empty(gx.shape, dtype=np.complex64)
        grads.real, grads.imag = gx, gy
        return grads

    def _simplex_rows(self, grads, r0, r1, out, buffers):
        """Rows r0..r1 of the (unscaled) simplex sum into ``out``. Every value comes from
        the same float32 operations in the same order whatever the block size (and as
        before the blocks: the output bytes did not change)."""
        n = self.ntab
        s32 = np.float32(SQRT3_2)
        u, dx, tt, dy2d, X, p, zeros, third, g = buffers
        np.subtract(self.x32[None, :], self.half_v[r0:r1], out=u)
        i0f = np.floor(u)
        fu = np.subtract(u, i0f, out=u)
        base = i0f.astype(np.intp)
        base += self.row_base[r0:r1]
        np.add(fu, self.half_fv[r0:r1], out=X)
        upper = np.add(fu, self.fv32[r0:r1], out=dy2d) > np.float32(1)
        # The third corner is (0, 0) or (1, 1): one index array for it.
        np.multiply(upper, n + 1, out=third)
        third += base
        upper = upper.astype(np.float32)
        Y = self.Y[r0:r1]
        out[...] = 0
        # Corner (di, dj) sits at (di + dj/2, dj*sqrt(3)/2) from corner (i0, j0):
        # A = (1, 0) and B = (0, 1) use table views shifted by 1 and by a row,
        # so one base index array serves both without index arithmetic.
        corners = (
            (np.float32(1.0), Y, grads[1:], base),
            (np.float32(0.5), Y - s32, grads[n:], base),
            (None, None, grads, third),
        )
        for shift, dy, table, idx in corners:
            if shift is None:  # third corner: (0, 0) below the diagonal, (1, 1) above
                np.multiply(upper, np.float32(1.5), out=dx)
                np.subtract(X, dx, out=dx)
                np.multiply(upper, s32, out=dy2d)
                np.subtract(Y, dy2d, out=dy2d)
                dy = dy2d
            else:
                np.subtract(X, shift, out=dx)
            np.multiply(dx, dx, out=tt)
            np.subtract(SIMPLEX_R2 - dy * dy, tt, out=tt)
            # max(tt, 0): against an array of zeros, NumPy's fast loop (a scalar 0 takes
            # a path several times slower).
            np.maximum(tt, zeros, out=tt)
            tt *= tt
            tt *= tt
            # (gx, gy) of the corner at every pixel; the indices are in range by
            # construction, and take(mode="clip") skips the bounds check.
            np.take(table, idx, mode="clip", out=g)
            np.multiply(g.real, dx, out=p)
            g2 = np.multiply(g.imag, dy, out=dx)  # dx is not needed any more
            p += g2
            p *= tt
            out += p

    def _worley(self, ang):
        ax, ay = self.ax, self.ay
        offx = np.float32(0.5) + self.radius * np.cos(ang)
        offy = np.float32(0.5) + self.radius * np.sin(ang)
        fx = ax.frac[None, :]
        fy = ay.frac[:, None]
        best = None
        for dj in (-1, 0, 1):
            rows = ay.local + 1 + dj  # tables are padded by one cell
            tx, ty = offx[rows], offy[rows]  # (H, cols)
            for di in (-1, 0, 1):
                cols = ax.local + 1 + di
                dx = fx - (np.float32(di) + tx[:, cols])
                dy = fy - (np.float32(dj) + ty[:, cols])
                d2 = dx * dx + dy * dy
                best = d2 if best is None else np.minimum(best, d2, out=best)
        f1 = np.sqrt(best)
        f1 *= np.float32(2.0) / WORLEY_SUP
        f1 -= np.float32(1)
        return f1
