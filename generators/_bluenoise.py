"""Blue-noise point sets: progressive Poisson-disk sampling and weighted Lloyd relaxation.

Points are ``(x, y)`` pixel coordinates in ``[0, W) x [0, H)``; pixel ``(row i,
col j)`` covers ``[j, j + 1) x [i, i + 1)``. Domains can be periodic per axis
(``wrap=(wrap_x, wrap_y)``), which is what makes stipple textures tile.

The sampler is *progressive* Poisson-disk dart throwing: the disk radius
shrinks level by level (by 2**(1/4)) and each level fills the gaps left by all
earlier points, so the points come out ordered and **every prefix is itself a
Poisson-disk (blue-noise) set**. Thresholding that rank against a density
gives nested blue-noise stipples: a dot present at a light tone is present
at every darker one. Each level is vectorised: all empty grid cells throw a
dart at once and conflicts are settled by random priority.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ._validate import ParameterError


def hex_spacing(area: float, n: int) -> float:
    """Nearest-neighbour distance of ``n`` points in hexagonal packing over ``area``."""
    return math.sqrt(2.0 * area / (math.sqrt(3.0) * max(n, 1)))


def _norm_wrap(wrap) -> tuple[bool, bool]:
    if isinstance(wrap, bool | np.bool_):
        return bool(wrap), bool(wrap)
    wx, wy = wrap
    return bool(wx), bool(wy)


def _boxsize(size: tuple[float, float], wrap: tuple[bool, bool]) -> np.ndarray:
    """cKDTree boxsize; a non-periodic axis gets a box so large its images never meet."""
    return np.array([s if w else 3.0 * s for s, w in zip(size, wrap, strict=True)], dtype=float)


def _tree(points: np.ndarray, size, wrap) -> cKDTree:
    return cKDTree(points, boxsize=_boxsize(size, wrap))


def _wrap_points(points: np.ndarray, size, wrap) -> np.ndarray:
    """Fold periodic axes into ``[0, size)`` and clamp the others inside the domain."""
    out = points.copy()
    for a in range(2):
        s = float(size[a])
        if wrap[a]:
            out[:, a] = np.mod(out[:, a], s)
            out[out[:, a] >= s, a] = 0.0  # mod can round up to s
        else:
            out[:, a] = np.clip(out[:, a], 0.0, np.nextafter(s, 0.0))
    return out


def _dart_level(
    points: np.ndarray,
    r: float,
    size,
    wrap,
    rng: np.random.Generator,
    *,
    max_trials: int = 40,
    patience: int = 3,
    enough: int | None = None,
) -> np.ndarray:
    """Add Poisson-disk points of radius ``r`` to ``points`` (all already >= r apart).

    Parallel dart throwing on a background grid of cells no wider than
    r/sqrt(2), so a cell holds at most one point. Each trial, every live empty
    cell throws one dart; a dart survives if no point and no dart of higher
    random priority lies within r (looked up in the neighbouring cells). A
    cell whose darts hit existing points ``patience`` times in a row is taken
    to be covered and retired, which makes the set nearly maximal at a
    fraction of the cost. Stops early once ``enough`` new points are in.
    Returns only the new points, in acceptance order.
    """
    w, h = float(size[0]), float(size[1])
    nx = max(1, math.ceil(w * math.sqrt(2.0) / r))
    ny = max(1, math.ceil(h * math.sqrt(2.0) / r))
    cx, cy = w / nx, h / ny
    kx, ky = math.ceil(r / cx), math.ceil(r / cy)
    # Offsets whose cells cannot hold a point closer than r are skipped.
    offsets = [
        (oy, ox)
        for oy in range(-ky, ky + 1)
        for ox in range(-kx, kx + 1)
        if (oy or ox) and (max(abs(ox) - 1, 0) * cx) ** 2 + (max(abs(oy) - 1, 0) * cy) ** 2 < r * r
    ]
    # Cell contents, one array each: x, y and a priority (+inf for accepted points, a draw
    # for darts, -inf for empty). Lookups go through copies padded by a halo of (kx, ky)
    # cells: periodic axes fill it with shifted images, the others leave it empty, so
    # neighbour distances need no wrapping or bounds tests. (Separate channels: the
    # neighbour gathers below are 1-D takes, the bulk of the time at the finest levels.)
    # Each grid is a view of a flat array with one more entry, a sentinel (NaN, -inf)
    # that the halo's invalid cells read (see `padded`).
    gx_flat = np.full(ny * nx + 1, np.nan)
    gy_flat = np.full(ny * nx + 1, np.nan)
    gp_flat = np.full(ny * nx + 1, -np.inf)
    gx, gy, gp = (a[:-1].reshape(ny, nx) for a in (gx_flat, gy_flat, gp_flat))
    if len(points):
        ix = np.clip((points[:, 0] / cx).astype(np.int64), 0, nx - 1)
        iy = np.clip((points[:, 1] / cy).astype(np.int64), 0, ny - 1)
        gx[iy, ix], gy[iy, ix], gp[iy, ix] = points[:, 0], points[:, 1], np.inf
    px_idx = np.arange(-kx, nx + kx)
    py_idx = np.arange(-ky, ny + ky)
    shift_x = np.floor_divide(px_idx, nx) * w
    shift_y = np.floor_divide(py_idx, ny) * h
    valid_x = wrap[0] | ((px_idx >= 0) & (px_idx < nx))
    valid_y = wrap[1] | ((py_idx >= 0) & (py_idx < ny))
    invalid = ~(valid_y[:, None] & valid_x[None, :])
    # The padded grids, flattened, as one gather from the flat grids: cell (i, j) of
    # the padding reads (i mod ny, j mod nx), or the sentinel where it is invalid.
    gather = (np.mod(py_idx, ny)[:, None] * nx + np.mod(px_idx, nx)[None, :]).astype(np.intp)
    gather[invalid] = ny * nx
    gather = gather.ravel()
    pad_shift_x = np.broadcast_to(shift_x[None, :], invalid.shape).ravel()
    pad_shift_y = np.broadcast_to(shift_y[:, None], invalid.shape).ravel()
    pw_ = nx + 2 * kx
    # intp, not int32: np.take converts any other index type on every call.
    flat_off = np.array([oy * pw_ + ox for oy, ox in offsets], dtype=np.intp)

    qxy = np.empty(len(gather), dtype=np.complex128)

    def padded() -> tuple[np.ndarray, np.ndarray]:
        # x and y as one complex array: a neighbour's position is then one gather.
        qxy.real = np.take(gx_flat, gather, mode="clip")
        qxy.real += pad_shift_x
        qxy.imag = np.take(gy_flat, gather, mode="clip")
        qxy.imag += pad_shift_y
        return qxy, np.take(gp_flat, gather, mode="clip")

    fails = np.zeros(ny * nx, dtype=np.int64)
    gp_cells = gp_flat[:-1]
    r2 = r * r
    new: list[np.ndarray] = []
    got = 0
    for _ in range(max_trials):
        if enough is not None and got >= enough:
            break
        # Live empty cells, as flat indices (row-major: the order np.nonzero gives).
        cell = np.flatnonzero(np.isneginf(gp_cells) & (fails < patience))
        m = len(cell)
        if m == 0:
            break
        ey, ex = np.divmod(cell, nx)
        px = (ex + rng.random(m)) * cx
        py = (ey + rng.random(m)) * cy
        prio = rng.random(m)
        gx_flat[cell], gy_flat[cell], gp_flat[cell] = px, py, prio
        qxy, qp = padded()
        base = ((ey + ky) * pw_ + (ex + kx)).astype(np.intp)
        pxy = px + 1j * py
        top = np.empty(m)
        # In blocks of darts, so that the (darts, neighbours) arrays stay in the CPU cache;
        # each dart's own numbers, whatever the block.
        for a in range(0, m, _DART_BLOCK):
            b = min(m, a + _DART_BLOCK)
            # (neighbour, dart): the max over neighbours below is then element-wise over rows.
            idx = flat_off[:, None] + base[None, a:b]
            # In range by construction (the halo): mode="clip" skips the bounds check.
            d = np.take(qxy, idx, mode="clip")
            # (px - qx)^2 + (py - qy)^2, the two differences taken at once as complex.
            np.subtract(pxy[None, a:b], d, out=d)
            dist2 = np.multiply(d.real, d.real)
            dist2 += np.multiply(d.imag, d.imag)
            # The highest priority within r: far neighbours are masked out (an empty cell's
            # distance is NaN, unmasked, but its priority is -inf already).
            q_prio = np.take(qp, idx, mode="clip")
            np.putmask(q_prio, dist2 >= r2, -np.inf)
            q_prio.max(axis=0, out=top[a:b])
        # Beaten by a rival dart of higher priority, or blocked by an accepted point (+inf
        # beats every dart): the dart leaves. Only blocking counts as a failure of the cell.
        rej = top > prio
        ok = ~rej
        blocked = top == np.inf
        fails[cell[blocked]] += 1
        fails[cell[ok]] = 0
        gone = cell[rej]
        gx_flat[gone], gy_flat[gone], gp_flat[gone] = np.nan, np.nan, -np.inf
        if ok.any():
            order = np.argsort(-prio[ok], kind="stable")
            kept = cell[ok][order]
            gp_flat[kept] = np.inf
            new.append(np.stack([gx_flat[kept], gy_flat[kept]], axis=1))
            got += len(kept)
    if not new:
        return np.zeros((0, 2))
    return np.concatenate(new)


#: Darts per block of the neighbour test in :func:`_dart_level` (its arrays: darts x
#: neighbour cells, about 20 of them).
_DART_BLOCK = 2048

#: Points of a maximal Poisson-disk set of radius r per unit area, times r^2
#: (random sequential adsorption jamming in 2-D: 0.547 * 4 / pi).
_MPS_DENSITY = 0.547 * 4.0 / math.pi
#: Share of the jamming count one level of :func:`_dart_level` reaches (measured ~0.75).
_FILL = 0.68
#: Radius ratio between successive progressive levels (~1.41x points per level).
_LEVEL_STEP = 2.0**0.25


def progressive_points(
    size: tuple[float, float], n: int, rng: np.random.Generator, *, wrap=(True, True)
) -> np.ndarray:
    """``n`` blue-noise points in ``[0, W) x [0, H)``, ordered so every prefix is blue noise.

    Progressive Poisson-disk sampling: level after level the disk radius
    shrinks by 2**(1/4) and darts fill the gaps left by all earlier points, so
    the first m points are always a Poisson-disk set (of the radius of the
    level that reached m). The last level is cut to exactly ``n``.
    """
    w, h = float(size[0]), float(size[1])
    wrap = _norm_wrap(wrap)
    if n <= 0:
        return np.zeros((0, 2), dtype=np.float64)
    r_final = math.sqrt(_FILL * _MPS_DENSITY * w * h / n)
    steps = max(0, math.ceil(math.log(0.5 * min(w, h) / r_final, _LEVEL_STEP)))
    r = r_final * _LEVEL_STEP**steps
    pts = np.zeros((0, 2))
    while len(pts) < n:
        add = _dart_level(pts, r, (w, h), wrap, rng, enough=n - len(pts))
        if len(add):
            pts = np.concatenate([pts, add])
        # Past r_final (a short level), creep down in finer steps.
        r = r / _LEVEL_STEP if r > r_final * 1.0001 else r / _LEVEL_STEP**0.5
    return pts[:n].copy()


def _pixel_centres(h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """x and y of every pixel centre, flattened row-major."""
    yy, xx = np.mgrid[0:h, 0:w]
    return xx.ravel() + 0.5, yy.ravel() + 0.5


#: A wrapped axis is padded by this many hexagonal spacings before checking.
_PAD_SPACINGS = 3.0
#: Chamfer (5x5 mask) distances are within a few percent of Euclidean; the
#: padding check allows for 10 %, plus two pixels for seed rounding.
_CHAMFER_SLACK = 1.1


def _site_images(pts: np.ndarray, size, wrap, pad: tuple[int, int]):
    """Seed pixels of every site copy that lands in the padded grid.

    Returns ``(site, shift_x, shift_y, rows, cols)``: for each copy, the site
    it copies, its periodic shift in pixels and its seed pixel in the padded
    grid (which is ``pad`` pixels larger on each side of a wrapped axis).
    """
    w, h = size
    px, py = pad
    n = len(pts)
    shifts_x = (-w, 0.0, w) if wrap[0] else (0.0,)
    shifts_y = (-h, 0.0, h) if wrap[1] else (0.0,)
    site, sxs, sys_, rows, cols = [], [], [], [], []
    idx = np.arange(n)
    for sy in shifts_y:
        for sx in shifts_x:
            c = np.floor(pts[:, 0] + sx).astype(np.int64) + px
            r = np.floor(pts[:, 1] + sy).astype(np.int64) + py
            keep = (c >= 0) & (c < w + 2 * px) & (r >= 0) & (r < h + 2 * py)
            site.append(idx[keep])
            cols.append(c[keep])
            rows.append(r[keep])
            sxs.append(np.full(int(keep.sum()), sx))
            sys_.append(np.full(int(keep.sum()), sy))
    return (
        np.concatenate(site),
        np.concatenate(sxs),
        np.concatenate(sys_),
        np.concatenate(rows),
        np.concatenate(cols),
    )


def _nearest_site_labels(pts: np.ndarray, shape, wrap, pad: tuple[int, int], priority=None):
    """Label every pixel with its nearest site copy.

    Every site copy is one zero pixel (its seed pixel) in a grid padded by
    ``pad`` on wrapped axes; ``cv2.distanceTransformWithLabels`` gives every
    pixel the label of its nearest seed in linear time (5x5 chamfer metric,
    distances to seed pixels). That is off by a pixel near cell borders, so
    border pixels (a 4-neighbour has another label) then take whichever of
    their own and their 4-neighbours' sites is nearest to their centre in
    exact float distance. Returns ``(labels, dist, images)``: the ``(h, w)``
    labels of the unpadded pixels, their chamfer distances to the nearest
    seed, and ``images = (site, shift_x, shift_y, label)`` of the site
    copies. Where copies share a seed pixel one owns it (the site with the
    highest ``priority``, then the highest index); the others get label 0
    and own no pixel.
    """
    h, w = shape
    px, py = pad
    site, shx, shy, rows, cols = _site_images(pts, (float(w), float(h)), wrap, pad)
    seeds = np.ones((h + 2 * py, w + 2 * px), dtype=np.uint8)
    seeds[rows, cols] = 0
    dist, lab = cv2.distanceTransformWithLabels(
        seeds, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    seed_label = lab[rows, cols].astype(np.int64)
    # One owner per seed pixel: of the copies there, the highest priority,
    # then the highest index.
    m = len(seed_label)
    prio = np.zeros(m, dtype=np.int8) if priority is None else priority[site]
    order = np.lexsort((np.arange(m), prio, seed_label))
    ranked = seed_label[order]
    last = np.ones(m, dtype=bool)
    last[:-1] = ranked[1:] != ranked[:-1]
    k = int(seed_label.max()) + 1
    owner = np.full(k, -1, dtype=np.int64)
    owner[ranked[last]] = order[last]
    seed_label[owner[seed_label] != np.arange(m)] = 0
    # Exact position of each label's site copy, in padded pixel coordinates.
    has = owner >= 0
    lx = np.full(k, np.inf)
    ly = np.full(k, np.inf)
    lx[has] = pts[site[owner[has]], 0] + shx[owner[has]] + px
    ly[has] = pts[site[owner[has]], 1] + shy[owner[has]] + py
    # A one-pixel ring around the inner grid (edge copies on unwrapped axes).
    ring = np.pad(lab, ((0 if py else 1,) * 2, (0 if px else 1,) * 2), mode="edge")
    oy, ox = (py if py else 1), (px if px else 1)
    rw = ring.shape[1]
    core = ring[oy : oy + h, ox : ox + w]
    ring_flat = ring.ravel()
    labels = core.copy()
    flat_labels = labels.ravel()
    lx, ly = lx.astype(np.float32), ly.astype(np.float32)
    for dy, dx in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        at = np.flatnonzero(ring[oy + dy : oy + dy + h, ox + dx : ox + dx + w] != core)
        qy, qx = np.divmod(at, w)
        cand = ring_flat[(qy + (oy + dy)) * rw + (qx + (ox + dx))]
        own = flat_labels[at]
        qx = qx.astype(np.float32) + np.float32(px + 0.5)
        qy = qy.astype(np.float32) + np.float32(py + 0.5)
        d_own = np.square(qx - lx[own]) + np.square(qy - ly[own])
        d_cand = np.square(qx - lx[cand]) + np.square(qy - ly[cand])
        closer = d_cand < d_own
        flat_labels[at[closer]] = cand[closer]
    return labels, dist[py : py + h, px : px + w], (site, shx, shy, seed_label)


def lloyd_relax(
    points: np.ndarray,
    shape: tuple[int, int],
    *,
    weights: np.ndarray | None = None,
    iterations: int = 1,
    wrap=(True, True),
    progress=None,
) -> np.ndarray:
    """Weighted Lloyd relaxation (Secord 2002) on the pixel grid.

    Each iteration assigns every pixel centre to its nearest site and moves
    each site to the ``weights``-weighted centroid of its pixels. The
    assignment is a distance transform with labels
    (``cv2.distanceTransformWithLabels``, linear in the pixel count, each
    site seeded at the pixel that holds it); the pixels along cell borders,
    where those labels can be a pixel off, then take the nearest of their
    own and their 4-neighbours' sites in exact float distance. The centroids
    are ``np.bincount`` sums. An iteration costs a few passes over the grid
    whatever the number of sites, and lands within a fraction of a percent
    of exact (k-d tree) Lloyd's energy.

    Parameters
    ----------
    points : (N, 2) array
        Sites as ``(x, y)`` pixel coordinates; pixel ``(i, j)`` covers
        ``[j, j + 1) x [i, i + 1)``.
    shape : (int, int)
        ``(H, W)`` of the pixel grid (and of ``weights``).
    weights : (H, W) array, optional
        Non-negative density; uniform if omitted. Sites whose cell has no
        weight stay where they are. A site in the same pixel as another has
        no cell of its own: it jumps to the pixel of largest ``w * d**2``
        (the biggest weighted gap), as Lloyd implementations re-seed empty
        cells.
    iterations : int
        Number of Lloyd steps; 0 returns the points (folded into the domain).
    wrap : bool or (bool, bool)
        Periodic domain along (x, y). A wrapped axis is labelled on a grid
        padded with the periodic copies of the sites (the padding grows until
        no pixel's nearest site can lie beyond it), so cells that straddle
        an edge are whole and the result tiles.
    progress : callable, optional
        ``progress(done, iterations)`` after each iteration.

    Returns
    -------
    ndarray, shape (N, 2), float64
        The relaxed sites, folded into the domain (wrapped axes) or clamped
        inside it. Same input, same bytes.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> pts = rng.random((200, 2)) * 64
    >>> out = lloyd_relax(pts, (64, 64), iterations=10)
    >>> out.shape
    (200, 2)
    >>> bool(centroidal_energy(out, (64, 64)) < centroidal_energy(pts, (64, 64)))
    True
    """
    return relax_sites(
        points, shape, weights=weights, iterations=iterations, wrap=wrap, progress=progress
    )


def _gap_pixels(weights: np.ndarray, dist: np.ndarray, k: int) -> np.ndarray:
    """Centres of up to ``k`` pixels of largest ``weights * dist**2``, spread apart.

    Greedy: take the best pixel, blank a square of half its distance around
    it, repeat; stop early where the rest has no weight. Returns ``(m, 2)``
    as ``(x, y)``, ``m <= k``.
    """
    score = weights * np.square(dist.astype(np.float64))
    h, w = score.shape
    out = []
    for _ in range(k):
        j = int(np.argmax(score))
        r, c = divmod(j, w)
        if score[r, c] <= 0.0:
            break
        out.append((c + 0.5, r + 0.5))
        half = max(1, int(0.5 * float(dist[r, c])))
        score[max(r - half, 0) : r + half + 1, max(c - half, 0) : c + half + 1] = 0.0
    return np.array(out, dtype=np.float64).reshape(-1, 2)


def relax_sites(
    points: np.ndarray,
    shape: tuple[int, int],
    *,
    weights: np.ndarray | None = None,
    iterations: int = 1,
    wrap=(True, True),
    progress=None,
    movable: np.ndarray | None = None,
) -> np.ndarray:
    """:func:`lloyd_relax` where only the sites with ``movable`` True move.

    The fixed sites still own their cells, so the movable ones spread into
    the gaps between them (progressive relaxation of nested stipple levels).
    """
    h, wdt = int(shape[0]), int(shape[1])
    wrap = _norm_wrap(wrap)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2).copy()
    size = (float(wdt), float(h))
    priority = None
    if movable is not None:
        movable = np.asarray(movable, dtype=bool)
        priority = (~movable).astype(np.int8)  # fixed sites keep a shared pixel
    if len(pts) == 0 or iterations <= 0:
        return _wrap_points(pts, size, wrap) if len(pts) else pts
    if weights is None:
        wts = np.ones(h * wdt)
    else:
        wts = np.asarray(weights, dtype=np.float64)
        if wts.shape != (h, wdt):
            raise ParameterError(f"weights: expected shape {(h, wdt)}, got {wts.shape}")
        wts = wts.ravel()
    xc, yc = _pixel_centres(h, wdt)
    wx, wy = wts * xc, wts * yc
    n = len(pts)
    spacing = hex_spacing(h * wdt, n)
    limit = (wdt // 2 + 2 if wrap[0] else 0, h // 2 + 2 if wrap[1] else 0)
    margin = math.ceil(_PAD_SPACINGS * spacing) + 2
    for i in range(iterations):
        pts = _wrap_points(pts, size, wrap)
        while True:
            pad = (min(margin, limit[0]), min(margin, limit[1]))
            lab, dist, (site, shx, shy, seed_label) = _nearest_site_labels(
                pts, (h, wdt), wrap, pad, priority
            )
            need = math.ceil(_CHAMFER_SLACK * float(dist.max())) + 2
            if all(p >= need or p == lim for p, lim in zip(pad, limit, strict=True)):
                break
            margin = need
        flat = lab.ravel().astype(np.intp)
        k = int(seed_label.max()) + 1
        mass_l = np.bincount(flat, wts, minlength=k)
        mx_l = np.bincount(flat, wx, minlength=k)
        my_l = np.bincount(flat, wy, minlength=k)
        # Per copy: its pixels' sums, moved back into the site's own frame.
        owned = seed_label > 0
        m_i = np.where(owned, mass_l[seed_label], 0.0)
        sx_i = np.where(owned, mx_l[seed_label], 0.0) - m_i * shx
        sy_i = np.where(owned, my_l[seed_label], 0.0) - m_i * shy
        mass = np.bincount(site, m_i, minlength=n)
        sx = np.bincount(site, sx_i, minlength=n)
        sy = np.bincount(site, sy_i, minlength=n)
        ok = mass > 0
        if movable is not None:
            ok &= movable
        pts[ok, 0] = sx[ok] / mass[ok]
        pts[ok, 1] = sy[ok] / mass[ok]
        # A site that shares its seed pixel with another owns no cell and
        # would never move away; it jumps to the pixel that adds the most
        # energy (largest w * d**2: the biggest weighted gap).
        lost = np.bincount(site, owned, minlength=n) == 0
        if movable is not None:
            lost &= movable
        if lost.any():
            idx = np.flatnonzero(lost)
            gaps = _gap_pixels(wts.reshape(h, wdt), dist, len(idx))
            pts[idx[: len(gaps)]] = gaps
        if progress is not None:
            progress(i + 1, iterations)
    return _wrap_points(pts, size, wrap)


def centroidal_energy(
    points: np.ndarray, shape: tuple[int, int], *, weights=None, wrap=(True, True)
) -> float:
    """Weighted centroidal energy: ``sum(w * d**2)`` over pixel centres.

    ``d`` is the exact Euclidean distance from each pixel centre to its
    nearest site (a k-d tree, periodic on wrapped axes), so it judges any
    relaxation by the same measure; lower is better spaced for the density.

    Examples
    --------
    >>> pts = np.array([[16.0, 16.0]])
    >>> round(centroidal_energy(pts, (32, 32), wrap=True) / 32**4, 3)  # one site: ~L**4 / 6
    0.167
    """
    h, wdt = int(shape[0]), int(shape[1])
    wrap = _norm_wrap(wrap)
    size = (float(wdt), float(h))
    pts = _wrap_points(np.asarray(points, dtype=np.float64).reshape(-1, 2), size, wrap)
    xc, yc = _pixel_centres(h, wdt)
    d, _ = _tree(pts, size, wrap).query(np.column_stack([xc, yc]), workers=-1)
    wts = 1.0 if weights is None else np.asarray(weights, dtype=np.float64).ravel()
    return float(np.sum(wts * d * d))


def normalized_min_distance(points: np.ndarray, shape, *, wrap=(True, True)) -> float:
    """Smallest nearest-neighbour distance over the hexagonal-packing spacing.

    ``shape`` is the ``(H, W)`` domain. 1 is a perfect hexagonal lattice,
    ~0.75 a maximal Poisson-disk set, and white noise gives values near 0
    that shrink as the count grows.
    """
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2:
        return float("nan")
    wrap = _norm_wrap(wrap)
    size = (float(shape[1]), float(shape[0]))
    pts = _wrap_points(pts, size, wrap)
    d, _ = _tree(pts, size, wrap).query(pts, k=2)
    return float(d[:, 1].min() / hex_spacing(size[0] * size[1], len(pts)))


def radial_power_spectrum(points: np.ndarray, shape) -> tuple[np.ndarray, np.ndarray]:
    """Radially averaged periodogram of a point set on an integer ``(H, W)`` torus.

    Points are binned into an ``H x W`` count image whose FFT power is divided
    by N, so white noise is flat at ~1 and blue noise is well below 1 at low
    frequencies. Returns ``(radius, power)`` with the radius in cycles per
    domain width; the DC bin is dropped.
    """
    h, w = int(shape[0]), int(shape[1])
    pts = np.asarray(points, dtype=np.float64)
    cols = np.clip(np.floor(pts[:, 0]).astype(np.int64), 0, w - 1)
    rows = np.clip(np.floor(pts[:, 1]).astype(np.int64), 0, h - 1)
    img = np.bincount(rows * w + cols, minlength=w * h).reshape(h, w).astype(np.float64)
    power = np.abs(np.fft.fft2(img)) ** 2 / max(len(pts), 1)
    fy = np.fft.fftfreq(h) * h * (w / h)  # both axes in cycles per width
    fx = np.fft.fftfreq(w) * w
    rbin = np.round(np.hypot(fx[None, :], fy[:, None])).astype(np.int64)
    nb = int(rbin.max()) + 1
    s = np.bincount(rbin.ravel(), power.ravel(), minlength=nb)
    c = np.bincount(rbin.ravel(), minlength=nb)
    ok = c > 0
    r = np.arange(nb)[ok]
    p = s[ok] / c[ok]
    return r[1:], p[1:]
