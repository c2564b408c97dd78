"""Dots and point spectra: white noise, a jittered grid and blue noise come out in order."""

import cv2
import numpy as np
import pytest
from numpy.testing import assert_allclose

from tonekit.analysis import (
    clark_evans_ratio,
    dot_stats,
    find_dots,
    low_frequency_ratio,
    nearest_neighbor_distances,
    normalized_min_distance,
    point_power_spectrum,
    radial_power_spectrum,
)

SIZE = 128  # domain side in pixels
SIDE = 16  # jittered grid: SIDE x SIDE points
N = SIDE * SIDE


def dart_throwing(n, radius, rng, size=SIZE):
    """Blue noise by plain dart throwing: accept a uniform candidate if no point is within radius.

    A background grid with cells of radius / sqrt(2) holds at most one point each,
    so a candidate only checks the 5 x 5 cells around it.
    """
    cell = radius / np.sqrt(2)
    cells = int(np.ceil(size / cell))
    grid = -np.ones((cells, cells), int)
    pts = []
    for cand in rng.random((200 * n, 2)) * size:
        i, j = (cand // cell).astype(int)
        near = grid[max(0, i - 2) : i + 3, max(0, j - 2) : j + 3]
        near = near[near >= 0]
        if near.size and np.min(np.sum((np.array(pts)[near] - cand) ** 2, 1)) < radius**2:
            continue
        grid[i, j] = len(pts)
        pts.append(cand)
        if len(pts) == n:
            return np.array(pts)
    raise AssertionError("dart throwing did not place every point; lower the radius")


@pytest.fixture(scope="module")
def point_sets():
    rng = np.random.default_rng(0)
    cell = SIZE / SIDE
    centres = np.stack(np.meshgrid(np.arange(SIDE), np.arange(SIDE)), -1).reshape(-1, 2) + 0.5
    jittered = centres * cell + rng.uniform(-0.25, 0.25, (N, 2)) * cell  # half-cell jitter
    white = rng.random((N, 2)) * SIZE
    d_max = np.sqrt(2 * SIZE * SIZE / (np.sqrt(3) * N))
    blue = dart_throwing(N, 0.7 * d_max, rng)
    return {"white": white, "jittered": jittered, "blue": blue}


def lf_ratio(points):
    f, p = point_power_spectrum(points, domain=(SIZE, SIZE))
    return low_frequency_ratio(f, p, cutoff=0.5)


def test_spectrum_low_frequency_ratio_orders_the_sets(point_sets):
    lf = {k: lf_ratio(v) for k, v in point_sets.items()}
    assert 0.7 < lf["white"] < 1.4  # white noise: flat spectrum
    assert lf["blue"] < 0.5 * lf["white"]
    assert lf["jittered"] < 0.5 * lf["white"]


def test_normalized_min_distance_orders_the_sets(point_sets):
    area = SIZE * SIZE
    md = {k: normalized_min_distance(v, area=area) for k, v in point_sets.items()}
    assert md["white"] < 0.1
    assert 0.3 < md["jittered"] < md["blue"]
    assert md["blue"] >= 0.7  # the dart radius, by construction
    ce = {k: clark_evans_ratio(v, area=area) for k, v in point_sets.items()}
    assert ce["white"] < ce["jittered"] and ce["white"] < ce["blue"]
    assert 0.85 < ce["white"] < 1.15


def test_hexagonal_lattice_has_normalized_distance_one():
    rows, cols = 12, 14
    dx = 1.0
    pts = [
        (c * dx + (r % 2) * dx / 2, r * dx * np.sqrt(3) / 2)
        for r in range(rows)
        for c in range(cols)
    ]
    area = rows * cols * dx * dx * np.sqrt(3) / 2  # one hexagonal cell per point
    assert_allclose(normalized_min_distance(pts, area=area), 1.0, rtol=1e-9)


def test_white_noise_spectrum_is_about_one_inside_any_mask():
    rng = np.random.default_rng(3)
    mask = np.zeros((SIZE, SIZE), bool)
    mask[:, :80] = True
    mask[:40, :] = True  # an L-shaped window
    pts = rng.random((20000, 2)) * SIZE
    keep = mask[pts[:, 1].astype(int), pts[:, 0].astype(int)]
    pts = pts[keep][:600]
    f, p = point_power_spectrum(pts, domain=(SIZE, SIZE), mask=mask)
    assert 0.7 < p[f <= 0.5].mean() < 1.4  # the window's own spectrum is subtracted
    assert 0.8 < p.mean() < 1.2


def test_direct_and_fft_spectra_agree_on_pixel_positions():
    rng = np.random.default_rng(1)
    mask = np.ones((60, 80), bool)
    mask[:20, :30] = False
    pts = rng.integers(0, 60, (300, 2)).astype(float)
    pts = pts[mask[pts[:, 1].astype(int), pts[:, 0].astype(int)]]
    a = point_power_spectrum(pts, domain=(80, 60), mask=mask, method="direct")
    b = point_power_spectrum(pts, domain=(80, 60), mask=mask, method="fft")
    assert_allclose(a[0], b[0])
    assert_allclose(a[1], b[1], rtol=1e-4, atol=1e-4)


def render_dots(points, radius=1.5, size=SIZE):
    img = np.ones((size * 4, size * 4), np.float32)
    for x, y in points:  # draw at 4x and area-average: antialiased dots
        cv2.circle(img, (int(x * 4), int(y * 4)), int(radius * 4), 0.0, -1)
    return cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA)


def test_find_dots_and_dot_stats_on_a_stipple_image(point_sets):
    img = render_dots(point_sets["blue"])
    dots = find_dots(img, threshold=0.5)
    assert len(dots.areas) == N
    stats = dot_stats(img, threshold=0.5)
    assert stats["count"] == N
    assert 5 <= stats["mean_area"] <= 12  # discs of radius 1.5 px
    assert stats["min_distance"] > 0.5
    white = dot_stats(render_dots(point_sets["white"]), threshold=0.5)
    assert white["count"] < N  # white-noise dots touch and merge
    assert stats["low_frequency_ratio"] < white["low_frequency_ratio"]


def test_find_dots_areas_centroids_and_mask():
    img = np.ones((20, 20), np.float32)
    img[2:4, 2:4] = 0
    img[10:13, 10:13] = 0
    dots = find_dots(img)
    assert dots.areas.tolist() == [4, 9]
    assert_allclose(dots.centroids, [[2.5, 2.5], [11, 11]])
    mask = np.zeros((20, 20), bool)
    mask[8:, 8:] = True
    assert find_dots(img, mask=mask).areas.tolist() == [9]
    assert find_dots(img, min_area=5).areas.tolist() == [9]
    assert find_dots(1 - img, dark=False).areas.tolist() == [4, 9]


def test_nearest_neighbours():
    assert_allclose(nearest_neighbor_distances([[0, 0], [3, 4], [10, 0]]), [5, 5, np.hypot(7, 4)])


def test_radial_spectrum_white_flat_smooth_low():
    rng = np.random.default_rng(0)
    noise = rng.random((64, 64)).astype(np.float32)
    f, p = radial_power_spectrum(noise)
    assert_allclose(p.mean(), 1 / 12, rtol=0.15)
    assert 0.6 < low_frequency_ratio(f, p, cutoff=0.1) < 1.6
    smooth = cv2.GaussianBlur(noise, (0, 0), 3)
    fs, ps = radial_power_spectrum(smooth)
    assert low_frequency_ratio(fs, ps, cutoff=0.1) > 100
