"""The fast in-memory PNG and the float to integer conversion it uses."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from tonekit.io import encode_png, png_bytes, to_uint


def _reference(image, bits):
    """to_uint's rule written out: rint(x * scale) in float64, clipped."""
    scale = 255.0 if bits == 8 else 65535.0
    out = np.clip(np.rint(np.asarray(image, dtype=np.float64) * scale), 0, scale)
    return out.astype(np.uint8 if bits == 8 else np.uint16)


def _near_ties(bits: int) -> np.ndarray:
    """Every float32 within 40 ulps of (k + 0.5) / scale: where float32 products land on ties."""
    scale = 255 if bits == 8 else 65535
    centres = ((np.arange(scale) + 0.5) / scale).astype(np.float32).view(np.int32)
    offsets = np.arange(-40, 41, dtype=np.int32)
    return (centres[:, None] + offsets[None, :]).reshape(-1).view(np.float32)


@pytest.mark.parametrize("bits", [8, 16])
def test_to_uint_float32_matches_the_float64_rule_at_ties(bits):
    x = _near_ties(bits)
    product = x * np.float32(255 if bits == 8 else 65535)
    assert (np.abs(product - np.rint(product)) == 0.5).sum() > 0  # the case is exercised
    assert np.array_equal(to_uint(x, bits), _reference(x, bits))


@pytest.mark.parametrize("bits", [8, 16])
def test_to_uint_float32_outside_the_unit_range(bits):
    rng = np.random.default_rng(3)
    x = np.concatenate(
        [rng.uniform(-0.5, 1.5, 10_000), [np.inf, -np.inf, 1e30, -1e30, 0.0, 1.0, -0.0]]
    ).astype(np.float32)
    assert np.array_equal(to_uint(x.reshape(-1, 1, 1), bits), _reference(x, bits).reshape(-1, 1, 1))
    assert np.array_equal(to_uint(x.astype(np.float64), bits), _reference(x, bits))


@pytest.mark.parametrize("channels", [1, 2, 3, 4])
@pytest.mark.parametrize("shape", [(1, 1), (7, 13), (64, 48)])
def test_encode_png_decodes_to_the_same_pixels(channels, shape):
    px = np.random.default_rng(1).integers(0, 256, (*shape, channels), dtype=np.uint8)
    img = Image.open(io.BytesIO(encode_png(px)))
    img.load()
    assert img.format == "PNG" and img.size == (shape[1], shape[0])
    assert img.mode == {1: "L", 2: "LA", 3: "RGB", 4: "RGBA"}[channels]
    got = np.asarray(img)
    assert np.array_equal(got.reshape(px.shape), px)


def test_png_bytes_is_pils_png_pixel_for_pixel_and_deterministic():
    rng = np.random.default_rng(2)
    image = rng.random((33, 21, 4), dtype=np.float32)
    ours = png_bytes(image)
    buf = io.BytesIO()
    Image.fromarray(to_uint(image, 8), "RGBA").save(buf, "PNG", compress_level=1)
    assert np.array_equal(
        np.asarray(Image.open(io.BytesIO(ours))), np.asarray(Image.open(io.BytesIO(buf.getvalue())))
    )
    assert png_bytes(image) == ours


@pytest.mark.parametrize(
    ("pixels", "level", "match"),
    [
        (np.zeros((2, 2, 4), np.float32), 1, r"pixels: expected .*uint8, got float32"),
        (np.zeros((2, 2, 5), np.uint8), 1, r"pixels: expected .*\(2, 2, 5\)"),
        (np.zeros((0, 2, 4), np.uint8), 1, r"pixels: expected at least one pixel"),
        (np.zeros((2, 2, 4), np.uint8), 10, r"level: expected an integer in \[0, 9\], got 10"),
    ],
)
def test_encode_png_refuses_bad_input(pixels, level, match):
    with pytest.raises(ValueError, match=match):
        encode_png(pixels, level=level)
