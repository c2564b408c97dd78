"""TAMs and art maps on disk: round trips, level order, markers, and refusals."""

import numpy as np
import OpenImageIO as oiio
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from tonekit import generators, io
from tonekit.errors import ImageIOError


@pytest.fixture(scope="module")
def tam():
    return generators.make_tam("hatching", (32, 48), levels=5, rng=3)


def _ramp_levels(n=4, shape=(8, 12)):
    """Levels that differ everywhere (level k is k/(n-1) grey), so an order mix-up shows."""
    grey = np.linspace(0.0, 1.0, n, dtype=np.float32)[::-1]
    out = np.ones((n, *shape, 4), np.float32)
    out[..., :3] = grey[:, None, None, None]
    out[..., 1, 1, 3] = 0.5  # one half-transparent texel: alpha is kept straight
    return out


@pytest.mark.parametrize(
    "ext, depth, tol",
    [
        (".tif", 8, 0.5 / 255 + 1e-6),
        (".tiff", 16, 0.5 / 65535 + 1e-6),
        (".tif", None, 0.5 / 65535 + 1e-6),
        (".exr", "half", 2e-3),
        (".exr", "float", 1e-6),
    ],
)
def test_round_trip(tmp_path, tam, ext, depth, tol):
    path = tmp_path / f"tam{ext}"
    io.write_tam(path, tam, bit_depth=depth)
    back = io.load_tam(path)
    assert back.shape == tam.shape and back.dtype == np.float32
    assert_allclose(back, tam, atol=tol, rtol=0)


def test_float_exr_keeps_the_darkness_of_every_level(tmp_path, tam):
    path = tmp_path / "tam.exr"
    io.write_tam(path, tam, bit_depth="float")
    assert_allclose(
        generators.tam_darkness(io.load_tam(path)), generators.tam_darkness(tam), atol=1e-6
    )


def test_levels_keep_their_order_and_alpha(tmp_path):
    levels = _ramp_levels()
    io.write_tam(tmp_path / "t.tif", levels, bit_depth=8)
    back = io.load_tam(tmp_path / "t.tif")
    assert_allclose(back[:, 0, 0, 0], levels[:, 0, 0, 0], atol=0.5 / 255 + 1e-6)
    assert (np.diff(back[:, 0, 0, 0]) < 0).all()  # lightest first
    assert_allclose(back[:, 1, 1, 3], 0.5, atol=0.5 / 255 + 1e-6)


def test_one_subimage_a_level_with_the_marker(tmp_path, tam):
    for ext in (".tif", ".exr"):
        path = tmp_path / f"tam{ext}"
        io.write_tam(path, tam)
        inp = oiio.ImageInput.open(str(path))
        try:
            descriptions = []
            i = 0
            while inp.seek_subimage(i, 0):
                descriptions.append(inp.spec().get_string_attribute("ImageDescription"))
                i += 1
            if ext == ".exr":
                inp.seek_subimage(2, 0)
                assert inp.spec().get_string_attribute("tonekit:tam") == "levels"
                assert inp.spec().get_int_attribute("tonekit:levels") == 5
                assert inp.spec().get_int_attribute("tonekit:level") == 2
        finally:
            inp.close()
        assert descriptions == [f"tonekit:tam level={k} levels=5" for k in range(5)]
        # Other tools see a plain multi-subimage file: read_frames gives the levels.
        assert io.read_frames(path).shape == (5, 32, 48, 4)


def test_same_tam_same_bytes(tmp_path, tam):
    for ext in (".tif", ".exr"):
        io.write_tam(tmp_path / f"a{ext}", tam)
        io.write_tam(tmp_path / f"b{ext}", tam)
        assert (tmp_path / f"a{ext}").read_bytes() == (tmp_path / f"b{ext}").read_bytes()


def test_unmarked_multi_frame_file_loads_as_levels_in_file_order(tmp_path):
    levels = _ramp_levels(3)
    io.write_frames(tmp_path / "anim.tif", levels[..., :3], bit_depth=8)  # RGB, no marker
    back = io.load_tam(tmp_path / "anim.tif")
    assert back.shape == (3, 8, 12, 4)
    assert_array_equal(back[..., 3], 1.0)  # missing alpha becomes opaque
    assert_allclose(back[..., :3], levels[..., :3], atol=0.5 / 255 + 1e-6)


def test_single_image_is_refused(tmp_path):
    io.write_image(tmp_path / "one.tif", np.ones((8, 8, 4), np.float32))
    with pytest.raises(ImageIOError, match="a TAM needs at least 2 levels"):
        io.load_tam(tmp_path / "one.tif")


def test_detail_at_bottom_flips_every_level_back(tmp_path, tam):
    io.write_tam(tmp_path / "t.exr", tam[:, ::-1], bit_depth="float")
    assert_allclose(io.load_tam(tmp_path / "t.exr", detail_at="bottom"), tam, atol=1e-6)
    with pytest.raises(ImageIOError, match="detail_at: expected 'top' or 'bottom'"):
        io.load_tam(tmp_path / "t.exr", detail_at="left")


