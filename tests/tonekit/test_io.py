"""Round trips and bad inputs for tonekit.io."""

import os

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from tonekit import io
from tonekit.errors import ImageIOError


@pytest.fixture
def rgba():
    return np.random.default_rng(0).random((9, 13, 4)).astype(np.float32)


@pytest.mark.parametrize(
    ("ext", "depth", "tol"),
    [
        ("png", 8, 0.5 / 255 + 1e-6),
        ("png", 16, 0.5 / 65535 + 1e-6),
        ("tif", 8, 0.5 / 255 + 1e-6),
        ("tif", 16, 0.5 / 65535 + 1e-6),
        ("tif", "float", 2e-6),
        ("exr", "half", 2e-3),
        ("exr", "float", 2e-6),
        ("webp", 8, 0.5 / 255 + 1e-6),
    ],
)
def test_round_trip_every_format_and_depth(tmp_path, rgba, ext, depth, tol):
    path = tmp_path / f"img.{ext}"
    io.write_image(path, rgba, bit_depth=depth)
    back = io.read_image(path)
    assert back.dtype == np.float32 and back.shape == rgba.shape
    # Float formats store linear light: the sRGB round trip adds conversion error.
    assert_allclose(back, rgba, atol=tol if depth in (8, 16) else max(tol, 1e-4))


def test_eight_bit_quantisation_rounds_not_truncates(tmp_path):
    img = np.full((1, 1, 1), 0.999, np.float32)  # 254.745 -> 255, truncation would give 254
    io.write_image(tmp_path / "a.png", img)
    assert io.read_image(tmp_path / "a.png")[0, 0, 0] == 1.0


def test_out_of_range_values_are_clipped(tmp_path):
    img = np.array([[[-0.5], [1.5]]], np.float32)
    io.write_image(tmp_path / "a.png", img)
    assert_array_equal(io.read_image(tmp_path / "a.png")[..., 0], [[0.0, 1.0]])


def test_exr_stores_linear_and_native_read_returns_stored_values(tmp_path):
    srgb = np.full((2, 2, 3), 0.5, np.float32)
    io.write_image(tmp_path / "a.exr", srgb, bit_depth="float")
    stored = io.read_image(tmp_path / "a.exr", colorspace="native")
    assert_allclose(stored, ((0.5 + 0.055) / 1.055) ** 2.4, rtol=1e-5)
    assert_allclose(io.read_image(tmp_path / "a.exr", colorspace="srgb"), srgb, atol=1e-5)
    assert_allclose(io.read_image(tmp_path / "a.exr", colorspace="linear"), stored, atol=1e-6)


def test_alpha_is_straight_and_never_colour_converted(tmp_path):
    img = np.zeros((1, 2, 4), np.float32)
    img[..., :3] = 0.8
    img[..., 3] = [0.25, 0.0]
    for name in ("a.png", "a.exr"):
        io.write_image(tmp_path / name, img, bit_depth="float" if name.endswith("exr") else 8)
        back = io.read_image(tmp_path / name)
        assert_allclose(back[..., 3], [[0.25, 0.0]], atol=1 / 255)
        # straight alpha: colour survives even under zero alpha
        assert_allclose(back[0, 0, :3], 0.8, atol=1 / 255)


@pytest.mark.parametrize("ext", ["gif", "tif", "exr"])
def test_frame_sequences_round_trip(tmp_path, ext):
    seq = np.zeros((4, 6, 8, 4), np.float32)
    for i in range(4):
        seq[i, ..., :3] = i / 3
        seq[i, ..., 3] = 1.0
    seq[2, :3, :, 3] = 0.0  # a transparent region (GIF keeps 1-bit alpha)
    path = tmp_path / f"seq.{ext}"
    io.write_frames(path, seq, fps=10)
    back = io.read_frames(path)
    assert back.shape == seq.shape
    assert_allclose(back[..., 3], seq[..., 3], atol=1e-3)
    visible = seq[..., 3] > 0
    assert_allclose(back[..., :3][visible], seq[..., :3][visible], atol=2 / 255)


def test_mp4_sequence(tmp_path):
    seq = np.zeros((5, 16, 16, 3), np.float32)
    for i in range(5):
        seq[i] = i / 4
    io.write_frames(tmp_path / "a.mp4", seq, fps=5)
    back = io.read_frames(tmp_path / "a.mp4")
    assert back.shape == (5, 16, 16, 3)
    assert_allclose(back.mean(axis=(1, 2, 3)), seq.mean(axis=(1, 2, 3)), atol=0.03)


def test_named_channels_exr(tmp_path):
    rng = np.random.default_rng(1)
    chans = {
        "x": rng.random((4, 5)),
        "normal.X": -rng.random((4, 5)),
        "depth": rng.random((4, 5)) * 50,
    }
    io.write_channels(tmp_path / "aov.exr", chans)
    back = io.read_channels(tmp_path / "aov.exr")
    assert sorted(back) == sorted(chans)  # OpenEXR stores channels sorted by name
    for k in chans:
        assert_allclose(back[k], chans[k], rtol=1e-6)


def test_named_channels_need_same_shape_and_exr(tmp_path):
    with pytest.raises(ImageIOError, match="same shape"):
        io.write_channels(tmp_path / "a.exr", {"a": np.zeros((2, 2)), "b": np.zeros((3, 2))})
    with pytest.raises(ImageIOError, match=r"\.exr"):
        io.write_channels(tmp_path / "a.png", {"a": np.zeros((2, 2))})


# --- tone textures --------------------------------------------------------------------------


