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


# --- pixel limit from the header, truncation, quiet reads ----------------------------------


def _chunk(kind: bytes, data: bytes) -> bytes:
    import struct
    import zlib

    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def bomb_png(width: int, height: int) -> bytes:
    """A valid 1-bit grey PNG of width x height black pixels: a few dozen KB on disk."""
    import struct
    import zlib

    z = zlib.compressobj(9)
    row = b"\0" * (1 + (width + 7) // 8)
    body = b"".join(z.compress(row) for _ in range(height)) + z.flush()
    header = struct.pack(">IIBBBBB", width, height, 1, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", body)
        + _chunk(b"IEND", b"")
    )


def test_pixel_limit_is_checked_from_the_header(tmp_path):
    # 20000 x 20000 (over PIL's own bomb limit too) in under 50 KB: refused before decoding.
    path = tmp_path / "bomb.png"
    path.write_bytes(bomb_png(20000, 20000))
    assert path.stat().st_size < 60_000
    pattern = r"'.*bomb.png' is 20000x20000 \(381.5 Mpx\), over the pixel limit of 64.0 Mpx"
    for read in (io.read_image, io.read_frames, io.load_tone_texture, io.load_tone_sequence):
        with pytest.raises(ImageIOError, match=pattern):
            read(path)


def test_pixel_limit_counts_every_frame(tmp_path):
    frames = np.zeros((4, 10, 10, 3), np.float32)
    io.write_frames(tmp_path / "s.tif", frames)
    assert io.read_frames(tmp_path / "s.tif", max_pixels=400).shape == (4, 10, 10, 3)
    with pytest.raises(ImageIOError, match=r"is 4 frames of 10x10 .*max_pixels=399\)"):
        io.read_frames(tmp_path / "s.tif", max_pixels=399)


def _gif(tmp_path, frames=6):
    data = np.random.default_rng(0).random((frames, 16, 16, 4)).astype(np.float32)
    path = tmp_path / "full.gif"
    io.write_frames(path, data)
    return path.read_bytes()


def test_complete_gif_reads_every_frame(tmp_path):
    _gif(tmp_path)
    assert io.read_frames(tmp_path / "full.gif").shape[0] == 6


@pytest.mark.parametrize("keep", [0.25, 0.5, 0.8, 0.999])
def test_truncated_gif_is_an_error_not_fewer_frames(tmp_path, keep):
    data = _gif(tmp_path)
    cut = tmp_path / "cut.gif"
    cut.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(ImageIOError, match=r"^path: '.*cut.gif' is truncated or corrupt after"):
        io.read_frames(cut)
    with pytest.raises(ImageIOError, match="cut.gif"):
        io.load_tone_sequence(cut)


def test_truncated_png_prints_nothing_but_our_error(tmp_path, capfd):
    io.write_image(tmp_path / "full.png", np.random.default_rng(3).random((64, 64, 3)))
    data = (tmp_path / "full.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) - 40])
    capfd.readouterr()
    with pytest.raises(ImageIOError, match="cut.png' is corrupt or truncated"):
        io.read_image(tmp_path / "cut.png")
    # libpng writes "libpng error: ..." to the process's stderr unless reads are quiet.
    assert capfd.readouterr().err == ""


def test_quiet_stderr_restores_the_descriptor(capfd):
    from tonekit.io.images import quiet_stderr

    with quiet_stderr():
        os.write(2, b"hidden\n")
        with quiet_stderr():
            os.write(2, b"hidden too\n")
    os.write(2, b"shown\n")
    assert capfd.readouterr().err == "shown\n"


# --- JPEG ----------------------------------------------------------------------------------


def _smooth_rgb():
    y, x = np.mgrid[0:32, 0:48] / 48.0
    return np.stack([x, y, (x + y) / 2], axis=-1).astype(np.float32)


def test_jpeg_round_trip_and_quality(tmp_path):
    img = _smooth_rgb()
    assert ".jpg" in io.WRITE_FORMATS and ".jpeg" in io.WRITE_FORMATS
    io.write_image(tmp_path / "d.jpg", img)  # default quality 95
    io.write_image(tmp_path / "low.jpeg", img, quality=10)
    io.write_image(tmp_path / "q95.jpg", img, quality=95)
    assert (tmp_path / "d.jpg").read_bytes() == (tmp_path / "q95.jpg").read_bytes()
    back = io.read_image(tmp_path / "d.jpg")
    assert back.shape == img.shape
    err_hi = np.abs(back - img).mean()
    err_lo = np.abs(io.read_image(tmp_path / "low.jpeg") - img).mean()
    assert err_hi < 0.01 < err_lo
    assert (tmp_path / "low.jpeg").stat().st_size < (tmp_path / "d.jpg").stat().st_size


def test_jpeg_drops_opaque_alpha_and_refuses_transparency(tmp_path):
    rgba = np.concatenate([_smooth_rgb(), np.ones((32, 48, 1), np.float32)], axis=-1)
    io.write_image(tmp_path / "o.jpg", rgba)
    assert io.read_image(tmp_path / "o.jpg").shape == (32, 48, 3)
    io.write_image(tmp_path / "g.jpg", np.stack([rgba[..., 0], rgba[..., 3]], -1))
    assert io.read_image(tmp_path / "g.jpg").shape == (32, 48, 1)
    rgba[3, 4, 3] = 0.5
    with pytest.raises(ImageIOError, match=r"^image: JPEG has no alpha .*minimum alpha 0\.5"):
        io.write_image(tmp_path / "t.jpg", rgba)
    assert sorted(os.listdir(tmp_path)) == ["g.jpg", "o.jpg"]


@pytest.mark.parametrize(
    ("name", "quality", "match"),
    [
        ("a.jpg", 0, r"quality: expected an integer in \[1, 100\], got 0"),
        ("a.jpg", 101, r"got 101"),
        ("a.jpg", 90.5, r"got 90.5"),
        ("a.jpg", True, r"got True"),
        ("a.png", 90, r"quality: applies to .jpg/.jpeg files only"),
    ],
)
def test_jpeg_quality_is_checked(tmp_path, name, quality, match):
    with pytest.raises(ImageIOError, match=match):
        io.write_image(tmp_path / name, _smooth_rgb(), quality=quality)


# --- same input, same bytes ----------------------------------------------------------------


def test_exr_tiff_jpeg_bytes_do_not_depend_on_the_time(tmp_path, rgba):
    # OpenImageIO stamps EXR and TIFF with the current DateTime unless told otherwise:
    # two writes more than a second apart must still be identical.
    import time

    def write_all(folder):
        folder.mkdir()
        io.write_image(folder / "a.exr", rgba)
        io.write_image(folder / "a.tif", rgba)
        io.write_image(folder / "a.jpg", rgba[..., :3])
        io.write_frames(folder / "s.exr", np.stack([rgba, rgba[::-1]]))
        io.write_frames(folder / "s.tif", np.stack([rgba, rgba[::-1]]))
        io.write_channels(folder / "c.exr", {"x": rgba[..., 0]})

    write_all(tmp_path / "one")
    time.sleep(1.1)
    write_all(tmp_path / "two")
    for name in ("a.exr", "a.tif", "a.jpg", "s.exr", "s.tif", "c.exr"):
        first = (tmp_path / "one" / name).read_bytes()
        assert first == (tmp_path / "two" / name).read_bytes(), name


# --- temporaries: naming, signals, stale ones ----------------------------------------------


def test_temp_names_are_ours_and_keep_the_extension(tmp_path):
    from tonekit.io._atomic import is_temp_name

    seen = []
    with io.atomic_path(tmp_path / "cow.exr") as tmp:
        seen.append(tmp.name)
        tmp.write_bytes(b"x")
    assert is_temp_name(seen[0]) and seen[0].startswith(".cow.tonekit-")
    assert seen[0].endswith(".tmp.exr") and f"-{os.getpid()}-" in seen[0]
    assert os.listdir(tmp_path) == ["cow.exr"]


def _dead_pid() -> int:
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_stale_temps_of_our_naming_are_removed_on_the_next_write(tmp_path):
    dead = _dead_pid()
    old = 1_000_000_000  # 2001: long past STALE_AFTER_S
    files = {
        f".a.tonekit-{dead}-abc12345.tmp.png": old,  # dead writer, old: stale
        f".b.tonekit-{dead}-abc12345.tmp.exr": None,  # dead writer, but just modified
        f".c.tonekit-{os.getppid()}-abc12345.tmp.png": old,  # a live process's temp
        ".d.png.tmp": old,  # someone else's naming
        "e.tonekit-1-x.tmp.png": old,  # not hidden: not ours
    }
    for name, mtime in files.items():
        (tmp_path / name).write_bytes(b"partial")
        if mtime is not None:
            os.utime(tmp_path / name, (mtime, mtime))
    io.write_image(tmp_path / "out.png", np.zeros((2, 2)))
    left = set(os.listdir(tmp_path))
    assert left == (set(files) - {f".a.tonekit-{dead}-abc12345.tmp.png"}) | {"out.png"}


CHILD = r"""
import sys, time
import numpy as np
from tonekit import io
from tonekit.outputs import Outputs, install_signal_cleanup

install_signal_cleanup()
folder = sys.argv[1]
outs = Outputs()
png = outs.add(folder + "/out.png", option="-o")
aov = outs.add(folder + "/out.exr", option="--aov", formats=(".exr",))
with outs.commit():
    io.write_image(outs.stage(png), np.zeros((4, 4, 3), np.float32))
    outs.stage(aov)
    with io.atomic_path(folder + "/other.tif") as tmp:
        tmp.write_bytes(b"half of a tiff")
        print("writing", flush=True)
        time.sleep(60)
"""


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGHUP"])
def test_signal_mid_write_removes_our_temps_and_exits_128_plus_signum(tmp_path, signame):
    import signal
    import subprocess
    import sys

    sig = getattr(signal, signame)
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline() == "writing\n", proc.stderr.read()
        hidden = [n for n in os.listdir(tmp_path) if n.startswith(".")]
        assert len(hidden) == 3  # staged png and exr, the tif's temp
        proc.send_signal(sig)
        assert proc.wait(timeout=20) == 128 + sig
    finally:
        proc.kill()
    assert os.listdir(tmp_path) == []


RACE_CHILD = """
import os, signal, sys, tempfile
from pathlib import Path
from tonekit.io import _atomic
from tonekit.outputs import install_signal_cleanup

install_signal_cleanup()
real = {"mkstemp": tempfile.mkstemp, "mkdtemp": tempfile.mkdtemp}

def at_once(name):
    def created(*args, **kwargs):
        out = real[name](*args, **kwargs)
        os.kill(os.getpid(), signal.SIGTERM)  # handled at the next bytecode, before registering
        return out
    return created

tempfile.mkstemp, tempfile.mkdtemp = at_once("mkstemp"), at_once("mkdtemp")
target = Path(sys.argv[1]) / sys.argv[2]
(_atomic.make_temp_dir if sys.argv[2] == "e3" else _atomic.make_temp)(target)
print("not reached", flush=True)
"""


@pytest.mark.parametrize("name", ["e3", "out.png"])
def test_a_signal_the_moment_a_temp_is_created_still_removes_it(tmp_path, name):
    """SIGTERM between creating a temporary file or folder and registering it (the CLI export
    trial sends it the moment the folder appears): creation and registration are one step
    that signals wait for, so the cleanup knows the temp and removes it."""
    import signal
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-c", RACE_CHILD, str(tmp_path), name],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr
    assert "not reached" not in proc.stdout
    assert os.listdir(tmp_path) == []


def test_error_message_with_raw_file_bytes_is_still_an_image_error(tmp_path):
    # Found by the fuzz test: OpenImageIO quotes the file's bytes in its message, and its
    # Python binding raised UnicodeDecodeError on one that is not UTF-8.
    io.write_image(tmp_path / "ok.exr", np.zeros((2, 2, 3), np.float32))
    data = (tmp_path / "ok.exr").read_bytes().replace(b"chlist\x00", b"\x80hlist\x00", 1)
    (tmp_path / "bad.exr").write_bytes(data)
    with pytest.raises(ImageIOError, match=r"cannot read '.*bad\.exr'"):
        io.read_image(tmp_path / "bad.exr")
    with pytest.raises(ImageIOError, match="bad.exr"):
        io.read_channels(tmp_path / "bad.exr")