@pytest.mark.parametrize(
    "array, match",
    [
        (np.ones((1, 8, 8, 4), np.float32), "tam: a TAM needs at least 2 levels, got 1"),
        (np.ones((8, 8, 4), np.float32), r"tam: expected an \(L, H, W, 4\) float array"),
        (np.ones((3, 8, 8, 3), np.float32), r"tam: expected an \(L, H, W, 4\)"),
        (np.ones((3, 8, 8, 4), np.uint8), "tam: expected float data"),
        (np.full((3, 8, 8, 4), np.nan, np.float32), "tam: contains NaN"),
    ],
)
def test_bad_arrays_are_refused(tmp_path, array, match):
    with pytest.raises(ImageIOError, match=match):
        io.write_tam(tmp_path / "t.tif", array)
    assert not list(tmp_path.iterdir())


def test_extensions_and_depths_are_checked(tmp_path, tam):
    with pytest.raises(ImageIOError, match=r"path: a TAM is written as \.tif, \.tiff, \.exr"):
        io.write_tam(tmp_path / "t.png", tam)
    with pytest.raises(ImageIOError, match="path: a TAM is written as"):
        io.load_tam(tmp_path / "t.png")
    with pytest.raises(ImageIOError, match="bit_depth: .exr files take half, float, got 8"):
        io.write_tam(tmp_path / "t.exr", tam, bit_depth=8)
    assert not list(tmp_path.iterdir())


def test_marker_that_disagrees_with_the_file_is_refused(tmp_path):
    # Two levels written, each claiming to be one of three.
    levels = _ramp_levels(2)
    out = oiio.ImageOutput.create(str(tmp_path / "bad.exr"))
    specs = []
    for k in range(2):
        spec = oiio.ImageSpec(12, 8, 4, "float")
        spec.attribute("ImageDescription", f"tonekit:tam level={k} levels=3")
        specs.append(spec)
    out.open(str(tmp_path / "bad.exr"), specs)
    for k in range(2):
        if k:
            out.open(str(tmp_path / "bad.exr"), specs[k], "AppendSubimage")
        out.write_image(levels[k])
    out.close()
    with pytest.raises(ImageIOError, match="declares 3 levels but holds 2 subimages"):
        io.load_tam(tmp_path / "bad.exr")


def test_pixel_limit_counts_every_level(tmp_path, tam):
    io.write_tam(tmp_path / "t.tif", tam)
    with pytest.raises(ImageIOError, match="over the pixel limit"):
        io.load_tam(tmp_path / "t.tif", max_pixels=32 * 48 * 4)  # 4 of the 5 levels fit


# --- art maps ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def maps():
    return generators.make_art_maps("stipple", (64, 32), levels=3, detail_rows=2, rng=1)


@pytest.mark.parametrize(
    "ext, depth, tol", [(".tif", 8, 0.5 / 255 + 1e-6), (".exr", "float", 1e-6)]
)
def test_art_maps_round_trip(tmp_path, maps, ext, depth, tol):
    assert len(maps) >= 2  # a real chain, with mips of different sizes
    io.write_art_maps(tmp_path / f"m{ext}", maps, bit_depth=depth)
    back = io.load_art_maps(tmp_path / f"m{ext}")
    assert [b.shape for b in back] == [m.shape for m in maps]
    for b, m in zip(back, maps, strict=True):
        assert_allclose(b, m, atol=tol, rtol=0)


def test_art_maps_and_tams_are_not_mixed_up(tmp_path, maps, tam):
    io.write_art_maps(tmp_path / "m.exr", maps)
    with pytest.raises(ImageIOError, match="holds art maps, not a TAM; read it with load_art_maps"):
        io.load_tam(tmp_path / "m.exr")
    io.write_tam(tmp_path / "t.exr", tam)
    with pytest.raises(ImageIOError, match="has no tonekit:art-maps marker"):
        io.load_art_maps(tmp_path / "t.exr")


def test_art_maps_shapes_are_checked(tmp_path, maps):
    with pytest.raises(ImageIOError, match=r"maps\[1\]: mip 1 of a 32x64 chain .* must have shape"):
        io.write_art_maps(tmp_path / "m.tif", [maps[0], maps[0]])
    with pytest.raises(ImageIOError, match="maps: expected a non-empty list"):
        io.write_art_maps(tmp_path / "m.tif", maps[0])
    with pytest.raises(ImageIOError, match="at least 1 detail row and 2 levels"):
        io.write_art_maps(tmp_path / "m.tif", [maps[0][:, :1]])
    assert not list(tmp_path.iterdir())


def test_marked_levels_are_placed_by_their_level_not_file_order(tmp_path):
    levels = _ramp_levels(3)
    path = tmp_path / "shuffled.exr"
    order = [2, 0, 1]
    out = oiio.ImageOutput.create(str(path))
    specs = []
    for k in order:
        spec = oiio.ImageSpec(12, 8, 4, "float")
        spec.attribute("ImageDescription", f"tonekit:tam level={k} levels=3")
        specs.append(spec)
    out.open(str(path), specs)
    for i, k in enumerate(order):
        if i:
            out.open(str(path), specs[i], "AppendSubimage")
        out.write_image(levels[k])
    out.close()
    back = io.load_tam(path)
    assert (np.diff(back[:, 0, 0, 0]) < 0).all()  # lightest first again
    assert_allclose(back[..., 3], levels[..., 3], atol=1e-6)
