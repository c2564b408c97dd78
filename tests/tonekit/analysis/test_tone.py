"""Tone: luma, luminance, statistics, tone levels (robust to antialiasing), local contrast."""

import cv2
import numpy as np
import pytest
from numpy.testing import assert_allclose
from tonekit.generators.color import luminance as generators_luminance

from tonekit.analysis import (
    local_contrast,
    local_contrast_map,
    luma,
    luminance,
    luminance_stats,
    tone_levels,
    tone_modes,
)


def bands(n, width=240, height=40, lo=0.05, hi=0.95):
    """n flat vertical bands of evenly spaced grey levels, (H, W) in [0, 1]."""
    values = np.linspace(lo, hi, n)
    cols = np.repeat(values, int(np.ceil(width / n)))[:width]
    return np.tile(cols, (height, 1)).astype(np.float32)


def test_luminance_matches_generators_and_passes_scalars_through():
    rng = np.random.default_rng(0)
    rgba = rng.random((16, 16, 4)).astype(np.float32)
    assert_allclose(luminance(rgba), generators_luminance(rgba), atol=3e-5)
    field = rng.random((5, 7)).astype(np.float32) * 10  # e.g. a depth AOV: unchanged
    assert_allclose(luminance(field), field)
    grey = np.full((2, 2, 1), 0.5, np.float32)
    assert_allclose(luminance(grey), generators_luminance(np.repeat(grey, 3, -1)), atol=3e-5)


def test_luma_weights_encoded_values():
    rng = np.random.default_rng(1)
    rgb = rng.random((8, 8, 3)).astype(np.float32)
    assert_allclose(luma(rgb), rgb @ np.array([0.2126, 0.7152, 0.0722]), rtol=1e-5)
    grey = np.full((2, 2, 3), 0.5, np.float32)
    assert_allclose(luma(grey), 0.5, rtol=1e-6)  # the grey level as stored
    assert luminance(grey)[0, 0] < 0.25  # linear light: much darker


def test_luminance_stats_of_known_values():
    img = np.tile(np.arange(4, dtype=np.float32) / 4, (2, 1))  # 0, .25, .5, .75
    s = luminance_stats(img, percentiles=(50,))
    assert_allclose([s["mean"], s["min"], s["max"], s["p50"]], [0.375, 0, 0.75, 0.375])
    assert_allclose(s["std"], np.std([0, 0.25, 0.5, 0.75]))
    m = img > 0.3
    assert_allclose(luminance_stats(img, mask=m)["mean"], 0.625)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8])
def test_flat_bands_give_their_count(n):
    assert tone_levels(bands(n)) == n


@pytest.mark.parametrize("n", [2, 4, 6])
def test_levels_survive_antialiasing_and_noise(n):
    rng = np.random.default_rng(n)
    img = bands(n, width=400)
    aa = cv2.GaussianBlur(img, (0, 0), 1.5)  # soft edges: a thin spread of in-between values
    noisy = np.clip(aa + rng.normal(0, 0.01, aa.shape), 0, 1).astype(np.float32)
    assert tone_levels(aa) == n
    assert tone_levels(noisy) == n
    levels, fractions = tone_modes(noisy)
    assert_allclose(levels, np.linspace(0.05, 0.95, n), atol=0.02)
    assert_allclose(fractions.sum(), 1.0)


def test_supersampled_disc_edges_add_no_levels():
    yy, xx = np.mgrid[:512, :512]
    d = np.hypot(xx - 256, yy - 256)
    hi = np.select([d < 80, d < 160, d < 240], [0.2, 0.5, 0.8], 0.95).astype(np.float32)
    aa = cv2.resize(hi, (128, 128), interpolation=cv2.INTER_AREA)  # 4x4 supersampled edges
    assert tone_levels(aa) == 4


def test_smooth_gradient_is_not_many_levels():
    ramp = np.tile(np.linspace(0, 1, 200, dtype=np.float32), (50, 1))
    assert tone_levels(ramp) <= 2


def test_levels_inside_mask_only():
    img = bands(4)
    mask = np.zeros(img.shape, bool)
    mask[:, :120] = True  # the two darkest bands
    assert tone_levels(img, mask=mask) == 2


def test_levels_of_colour_bands_counted_on_luma():
    grey = bands(3)
    rgb = np.stack([grey, grey * 0.5, grey * 0.2], -1)
    assert tone_levels(rgb) == 3


def test_local_contrast_checker_and_flat():
    checker = (np.indices((32, 32)).sum(0) % 2).astype(np.float32)
    assert_allclose(local_contrast(checker, window=4), 0.5, atol=0.01)
    assert local_contrast(np.full((16, 16), 0.3, np.float32)) < 1e-6


def test_local_contrast_ignores_the_background_outside_the_mask():
    img = np.ones((64, 64), np.float32)  # white background
    img[16:48, 16:48] = 0.2  # a flat grey object
    mask = img < 0.5
    assert local_contrast(img, mask=mask) < 1e-6
    assert local_contrast(img) > 0.05  # unmasked, the silhouette is contrast


def test_local_contrast_map_agrees_with_the_scalar_and_subsample():
    rng = np.random.default_rng(0)
    img = rng.random((60, 70)).astype(np.float32)
    mask = rng.random((60, 70)) > 0.3
    full = local_contrast(img, mask=mask, window=7)
    assert_allclose(full, local_contrast_map(img, mask=mask, window=7)[mask].mean(), rtol=1e-5)
    sub = local_contrast(img, mask=mask, window=7, max_samples=1000, rng=1)
    assert sub == local_contrast(img, mask=mask, window=7, max_samples=1000, rng=1)
    assert_allclose(sub, full, rtol=0.03)
