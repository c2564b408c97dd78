"""Masked Spearman correlation, shared-rank correlations and response curves."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.stats import rankdata, spearmanr

from tonekit.analysis import average_ranks, rank_correlations, response_curve, spearman


def ramp(h=16, w=32):
    return np.tile(np.linspace(0, 1, w, dtype=np.float32), (h, 1))


def test_ramp_against_itself_and_its_reverse():
    r = ramp()
    assert_allclose(spearman(r, r), 1.0)
    assert_allclose(spearman(r, 1 - r), -1.0)
    assert_allclose(spearman(r, r**3), 1.0)  # ranks only: any increasing map


def test_agrees_with_scipy_on_data_with_ties():
    rng = np.random.default_rng(0)
    a = np.round(rng.random((40, 50)) * 6).astype(np.float32)  # many ties
    b = (a + rng.normal(0, 2, a.shape)).astype(np.float32)
    mask = rng.random(a.shape) > 0.3
    ref = spearmanr(a[mask], b[mask]).statistic
    assert_allclose(spearman(a, b, mask=mask, max_samples=None), ref, atol=1e-12)
    for v in (a.ravel(), b.ravel(), np.zeros(5), np.array([3.0])):
        assert_allclose(average_ranks(v), rankdata(v))


def test_mask_and_constant_input():
    r = ramp()
    mask = np.zeros(r.shape, bool)
    mask[:, :16] = True
    v = np.where(mask, r, 1 - r)  # rising inside the mask, falling outside
    assert_allclose(spearman(v, r, mask=mask), 1.0)
    assert_allclose(spearman(v, r, mask=~mask), -1.0)
    assert np.isnan(spearman(np.ones_like(r), r))


def test_subsample_is_repeatable_and_close():
    rng = np.random.default_rng(1)
    a = rng.random((200, 200)).astype(np.float32)
    b = (a + rng.normal(0, 0.5, a.shape)).astype(np.float32)
    full = spearman(a, b, max_samples=None)
    sub = spearman(a, b, max_samples=5000, rng=7)
    assert sub == spearman(a, b, max_samples=5000, rng=7)
    assert abs(sub - full) < 0.05


def test_rank_correlations_equal_spearman_pairwise():
    rng = np.random.default_rng(2)
    fields = {k: rng.random((120, 120)).astype(np.float32) for k in "abc"}
    fields["c"] = fields["a"] * 0.5 + fields["c"] * 0.5
    mask = rng.random((120, 120)) > 0.5
    pairs = [("a", "b"), ("a", "c"), ("b", "c")]
    many = rank_correlations(fields, pairs, mask=mask, max_samples=2000, rng=3)
    for x, y in pairs:
        assert many[(x, y)] == spearman(fields[x], fields[y], mask=mask, max_samples=2000, rng=3)
    assert many[("a", "c")] > 0.5
    with pytest.raises(ValueError, match="pairs"):
        rank_correlations(fields, [("a", "zz")])


def test_response_curve_known_values():
    x = ramp(2, 10)
    centres, stat, counts = response_curve(2 * x, x, bins=2)
    assert_allclose(centres, [0.25, 0.75])
    assert_allclose(
        stat, [2 * np.mean(np.linspace(0, 1, 10)[:5]), 2 * np.mean(np.linspace(0, 1, 10)[5:])]
    )
    assert counts.tolist() == [10, 10]
    centres, med, counts = response_curve(x, x, bins=[0, 0.5, 2.0, 3.0], statistic="median")
    assert counts.tolist() == [10, 10, 0]
    assert np.isnan(med[2])
    _, sd, _ = response_curve(np.ones_like(x), x, bins=4, statistic="std")
    assert_allclose(sd, 0, atol=1e-12)


def test_response_curve_by_depth_inside_mask():
    depth = ramp() * 10 + 1
    alpha = 1.0 - (depth - 1) / 10  # alpha falls linearly with depth
    mask = np.ones(depth.shape, bool)
    mask[:, -4:] = False
    centres, stat, counts = response_curve(alpha, depth, mask=mask, bins=5)
    assert counts.sum() == mask.sum()
    assert np.all(np.diff(stat) < 0)
    assert_allclose(stat, 1.0 - (centres - 1) / 10, atol=0.02)
