"""Frame sequences: covered fraction, flicker (with optical flow), hole coherence."""

import cv2
import numpy as np
from numpy.testing import assert_allclose

from tonekit.analysis import covered_fraction, flicker, hole_coherence, sequence_report


def test_covered_fraction_of_a_constructed_wipe():
    f, h, w = 5, 8, 20
    alpha = np.zeros((f, h, w), np.float32)
    for i in range(f):
        alpha[i, :, : 5 * i] = 1.0  # 0, 5, 10, 15, 20 covered columns
    assert_allclose(covered_fraction(alpha), [0, 0.25, 0.5, 0.75, 1.0])
    rgba = np.concatenate([np.ones((f, h, w, 3), np.float32), alpha[..., None]], -1)
    assert_allclose(covered_fraction(rgba), [0, 0.25, 0.5, 0.75, 1.0])
    mask = np.zeros((h, w), bool)
    mask[:, :10] = True
    assert_allclose(covered_fraction(alpha, mask=mask), [0, 0.5, 1, 1, 1])


def test_flicker_static_and_alternating():
    still = np.full((4, 8, 8), 0.3, np.float32)
    assert_allclose(flicker(still), 0.0)
    alt = np.zeros((4, 8, 8), np.float32)
    alt[1::2] = 0.5
    assert_allclose(flicker(alt), [0.5, 0.5, 0.5])


def test_flow_compensation_discounts_motion():
    rng = np.random.default_rng(0)
    base = cv2.GaussianBlur(rng.random((64, 96)).astype(np.float32), (0, 0), 3)
    base = (base - base.min()) / (base.max() - base.min())
    frames = np.stack([np.roll(base, 2 * i, axis=1) for i in range(4)])  # pans 2 px a frame
    inner = np.zeros((64, 96), bool)
    inner[8:-8, 12:-12] = True  # away from the wrapped border
    plain = flicker(frames, mask=inner).mean()
    compensated = flicker(frames, mask=inner, flow=True).mean()
    assert compensated < 0.3 * plain


def blobs_and_speckles(rng, size=64):
    blobs = np.ones((size, size), np.float32)
    for y, x in [(5, 5), (30, 40), (45, 10)]:
        blobs[y : y + 10, x : x + 10] = 0  # three 100 px holes
    frac = 1 - blobs.mean()
    speckles = (rng.random((size, size)) > frac).astype(np.float32)  # same hole share
    return blobs, speckles


def test_hole_coherence_orders_blobs_above_salt_and_pepper():
    blobs, speckles = blobs_and_speckles(np.random.default_rng(1))
    hb = hole_coherence(blobs)
    hs = hole_coherence(speckles)
    assert hb["holes"] == 3 and hb["mean_hole_area"] == 100
    assert hb["large_fraction"] == 1.0
    assert hs["large_fraction"] < 0.2
    assert hs["mean_hole_area"] < 5
    assert hb["boundary_fraction"] < 0.5 < hs["boundary_fraction"]
    assert_allclose(hb["hole_fraction"], hs["hole_fraction"], atol=0.02)
    assert np.isnan(hole_coherence(np.ones((8, 8), np.float32))["large_fraction"])


def test_sequence_report_of_a_dissolve():
    rng = np.random.default_rng(2)
    noise = cv2.GaussianBlur(rng.random((64, 64)).astype(np.float32), (0, 0), 4)
    noise = (noise - noise.min()) / (noise.max() - noise.min())
    levels = np.linspace(0, 1, 8)
    alpha = np.stack([(noise >= t).astype(np.float32) for t in levels])  # dissolving blobs
    r = sequence_report(alpha)
    assert r["frames"] == 8
    assert r["covered_max"] == 1.0 and r["covered_min"] < 0.01
    assert r["covered_range"] > 0.95
    assert r["hole_large_fraction"] > 0.9  # smooth noise dissolves in blobs
    assert r["hole_boundary_fraction"] < 0.3
    speckled = np.stack([(rng.random((64, 64)) >= t).astype(np.float32) for t in levels])
    s = sequence_report(speckled)
    assert s["covered_range"] > 0.95
    assert s["hole_boundary_fraction"] > 2 * r["hole_boundary_fraction"]  # speckles: all outline
    sparse = sequence_report(speckled[:3])  # under 30 % holes: no percolating cluster yet
    assert sparse["hole_large_fraction"] < 0.3
