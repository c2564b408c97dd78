"""Colour similarity: chroma SSIM, hue histograms, chroma strength, texture lookup by UV."""

import cv2
import numpy as np
import pytest
from numpy.testing import assert_allclose

from tonekit.analysis import (
    AnalysisError,
    chroma_ssim,
    hue_histogram_distance,
    mean_chroma,
    sample_texture,
)


@pytest.fixture(scope="module")
def texture():
    rng = np.random.default_rng(0)
    tex = cv2.GaussianBlur(rng.random((64, 64, 3)).astype(np.float32), (0, 0), 3)
    return np.clip((tex - 0.5) * 4 + 0.5, 0, 1)


def grey(img):
    return np.repeat(img.mean(-1, keepdims=True), 3, -1)


def test_chroma_ssim_same_shaded_grey_other(texture):
    shade = np.tile(np.linspace(0.3, 1, 64, dtype=np.float32)[None, :, None], (64, 1, 1))
    assert_allclose(chroma_ssim(texture, texture), 1.0, atol=1e-6)
    shaded = chroma_ssim(texture * shade, texture)  # tone shading keeps the colours
    no_colour = chroma_ssim(grey(texture), texture)  # blending off: grey render
    assert shaded > 0.7
    assert no_colour < 0.1
    assert chroma_ssim(texture[::-1], texture) < 0.2  # wrong colours in the wrong places


def test_chroma_ssim_checks_sizes_and_window(texture):
    with pytest.raises(AnalysisError, match="reference"):
        chroma_ssim(texture, texture[:32])
    with pytest.raises(AnalysisError, match="win_size"):
        chroma_ssim(texture, texture, win_size=4)


def test_hue_histogram_distance(texture):
    red = np.zeros((4, 4, 3), np.float32)
    red[..., 0] = 1
    blue = np.zeros((4, 4, 3), np.float32)
    blue[..., 2] = 1
    assert hue_histogram_distance(red, red) == 0.0
    assert hue_histogram_distance(red, blue) > 0.95
    assert hue_histogram_distance(grey(texture), texture) == 1.0  # no colour at all
    assert hue_histogram_distance(grey(red), grey(blue)) == 0.0
    assert hue_histogram_distance(texture * 0.7, texture) < 0.1
    assert hue_histogram_distance(texture[:16], texture) < 0.3  # sizes may differ


def test_mean_chroma_grey_is_zero_colour_is_not(texture):
    assert mean_chroma(grey(texture)) < 0.01
    assert mean_chroma(texture) > 10


def test_sample_texture_uv_convention():
    tex = np.zeros((4, 4, 3), np.float32)
    tex[0, :, 0] = 1  # top row red
    tex[-1, :, 2] = 1  # bottom row blue
    uv = np.array([[[0.5, 0.125], [0.5, 0.875]]], np.float32)  # bottom and top texel centres
    out = sample_texture(tex, uv)  # v = 0 at the bottom of the image (OBJ / GL)
    assert_allclose(out[0, 0], [0, 0, 1])
    assert_allclose(out[0, 1], [1, 0, 0])
    flipped = sample_texture(tex, uv, flip_v=False)
    assert_allclose(flipped[0, 0], [1, 0, 0])
    identity_uv = np.stack(np.meshgrid((np.arange(4) + 0.5) / 4, 1 - (np.arange(4) + 0.5) / 4), -1)
    assert_allclose(sample_texture(tex, identity_uv.astype(np.float32)), tex, atol=1e-6)