@pytest.mark.parametrize("channels", [1, 2, 3, 4])
def test_load_tone_texture_accepts_grey_grey_alpha_rgb_rgba(tmp_path, channels):
    img = np.random.default_rng(2).random((6, 10, channels)).astype(np.float32)
    io.write_image(tmp_path / "t.png", img, bit_depth=16)
    tex = io.load_tone_texture(tmp_path / "t.png")
    assert tex.shape == (6, 10, 4) and tex.dtype == np.float32
    if channels in (1, 2):
        assert_allclose(tex[..., 0], tex[..., 2])
        assert_allclose(tex[..., 0], img[..., 0], atol=1e-4)
    expected_alpha = img[..., -1] if channels in (2, 4) else np.ones((6, 10))
    assert_allclose(tex[..., 3], expected_alpha, atol=1e-4)


def test_one_row_file_is_a_1d_ramp(tmp_path):
    ramp = np.linspace(0, 1, 16, dtype=np.float32)[None, :, None]
    io.write_image(tmp_path / "ramp.png", ramp, bit_depth=16)
    tex = io.load_tone_texture(tmp_path / "ramp.png", rows=8)
    assert tex.shape == (8, 16, 4)
    assert_allclose(tex[:, :, 0], np.broadcast_to(ramp[0, :, 0], (8, 16)), atol=1e-4)


def test_detail_at_bottom_flips_rows(tmp_path):
    img = np.zeros((4, 3, 3), np.float32)
    img[-1] = 1.0  # full detail stored at the bottom row, as jot-lib does
    io.write_image(tmp_path / "t.png", img)
    assert_allclose(io.load_tone_texture(tmp_path / "t.png", detail_at="bottom")[0, :, :3], 1.0)
    assert_allclose(io.load_tone_texture(tmp_path / "t.png")[-1, :, :3], 1.0)
    with pytest.raises(ImageIOError, match="detail_at"):
        io.load_tone_texture(tmp_path / "t.png", detail_at="middle")


# --- bad inputs -----------------------------------------------------------------------------


def test_missing_file(tmp_path):
    with pytest.raises(ImageIOError, match="file not found"):
        io.read_image(tmp_path / "nope.png")


def test_unknown_extension(tmp_path):
    (tmp_path / "a.xyz").write_bytes(b"abc")
    with pytest.raises(ImageIOError, match=r"unsupported extension '\.xyz'"):
        io.read_image(tmp_path / "a.xyz")
    with pytest.raises(ImageIOError, match="unsupported extension"):
        io.write_image(tmp_path / "a.xyz", np.zeros((2, 2)))


def test_corrupt_and_empty_files(tmp_path):
    (tmp_path / "junk.png").write_bytes(b"definitely not a png")
    with pytest.raises(ImageIOError, match="cannot read"):
        io.read_image(tmp_path / "junk.png")
    (tmp_path / "empty.png").write_bytes(b"")
    with pytest.raises(ImageIOError, match="empty"):
        io.read_image(tmp_path / "empty.png")


def test_truncated_file(tmp_path):
    img = np.random.default_rng(3).random((64, 64, 3)).astype(np.float32)
    io.write_image(tmp_path / "full.png", img)
    data = (tmp_path / "full.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(ImageIOError, match="corrupt or truncated|cannot read"):
        io.read_image(tmp_path / "cut.png")


def test_pixel_limit(tmp_path):
    io.write_image(tmp_path / "a.png", np.zeros((20, 20)))
    with pytest.raises(ImageIOError, match="max_pixels=100"):
        io.read_image(tmp_path / "a.png", max_pixels=100)
    assert io.read_image(tmp_path / "a.png", max_pixels=400).shape == (20, 20, 1)


@pytest.mark.parametrize(
    ("image", "match"),
    [
        (np.zeros((0, 4, 3), np.float32), "shape"),
        (np.zeros((2, 2, 3), np.uint8), "integer dtype"),
        (np.full((2, 2, 3), np.nan, np.float32), "NaN"),
        (np.zeros((2, 2, 2, 2, 2), np.float32), "shape"),
    ],
)
def test_bad_arrays_are_refused(tmp_path, image, match):
    with pytest.raises(ImageIOError, match=match):
        io.write_image(tmp_path / "a.png", image)
    assert not os.listdir(tmp_path)


def test_bad_bit_depth_names_the_parameter(tmp_path):
    with pytest.raises(ImageIOError, match="bit_depth"):
        io.write_image(tmp_path / "a.webp", np.zeros((2, 2)), bit_depth=16)


def test_failed_write_leaves_nothing_and_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "a.png"
    io.write_image(target, np.zeros((2, 2)))
    before = target.read_bytes()
    import tonekit.io.images as images

    def boom(*a, **k):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(images, "_encode", boom)
    with pytest.raises(RuntimeError):
        io.write_image(target, np.ones((2, 2)))
    assert target.read_bytes() == before
    assert os.listdir(tmp_path) == ["a.png"]


def test_missing_output_folder(tmp_path):
    with pytest.raises(ImageIOError, match="output folder does not exist"):
        io.write_image(tmp_path / "no" / "a.png", np.zeros((2, 2)))


def test_writes_are_deterministic(tmp_path, rgba):
    for name in ("a.png", "b.png"):
        io.write_image(tmp_path / name, rgba)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_written_files_get_normal_permissions(tmp_path):
    mask = os.umask(0o022)
    try:
        io.write_image(tmp_path / "a.png", np.zeros((2, 2)))
    finally:
        os.umask(mask)
    assert (tmp_path / "a.png").stat().st_mode & 0o777 == 0o644
