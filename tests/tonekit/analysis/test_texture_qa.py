"""Tone-texture QA: tone rises along x, detail falls along y, seams, alpha range."""

import numpy as np
from numpy.testing import assert_allclose

from tonekit.analysis import texture_profiles, texture_report


def textured_ramp(h=32, w=64, rng=0):
    """A tone ramp along x plus noise whose amplitude is the detail D (row 0 = full)."""
    rng = np.random.default_rng(rng)
    x = np.linspace(0, 1, w, dtype=np.float32)[None, :]
    d = np.linspace(1, 0, h, dtype=np.float32)[:, None]
    grey = np.clip(0.1 + 0.8 * x + 0.1 * d * (rng.random((h, w)) - 0.5), 0, 1)
    tex = np.repeat(grey[..., None], 4, -1).astype(np.float32)
    tex[..., 3] = 0.2 + 0.8 * d  # transparent where coarse
    return tex


def test_monotonic_ramp_versus_shuffled():
    tex = textured_ramp()
    good = texture_report(tex)
    assert good["tone_spearman"] > 0.99
    assert good["tone_monotonic_fraction"] > 0.9
    assert good["tone_end"] > good["tone_start"]
    shuffled = tex[:, np.random.default_rng(1).permutation(tex.shape[1])]
    bad = texture_report(shuffled)
    assert abs(bad["tone_spearman"]) < 0.4
    assert bad["tone_monotonic_fraction"] < 0.7


def test_detail_falls_down_the_rows_and_alpha_range():
    r = texture_report(textured_ramp())
    assert r["detail_top"] > 3 * r["detail_bottom"]
    assert r["detail_spearman"] > 0.8
    assert_allclose([r["alpha_min"], r["alpha_max"]], [0.2, 1.0], atol=1e-6)
    assert r["alpha_spearman_d"] > 0.99
    flat = texture_report(
        np.tile(np.linspace(0, 1, 64, dtype=np.float32)[None, :, None], (16, 1, 4))
    )
    assert flat["detail_top"] < 0.1 * r["detail_top"]  # a clean ramp: no detail, even at its ends
    assert_allclose([flat["tone_spearman"], flat["tone_monotonic_fraction"]], [1, 1])


def test_seams_tileable_versus_not():
    h, w = 32, 64
    yy, xx = np.mgrid[:h, :w]
    periodic = 0.5 + 0.25 * np.sin(2 * np.pi * 3 * xx / w) * np.cos(2 * np.pi * 2 * yy / h)
    tile = np.repeat(periodic[..., None], 4, -1).astype(np.float32)
    r = texture_report(tile)
    assert 0.5 < r["seam_x"] < 1.5 and 0.5 < r["seam_y"] < 1.5
    skew = 0.5 + 0.4 * (xx / w) * (yy / h)  # a smooth field that does not wrap
    r = texture_report(np.repeat(skew[..., None], 4, -1).astype(np.float32))
    assert r["seam_x"] > 5 and r["seam_y"] > 5


def test_detrended_seam_ignores_the_tone_ramp():
    rng = np.random.default_rng(3)
    period = rng.random((32, 16)).astype(np.float32) * 0.1
    pattern = np.tile(period, (1, 4))  # repeats along x: wraps seamlessly
    ramp = np.linspace(0, 0.8, 64, dtype=np.float32)[None, :]
    tex = np.repeat((pattern + ramp)[..., None], 4, -1)
    r = texture_report(tex)
    assert r["seam_x"] > 5  # the ramp's ends differ
    assert r["seam_x_detrended"] < 1.5  # the pattern itself tiles


def test_profiles_shapes_and_axes():
    p = texture_profiles(textured_ramp(h=20, w=40))
    assert p["tone"].shape == (40,) and p["detail"].shape == (20,)
    assert p["x"][0] == 0 and p["x"][-1] == 1 and p["D"][0] == 1 and p["D"][-1] == 0
