"""Tests for generators.noise: the noise fields, the looping frames and the `noise` texture."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from tonekit.generators import generate, get
from tonekit.generators._validate import ParameterError
from tonekit.generators.color import luminance
from tonekit.generators.noise import KINDS, TYPICAL_STD, noise, noise_field, noise_frames

LATTICE = [k for k in KINDS if k != "white"]
SEEDS = (21, 22, 23)


def _seam_ratio(f, axis):
    """Wrap-around neighbour difference over the median interior neighbour difference."""
    f = np.moveaxis(f, axis, 0)
    interior = np.abs(np.diff(f, axis=0)).mean(axis=tuple(range(1, f.ndim)))
    seam = np.abs(f[-1] - f[0]).mean()
    return seam / np.median(interior)


def _hf_fraction(f):
    """Share of spectral energy above a quarter of the Nyquist frequency."""
    spec = np.abs(np.fft.fft2(f - f.mean())) ** 2
    fy = np.abs(np.fft.fftfreq(f.shape[0]))[:, None]
    fx = np.abs(np.fft.fftfreq(f.shape[1]))[None, :]
    high = np.maximum(fx, fy) > 0.125
    return spec[high].sum() / spec.sum()


# --------------------------------------------------------------- noise_field
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("wrap", [True, False])
def test_field_shape_dtype_range(kind, wrap):
    for octaves, ridged in ((1, False), (3, False), (3, True)):
        f = noise_field(
            (40, 72), kind=kind, scale=5, octaves=octaves, ridged=ridged, wrap=wrap, rng=3
        )
        assert f.shape == (40, 72)
        assert f.dtype == np.float32
        assert np.all(np.isfinite(f))
        assert 0.0 <= f.min() and f.max() <= 1.0
        assert f.std() > 0.02, (kind, octaves, ridged)  # not flat


@pytest.mark.parametrize("kind", KINDS)
def test_field_tiny_shapes(kind):
    for shape in ((1, 1), (1, 9), (7, 1), (3, 200)):
        f = noise_field(shape, kind=kind, scale=3, octaves=2, rng=0)
        assert f.shape == shape and 0 <= f.min() and f.max() <= 1


@pytest.mark.parametrize("kind", KINDS)
def test_range_is_theoretical_not_per_image(kind):
    # Per-image min/max stretching would put 0 and 1 in every field.
    f = noise_field((64, 64), kind=kind, scale=4, rng=5)
    if kind != "white":
        assert f.min() > 0.0 and f.max() < 1.0
    # A crop of a bigger field keeps its values (nothing depends on the whole image).
    small = noise_field((64, 64), kind=kind, scale=4, rng=5, wrap=False)
    big = noise_field((64, 128), kind=kind, scale=8, rng=5, wrap=False)
    if kind == "white":
        assert_array_equal(small, big[:, :64])
    else:
        # same cells per pixel; with different extents only the statistics match
        assert abs(small.std() - big.std()) < 0.5 * TYPICAL_STD[kind]


@pytest.mark.parametrize("kind", KINDS)
def test_typical_std_table(kind):
    stds = [noise_field((192, 192), kind=kind, scale=8, rng=s).std() for s in range(3)]
    assert_allclose(np.mean(stds), TYPICAL_STD[kind], rtol=0.3)


@pytest.mark.parametrize("kind", KINDS)
def test_determinism(kind):
    kw = dict(kind=kind, scale=6, octaves=3)
    a = noise_field((32, 48), rng=11, **kw)
    b = noise_field((32, 48), rng=11, **kw)
    c = noise_field((32, 48), rng=12, **kw)
    g = noise_field((32, 48), rng=np.random.default_rng(11), **kw)
    assert a.tobytes() == b.tobytes() == g.tobytes()
    assert not np.array_equal(a, c)


def test_rng_none_is_random_and_generator_is_advanced():
    gen = np.random.default_rng(4)
    a = noise_field((16, 16), rng=gen)
    b = noise_field((16, 16), rng=gen)
    assert not np.array_equal(a, b)


@pytest.mark.parametrize("kind", LATTICE)
@pytest.mark.parametrize("octaves,lacunarity", [(1, 2.0), (3, 2.0), (3, 1.7)])
def test_wrap_tiles_in_x_and_y(kind, octaves, lacunarity):
    kw = dict(kind=kind, scale=4, octaves=octaves, lacunarity=lacunarity)
    for axis in (0, 1):
        # averaged over seeds: one field's seam can be unusually smooth by chance
        tiled = np.mean([_seam_ratio(noise_field((64, 128), rng=s, **kw), axis) for s in SEEDS])
        loose = np.mean(
            [_seam_ratio(noise_field((64, 128), rng=s, wrap=False, **kw), axis) for s in SEEDS]
        )
        assert tiled < 2.0, (axis, tiled)
        assert loose > 4.0, (axis, loose)


def test_wrap_integerises_scale():
    a = noise_field((32, 64), scale=2.6, octaves=2, rng=9)
    b = noise_field((32, 64), scale=3.0, octaves=2, rng=9)
    assert_array_equal(a, b)
    c = noise_field((32, 64), scale=2.6, octaves=2, rng=9, wrap=False)
    d = noise_field((32, 64), scale=3.0, octaves=2, rng=9, wrap=False)
    assert not np.array_equal(c, d)


@pytest.mark.parametrize("kind", LATTICE)
def test_octaves_add_high_frequency_energy(kind):
    one = noise_field((96, 96), kind=kind, scale=4, octaves=1, rng=2)
    many = noise_field((96, 96), kind=kind, scale=4, octaves=4, rng=2)
    assert _hf_fraction(many) > 2.0 * _hf_fraction(one)


def test_scale_sets_feature_size():
    coarse = noise_field((96, 96), scale=3, rng=1)
    fine = noise_field((96, 96), scale=12, rng=1)
    assert _hf_fraction(fine) > 2.0 * _hf_fraction(coarse)


def test_ridged_differs_and_folds():
    plain = noise_field((64, 64), octaves=3, rng=8)
    ridged = noise_field((64, 64), octaves=3, ridged=True, rng=8)
    assert not np.allclose(plain, ridged)
    # a single ridged octave is exactly (1 - |2f - 1|)^2 of the plain one
    one = noise_field((64, 64), rng=8)
    assert_allclose(
        noise_field((64, 64), ridged=True, rng=8), (1 - np.abs(2 * one - 1)) ** 2, atol=1e-6
    )


def test_worley_is_f1_distance():
    # F1 is 0 at feature points, so the darkest pixels come close to 0; it is
    # a distance field, so neighbouring pixels differ by at most ~1 pixel in cells.
    f = noise_field((128, 128), kind="worley", scale=4, rng=1)
    assert f.min() < 0.05
    cells_per_pixel = 4 / 128
    step = np.abs(np.diff(f, axis=1)).max()
    assert step <= 2 * cells_per_pixel / 1.097 * 1.01


# --------------------------------------------------------------- noise_frames
@pytest.mark.parametrize("kind", KINDS)
def test_frames_loop_seamlessly(kind):
    seq = noise_frames((32, 48), 12, kind=kind, scale=4, octaves=2, rng=6)
    assert seq.shape == (12, 32, 48) and seq.dtype == np.float32
    assert 0 <= seq.min() and seq.max() <= 1
    steps = np.abs(np.diff(seq, axis=0)).mean(axis=(1, 2))
    seam = np.abs(seq[-1] - seq[0]).mean()
    assert steps.min() > 1e-3  # it moves
    assert 0.5 * steps.mean() < seam < 1.5 * steps.mean()
    assert_array_equal(seq[0], noise_field((32, 48), kind=kind, scale=4, octaves=2, rng=6))


def test_frames_sample_one_continuous_loop():
    # Twice the frames = the same loop sampled twice as densely.
    a = noise_frames((24, 24), 5, kind="gradient", octaves=2, rng=3)
    b = noise_frames((24, 24), 10, kind="gradient", octaves=2, rng=3)
    assert_allclose(a, b[::2], atol=1e-6)


def test_frames_tile_too():
    seq = noise_frames((48, 96), 4, kind="simplex", scale=4, rng=2)
    for f in seq:
        assert _seam_ratio(f, 0) < 3.0 and _seam_ratio(f, 1) < 3.0


# --------------------------------------------------------------- texture
def test_registered():
    g = get("noise")
    assert g.category == "noise" and g.animated
    tex = generate("noise", (16, 32), rng=1)
    assert tex.shape == (16, 32, 4) and tex.dtype == np.float32


def _column_lum(tex):
    return luminance(tex[..., :3]).mean(axis=-2)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("detail", ["fade", "octaves", "none"])
def test_texture_mean_luminance_rises_along_x(kind, detail):
    tex = generate("noise", (48, 96), kind=kind, detail=detail, rng=4)
    assert tex.shape == (48, 96, 4) and 0 <= tex.min() and tex.max() <= 1
    assert_allclose(tex[..., 3], 1.0)
    lum = luminance(tex[..., :3])
    assert_allclose(lum[:, 0], 0.0, atol=1e-6)  # unlit column is the dark colour
    assert_allclose(lum[:, -1], 1.0, atol=1e-6)
    assert np.all(np.diff(_column_lum(tex)) > 0)  # column by column (softness > 0)


@pytest.mark.parametrize("kind", KINDS)
def test_hard_threshold_rises_within_a_pixel(kind):
    h = 64
    tex = generate("noise", (h, 128), kind=kind, softness=0.0, detail="none", rng=4)
    assert set(np.unique(tex[..., 0])) <= {0.0, 1.0}  # two-tone
    col = _column_lum(tex)
    assert col[0] == 0.0 and col[-1] == 1.0
    assert np.all(np.diff(col) > -1.0 / h - 1e-6)
    # binned: never falls, and rises over the range (the darkest sRGB tones are
    # under one pixel of luminance per column, so the first bins may be black)
    bins = col.reshape(16, -1).mean(axis=1)
    assert np.all(np.diff(bins) >= 0) and np.all(np.diff(bins[4:]) > 0)


@pytest.mark.parametrize("detail", ["fade", "none"])
def test_tone_match_one_matches_the_ramp(detail):
    tex = generate("noise", (48, 80), tone_match=1.0, detail=detail, rng=6)
    ramp = generate("noise", (48, 80), contrast=0.0, rng=6)
    assert_allclose(_column_lum(tex), _column_lum(ramp), atol=2e-5)
    coloured = generate(
        "noise", (48, 80), tone_match=1.0, dark="#102040", light="#ffe0a0", softness=0.5, rng=6
    )
    ramp = generate("noise", (48, 80), contrast=0.0, dark="#102040", light="#ffe0a0", rng=6)
    assert_allclose(_column_lum(coloured), _column_lum(ramp), atol=2e-5)


def test_tone_match_zero_keeps_the_natural_pattern():
    # 0 only corrects columns that would fall: still monotonic, closer to the
    # raw threshold pattern, further from the ramp's column means than 1.
    kw = dict(detail="none", softness=1.0, rng=2)
    t0 = generate("noise", (64, 128), tone_match=0.0, **kw)
    t1 = generate("noise", (64, 128), tone_match=1.0, **kw)
    ramp = _column_lum(generate("noise", (64, 128), contrast=0.0))
    assert np.all(np.diff(_column_lum(t0)) >= -1e-6)
    err0 = np.abs(_column_lum(t0) - ramp).mean()
    err1 = np.abs(_column_lum(t1) - ramp).mean()
    assert err1 < 1e-4 < err0
    # vertical streaks: tone_match=1 changes column-to-column contrast more
    assert np.abs(np.diff(t1[..., 0], axis=1)).mean() >= np.abs(np.diff(t0[..., 0], axis=1)).mean()


def test_grey_value_matched_when_colours_cross():
    # light darker than dark: luminance is not increasing in v, so v is matched
    tex = generate("noise", (32, 64), dark="#ffffff", light="#000000", tone_match=1.0, rng=1)
    v = 1.0 - tex[..., 0]
    assert_allclose(v.mean(axis=0), np.linspace(0, 1, 64), atol=2e-5)


def test_detail_fade():
    tex = generate("noise", (64, 128), detail="fade", rng=3)
    grey = tex[..., 0]
    ramp = np.linspace(0, 1, 128, dtype=np.float32)
    dev = np.abs(grey - ramp).mean(axis=1)  # noise amount per row
    assert_allclose(grey[-1], ramp, atol=1e-6)  # D = 0: plain tone ramp
    quarters = dev.reshape(4, -1).mean(axis=1)
    assert np.all(np.diff(quarters) < 0), quarters  # decreases as D falls
    assert quarters[0] > 0.1


def test_detail_octaves_removes_fine_detail():
    tex = generate("noise", (128, 128), detail="octaves", octaves=5, scale=4, softness=1.0, rng=2)
    grey = tex[..., 0]
    rough = np.abs(np.diff(grey, n=2, axis=1)).mean(axis=1)  # fine structure per row
    assert rough[:32].mean() > 2.0 * rough[-32:].mean()
    assert np.abs(grey[-1] - np.linspace(0, 1, 128)).mean() > 0.05  # still textured at D = 0


def test_detail_none_tiles_in_y_and_is_uniform_in_d():
    tex = generate("noise", (64, 96), detail="none", softness=1.0, scale=4, rng=5)
    grey = tex[..., 0]
    assert _seam_ratio(grey, 0) < 3.0
    dev = np.abs(grey - np.linspace(0, 1, 96)).mean(axis=1)
    assert dev[:32].mean() == pytest.approx(dev[32:].mean(), rel=0.5)


def test_texture_contrast_zero_is_ramp_and_colours_apply():
    tex = generate("noise", (8, 16), contrast=0.0, rng=1)
    assert_allclose(tex[..., 0], np.broadcast_to(np.linspace(0, 1, 16), (8, 16)), atol=1e-6)
    tex = generate("noise", (8, 16), dark="#ff0000", light="#0000ff", rng=1)
    assert_allclose(tex[:, 0, :3], np.broadcast_to([1, 0, 0], (8, 3)), atol=1e-6)
    assert_allclose(tex[:, -1, :3], np.broadcast_to([0, 0, 1], (8, 3)), atol=1e-6)


def test_texture_determinism():
    a = generate("noise", (16, 32), kind="simplex", rng=7)
    assert a.tobytes() == generate("noise", (16, 32), kind="simplex", rng=7).tobytes()
    assert not np.array_equal(a, generate("noise", (16, 32), kind="simplex", rng=8))


def test_texture_animated_loops():
    seq = generate("noise", (32, 64), frames=10, detail="none", softness=1.0, rng=2)
    assert seq.shape == (10, 32, 64, 4) and seq.dtype == np.float32
    steps = np.abs(np.diff(seq[..., 0], axis=0)).mean(axis=(1, 2))
    seam = np.abs(seq[-1, ..., 0] - seq[0, ..., 0]).mean()
    assert steps.min() > 1e-3
    assert 0.5 * steps.mean() < seam < 1.5 * steps.mean()
    direct = noise((32, 64), frames=10, detail="none", softness=1.0, rng=2)
    assert_array_equal(seq, direct)


# --------------------------------------------------------------- errors
@pytest.mark.parametrize(
    "kw,name",
    [
        (dict(kind="perlin"), "kind"),
        (dict(scale=0), "scale"),
        (dict(scale=-2.0), "scale"),
        (dict(scale="8"), "scale"),
        (dict(octaves=0), "octaves"),
        (dict(octaves=2.5), "octaves"),
        (dict(octaves=12, scale=64), "octaves"),
        (dict(lacunarity=1.0), "lacunarity"),
        (dict(gain=0.0), "gain"),
        (dict(gain=1.5), "gain"),
        (dict(ridged="yes"), "ridged"),
        (dict(wrap=1), "wrap"),
        (dict(rng=-1), "rng"),
        (dict(rng="seed"), "rng"),
    ],
)
def test_field_bad_params(kw, name):
    with pytest.raises(ParameterError, match=rf"^{name}\b"):
        noise_field((8, 8), **kw)
    with pytest.raises(ParameterError, match=rf"^{name}\b"):
        noise_frames((8, 8), 2, **kw)


def test_bad_shape_and_frames():
    with pytest.raises(ParameterError, match="^shape"):
        noise_field((8,))
    with pytest.raises(ParameterError, match="^shape"):
        noise_field((0, 8))
    with pytest.raises(ParameterError, match="^frames"):
        noise_frames((8, 8), 0)
    with pytest.raises(ParameterError, match="^frames"):
        noise((8, 8), frames=1.5)


@pytest.mark.parametrize(
    "kw,name",
    [
        (dict(contrast=2.0), "contrast"),
        (dict(softness=-0.1), "softness"),
        (dict(detail="blur"), "detail"),
        (dict(dark="nope"), "dark"),
        (dict(light=(2, 0, 0)), "light"),
        (dict(kind="cells"), "kind"),
        (dict(octaves=0), "octaves"),
        (dict(bogus=1), "bogus: unknown parameter 'bogus'"),
    ],
)
def test_texture_bad_params(kw, name):
    with pytest.raises(ParameterError, match=rf"^{name}"):
        generate("noise", (8, 8), **kw)
    if "bogus" not in kw:  # direct calls validate the same way
        with pytest.raises(ParameterError, match=rf"^{name}"):
            noise((8, 8), **kw)


@pytest.mark.parametrize("pixels", [1, 100, 4096, 1 << 20])
def test_simplex_blocks_do_not_change_a_value(monkeypatch, pixels):
    """Simplex is evaluated and combined in row blocks (for the CPU cache): every block
    size gives the bytes of the whole-array path, fields, frames, ridged and per-row
    octave weights alike."""
    from tonekit.generators import _noise_lattice, generate
    from tonekit.generators import noise as noise_module

    def whole(octs, t, weights, ridged):
        return noise_module._combine([o.layer(t) for o in octs], weights, ridged)

    def make():
        return (
            noise_field((203, 77), kind="simplex", scale=5.0, octaves=4, rng=1),
            noise_field((64, 90), kind="simplex", octaves=3, ridged=True, wrap=False, rng=2),
            noise_frames((40, 50), 3, kind="simplex", octaves=2, rng=3),
            generate("noise", (48, 96), rng=4, kind="simplex", detail="octaves"),
        )

    monkeypatch.setattr(_noise_lattice.SimplexBlocks, "PIXELS", pixels)
    blocked = make()
    monkeypatch.setattr(noise_module, "_field", whole)
    for a, b in zip(blocked, make(), strict=True):
        assert a.tobytes() == b.tobytes()


@pytest.mark.parametrize("block", [1, 7, 64, 10_000])
def test_tone_fit_blocks_do_not_change_a_value(monkeypatch, block):
    """The ideal-noise bisection runs in column blocks (for the CPU cache); every block
    size gives the same bytes, because each column's bisection is its own."""
    from tonekit.generators import _noise_tone, generate

    def make():
        return [
            generate("noise", (40, 150), rng=1),
            generate("noise", (24, 90), rng=2, detail="octaves", softness=0.0),
            generate("noise", (16, 70), rng=3, frames=2, dark=(0.9, 0.2, 0.1)),
        ]

    monkeypatch.setattr(_noise_tone, "_IDEAL_BLOCK", 10_000)
    whole = make()
    monkeypatch.setattr(_noise_tone, "_IDEAL_BLOCK", block)
    for a, b in zip(whole, make(), strict=True):
        assert a.tobytes() == b.tobytes()
