"""Structure tensor: stroke orientation (documented convention) and coherence."""

import cv2
import numpy as np
import pytest

from tonekit.analysis import orientation_field, stroke_orientation


def stripes(angle_deg, size=96, period=8.0):
    """Strokes running at ``angle_deg`` (counter-clockwise from +x, y up the image)."""
    a = np.radians(angle_deg)
    yy, xx = np.mgrid[:size, :size].astype(np.float64)
    y_up = -yy  # rows grow downwards, the convention's y upwards
    across = -np.sin(a) * xx + np.cos(a) * y_up  # distance across the strokes
    return (0.5 + 0.5 * np.sin(2 * np.pi * across / period)).astype(np.float32)


def angle_diff(a, b):
    d = abs(a - b) % 180
    return min(d, 180 - d)


@pytest.mark.parametrize("angle", [0, 20, 45, 90, 120, 160])
def test_stripes_give_their_angle_and_high_coherence(angle):
    r = stroke_orientation(stripes(angle))
    assert angle_diff(r["orientation"], angle) < 1.0
    assert r["coherence"] > 0.95
    assert r["local_coherence"] > 0.95


def test_convention_bottom_left_to_top_right_is_45():
    img = np.ones((64, 64), np.float32)
    for k in range(-64, 64, 8):  # anti-diagonal lines: row = -col + k (image rows down)
        rr = np.arange(64)
        cc = k + 63 - rr
        ok = (cc >= 0) & (cc < 64)
        img[rr[ok], cc[ok]] = 0
    assert angle_diff(stroke_orientation(img)["orientation"], 45) < 2


def test_isotropic_noise_has_low_coherence():
    rng = np.random.default_rng(0)
    noise = rng.random((128, 128)).astype(np.float32)
    r = stroke_orientation(noise)
    assert r["coherence"] < 0.1
    assert r["local_coherence"] < 0.4
    assert stroke_orientation(stripes(30))["local_coherence"] > 2 * r["local_coherence"]


def test_mask_selects_the_region_and_ignores_its_outline():
    img = stripes(0)
    img[:, 48:] = stripes(90)[:, 48:]  # left half horizontal strokes, right half vertical
    left = np.zeros(img.shape, bool)
    left[:, :48] = True
    right = ~left
    assert angle_diff(stroke_orientation(img, mask=left)["orientation"], 0) < 1
    assert angle_diff(stroke_orientation(img, mask=right)["orientation"], 90) < 1
    assert stroke_orientation(img)["coherence"] < 0.3  # both together: no single direction
    # A flat disc on white: its circular outline must not read as strokes.
    flat = np.ones((64, 64), np.float32)
    yy, xx = np.mgrid[:64, :64]
    disc = np.hypot(xx - 32, yy - 32) < 20
    flat[disc] = 0.3
    assert stroke_orientation(flat, mask=disc)["local_coherence"] == 0.0


def test_orientation_field_per_pixel():
    theta, coh, energy = orientation_field(stripes(60))
    inner = (slice(10, -10), slice(10, -10))
    assert np.median(np.abs(theta[inner] - 60)) < 1
    assert coh[inner].min() > 0.9 and energy[inner].min() > 0
    _, coh_flat, _ = orientation_field(cv2.GaussianBlur(np.zeros((16, 16), np.float32), (3, 3), 0))
    assert np.all(coh_flat == 0)
