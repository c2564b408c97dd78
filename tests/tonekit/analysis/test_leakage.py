"""Hidden-surface leakage between a render and its front-surface-only reference."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tonekit.analysis import AnalysisError, hidden_surface_leakage, leakage_map


def over(front_rgb, front_a, back_rgb, back_a):
    """Straight-alpha 'over' of one layer onto another."""
    a = front_a + (1 - front_a) * back_a
    rgb = (front_rgb * front_a + back_rgb * back_a * (1 - front_a)) / a
    return rgb, a


@pytest.fixture
def pair():
    h, w = 40, 60
    yy, xx = np.mgrid[:h, :w]
    coverage = np.hypot(xx - 30, yy - 20) < 15
    front, a_front = np.array([0.8, 0.2, 0.2]), 0.5
    back, a_back = np.array([0.1, 0.1, 0.9]), 0.5
    ref = np.zeros((h, w, 4), np.float32)
    ref[coverage, :3] = front
    ref[coverage, 3] = a_front
    naive = ref.copy()
    leak = coverage & (xx < 30)  # a back face shows through the left half
    rgb, a = over(front, a_front, back, a_back)
    naive[leak, :3] = rgb
    naive[leak, 3] = a
    # premultiplied difference, channel by channel: the largest is the expected magnitude
    expected = np.max(np.abs(np.append(rgb * a - front * a_front, a - a_front)))
    return naive, ref, coverage, leak, expected


def test_constructed_leak_fraction_and_magnitude(pair):
    naive, ref, coverage, leak, expected = pair
    r = hidden_surface_leakage(naive, ref, mask=coverage)
    assert_allclose(r["fraction"], leak.sum() / coverage.sum())
    assert_allclose(r["mean_magnitude"], expected, rtol=1e-5)
    assert_allclose(r["max"], expected, rtol=1e-5)
    assert_allclose(r["mean_difference"], expected * leak.sum() / coverage.sum(), rtol=1e-5)


def test_front_only_render_has_no_leak(pair):
    _, ref, coverage, _, _ = pair
    noisy = ref + np.float32(1 / 255) * (np.indices(ref.shape[:2]).sum(0) % 2)[..., None]
    r = hidden_surface_leakage(noisy.astype(np.float32), ref, mask=coverage)  # under tol
    assert r["fraction"] == 0.0 and r["mean_magnitude"] == 0.0


def test_colour_under_zero_alpha_does_not_count():
    ref = np.zeros((4, 4, 4), np.float32)
    other = ref.copy()
    other[..., :3] = 1.0  # different colour, but invisible (alpha 0)
    assert leakage_map(other, ref).max() == 0.0


def test_shapes_must_match():
    with pytest.raises(AnalysisError, match="reference"):
        leakage_map(np.zeros((4, 4, 4)), np.zeros((4, 5, 4)))
