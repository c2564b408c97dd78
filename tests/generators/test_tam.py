"""Tonal art maps: contract, nesting, tiling, tone, cross-hatching, art-map mips, detail rows."""

import cv2
import numpy as np
import pytest
from numpy.testing import assert_array_equal
from skimage.morphology import skeletonize
from tonekit.generators import ParameterError, get, make_art_maps, make_tam, tam_darkness, tam_names
from tonekit.generators._ink import DETAIL_MODES
from tonekit.generators.color import luminance
from tonekit.generators.hatching import hatching_tam
from tonekit.generators.stipple import stipple_tam

NAMES = ("hatching", "stipple")
SHAPE = (96, 128)
LEVELS = 5
MIP0 = 192  # art-map chains: 192, 96, 48, 24


def ink(tam):
    """Darkness 1 - luminance per texel (about the ink coverage for near-black ink)."""
    return 1.0 - luminance(tam)


@pytest.fixture(scope="module")
def tams():
    return {name: make_tam(name, SHAPE, levels=LEVELS, rng=0) for name in NAMES}


@pytest.fixture(scope="module")
def art_maps():
    """192 x 192 chains without detail effects, for the mip tests."""
    return {
        name: make_art_maps(name, (MIP0, MIP0), levels=LEVELS, rng=0, detail_mode="none")
        for name in NAMES
    }


def test_registry_knows_the_tam_generators():
    assert tam_names() == ["hatching", "stipple"]
    for name in NAMES:
        gen = get(name)
        assert gen.tam is not None and gen.tam.summary
        js = gen.to_json()["tam"]
        assert {p["name"] for p in js["params"]} == {p.name for p in gen.tam.params}
        assert "levels" not in {p.name for p in gen.tam.params}
        assert "wrap" not in {p.name for p in gen.tam.params}
    assert get("noise").tam is None and get("noise").to_json()["tam"] is None


@pytest.mark.parametrize("name", NAMES)
def test_contract_shape_dtype_range(name, tams):
    tam = tams[name]
    assert tam.shape == (LEVELS, *SHAPE, 4)
    assert tam.dtype == np.float32
    assert np.isfinite(tam).all() and tam.min() >= 0.0 and tam.max() <= 1.0
    # Level 0 is bare white paper (up to the float32 sRGB round trip).
    assert (tam[0] == tam[0, 0, 0]).all()
    np.testing.assert_allclose(tam[0], 1.0, atol=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_and_seed_dependent(name, tams):
    again = make_tam(name, SHAPE, levels=LEVELS, rng=np.random.default_rng(0))
    assert again.tobytes() == tams[name].tobytes()
    assert not np.array_equal(make_tam(name, SHAPE, levels=LEVELS, rng=1), tams[name])


def test_direct_functions_match_make_tam(tams):
    assert_array_equal(hatching_tam(SHAPE, levels=LEVELS, rng=0), tams["hatching"])
    assert_array_equal(stipple_tam(SHAPE, levels=LEVELS, rng=0), tams["stipple"])
    assert_array_equal(
        hatching_tam((32, 32), levels=3, width=2.0, detail=0.5, detail_mode="thin", rng=4),
        make_tam("hatching", (32, 32), levels=3, width=2.0, detail=0.5, detail_mode="thin", rng=4),
    )


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("mode", DETAIL_MODES)
def test_levels_are_nested_exactly(name, mode):
    # Every texel of level k + 1 is at least as dark as in level k, in every
    # channel and at every detail value; so every ink texel stays ink.
    for detail in (1.0, 0.4):
        tam = make_tam(name, (48, 64), levels=LEVELS, detail=detail, detail_mode=mode, rng=2)
        rgb = tam[..., :3]
        assert (rgb[1:] <= rgb[:-1]).all(), (mode, detail)
        inked = ink(tam) > 1e-6
        assert (inked[1:] | ~inked[:-1]).all()
        if mode != "flatten" or detail == 1.0:  # flattened levels are ink everywhere
            assert inked[-1].mean() > inked[1].mean()


def seam_ratio(a, axis):
    """Mean jump across the wrap seam over the mean jump between neighbours."""
    a = np.asarray(a, dtype=np.float64)
    inner = np.abs(np.diff(a, axis=axis)).mean()
    seam = np.abs(np.take(a, 0, axis=axis) - np.take(a, -1, axis=axis)).mean()
    return seam / inner


@pytest.mark.parametrize("name", NAMES)
def test_levels_tile_in_both_axes(name, tams):
    # Across the wrapped seam the marks run on, so the jump there is like any
    # jump between neighbours; cut the tile short and the seam stands out.
    tiled, cut = [], []
    for seed in (0, 1):
        tam = tams[name] if seed == 0 else make_tam(name, SHAPE, levels=LEVELS, rng=seed)
        for k in range(1, LEVELS):
            a = ink(tam[k])
            tiled += [seam_ratio(a, 1), seam_ratio(a, 0)]
            cut += [seam_ratio(a[:, :-7], 1), seam_ratio(a[:-5], 0)]
    assert 0.8 < np.mean(tiled) < 1.2
    assert np.mean(cut) > np.mean(tiled) + 0.2


@pytest.mark.parametrize("name", NAMES)
def test_tone_rises_evenly_from_paper_to_darkness(name, tams):
    d = tam_darkness(tams[name])
    darkness = get(name).tam.defaults()["darkness"]
    target = darkness * np.arange(LEVELS) / (LEVELS - 1)
    assert d[0] == 0.0
    assert (np.diff(d) > 0).all()
    np.testing.assert_allclose(d, target, atol=0.02)


@pytest.mark.parametrize("name", NAMES)
def test_darkness_parameter_sets_the_range(name):
    d = tam_darkness(make_tam(name, (64, 64), levels=3, darkness=0.4, rng=3))
    np.testing.assert_allclose(d, [0.0, 0.2, 0.4], atol=0.02)


def orientation_shares(img, angle):
    """Share of gradient energy across strokes at ``angle`` and across strokes at ``angle + 90``."""
    gy, gx = np.gradient(np.asarray(img, dtype=np.float64))
    # A stroke at theta (counter-clockwise on screen, rows down) has its gradient
    # at theta in (col, row) coordinates with the row axis flipped: (cos, sin)
    # rotated by 90 degrees, i.e. at -theta + 90.
    phi = np.degrees(np.arctan2(-gy, gx)) % 180.0
    energy = gx**2 + gy**2

    def share(a):
        d = np.abs((phi - (a + 90.0) + 90.0) % 180.0 - 90.0)
        return energy[d < 22.5].sum() / energy.sum()

    return share(angle), share(angle + 90.0)


def test_dark_levels_are_cross_hatched():
    # cross_threshold 0.5: levels of tone 1 - k / 4 below 0.5 (k = 3, 4) cross-hatch.
    tam = make_tam("hatching", (128, 128), levels=LEVELS, angle=30.0, rng=5)
    shares = np.array([orientation_shares(ink(tam[k]), 30.0) for k in range(1, LEVELS)])
    main, cross = shares[:, 0], shares[:, 1]
    assert all(m > 0.6 for m in main[:2]) and all(c < 0.1 for c in cross[:2])
    assert all(c > 0.15 and c > 0.5 * m for m, c in zip(main[2:], cross[2:], strict=True))
    none = make_tam("hatching", (128, 128), levels=LEVELS, angle=30.0, cross_threshold=0.0, rng=5)
    assert orientation_shares(ink(none[-1]), 30.0)[1] < 0.1
    plan = get("hatching").tam.build(
        (64, 64), levels=LEVELS, rng=np.random.default_rng(0), **get("hatching").tam.defaults()
    )
    crossed = {int(lv) for lv in plan.strokes["level"][plan.strokes["cross"]]}
    assert crossed == {3, 4}


def test_stipple_dots_are_round_blue_noise_of_the_given_radius():
    plan = get("stipple").tam.build(
        (128, 128), levels=LEVELS, rng=np.random.default_rng(1), **get("stipple").tam.defaults()
    )
    tam = make_tam("stipple", (128, 128), levels=LEVELS, rng=1)
    a = ink(tam[1]) > 0.5  # the lightest level: dots apart
    n, lab, stats, _ = cv2.connectedComponentsWithStats(a.astype(np.uint8), connectivity=4)
    areas = stats[1:, cv2.CC_STAT_AREA]
    assert abs(n - 1 - plan.counts[0, 1]) <= 0.05 * plan.counts[0, 1]  # one blob a dot
    r = np.sqrt(np.median(areas) / np.pi)
    assert 1.0 < r < 1.6  # dot_radius 1.25
    w = stats[1:, cv2.CC_STAT_WIDTH]
    hgt = stats[1:, cv2.CC_STAT_HEIGHT]
    assert np.median(np.abs(w - hgt)) == 0  # round, not elongated


def width_p90(cov, up=4):
    """Stroke width in texels: twice the distance transform on the skeleton, 90th percentile.

    Measured on the coverage upsampled ``up`` times (bilinear) and cut at 0.5,
    so the widths are not stuck to whole texels.
    """
    cov = np.asarray(cov, np.float32)
    big = cv2.resize(cov, None, fx=up, fy=up, interpolation=cv2.INTER_LINEAR)
    mask = big > 0.5
    skel = skeletonize(mask)
    if not skel.any():
        return 0.0
    dt = cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return 2.0 * float(np.percentile(dt[skel], 90)) / up


@pytest.mark.parametrize("name", NAMES)
def test_art_map_chain_shapes(name, art_maps):
    maps = art_maps[name]
    assert [m.shape for m in maps] == [(1, LEVELS, MIP0 >> m, MIP0 >> m, 4) for m in range(4)]
    assert all(m.dtype == np.float32 for m in maps)
    # Halving stops at 16 texels a side, or (hatching) at strokes under twice their width.
    assert len(make_art_maps("stipple", (64, 128), levels=2, rng=0)) == 3
    assert len(make_art_maps("hatching", (256, 256), levels=2, length=8.0, rng=0)) == 2


@pytest.mark.parametrize("name", NAMES)
def test_art_map_mips_keep_tone_and_mark_width(name, art_maps):
    maps = art_maps[name]
    base_tone = tam_darkness(maps[0][0])
    for mip in maps[1:]:
        assert np.abs(tam_darkness(mip[0]) - base_tone).max() < 0.05
        rgb = mip[0][..., :3]
        assert (rgb[1:] <= rgb[:-1]).all()  # every mip level is nested too
    # Measured on the lightest inked level, where marks rarely overlap.
    drawn = [width_p90(ink(m[0][1])) for m in maps]
    assert 1.0 < drawn[0] < 4.0, drawn  # marks 1-4 texels wide
    assert all(0.75 < w / drawn[0] < 1.35 for w in drawn), drawn
    # Filtering instead of drawing shrinks the marks toward nothing.
    base = ink(maps[0][0][1])
    filtered = cv2.resize(base, (MIP0 // 4, MIP0 // 4), interpolation=cv2.INTER_AREA)
    assert width_p90(filtered) < 0.7 * width_p90(base)


def test_stipple_mips_nest_dots_across_resolutions():
    plan = get("stipple").tam.build(
        (128, 128), levels=LEVELS, rng=np.random.default_rng(0), **get("stipple").tam.defaults()
    )
    c = plan.counts
    assert c.shape == (4, LEVELS) and (c[:, 0] == 0).all()
    assert (np.diff(c, axis=1) > 0).all()  # more dots, level by level
    assert (np.diff(c, axis=0) <= 0).all()  # a coarse mip's dots are all in the finer ones
    # Same radius in texels on a quarter of the area: about a quarter of the dots.
    assert np.all(np.abs(c[1, 1:] / c[0, 1:] - 0.25) < 0.06)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("mode", DETAIL_MODES)
def test_detail_rows_are_the_tam_at_their_detail(name, mode):
    maps = make_art_maps(name, (32, 32), levels=3, detail_rows=3, detail_mode=mode, rng=6)
    assert [m.shape[:2] for m in maps] == [(3, 3), (3, 3)]
    for v, d in enumerate((1.0, 0.5, 0.0)):
        direct = make_tam(name, (32, 32), levels=3, detail=d, detail_mode=mode, rng=6)
        assert maps[0][v].tobytes() == direct.tobytes(), (mode, v)


@pytest.mark.parametrize("name", NAMES)
def test_detail_modes_do_what_they_say(name):
    def at(mode, d):
        return make_tam(name, (64, 64), levels=LEVELS, detail=d, detail_mode=mode, rng=7)

    full = at("none", 1.0)
    top = full[-1]
    assert_array_equal(at("none", 0.0), full)
    # transparent: alpha times D, colour unchanged
    half = at("transparent", 0.5)
    assert_array_equal(half[..., :3], full[..., :3])
    np.testing.assert_allclose(half[..., 3], 0.5)
    assert at("transparent", 0.0)[..., 3].max() == 0.0
    # thin: thinner marks, only where the full marks have ink
    thin = ink(at("thin", 0.4)[-1])
    assert thin.mean() < 0.7 * ink(top).mean()
    assert thin[ink(top) < 1e-6].max() < 1e-6
    # fade: paper at D = 0, in between at D = 0.5
    assert ink(at("fade", 0.0)).max() < 1e-6
    assert 0.3 < tam_darkness(at("fade", 0.5))[-1] / tam_darkness(full)[-1] < 0.7
    # flatten: a flat tone of the same darkness at D = 0
    flat = at("flatten", 0.0)
    assert ink(flat[-1]).std() < 1e-3
    np.testing.assert_allclose(tam_darkness(flat), tam_darkness(full), atol=0.01)


def test_parameter_errors_name_the_parameter_and_value():
    with pytest.raises(ParameterError, match=r"levels: .*got 1"):
        make_tam("hatching", (32, 32), levels=1)
    with pytest.raises(ParameterError, match=r"detail: .*got 1\.5"):
        make_tam("stipple", (32, 32), detail=1.5)
    with pytest.raises(ParameterError, match=r"detail_rows: .*got 0"):
        make_art_maps("stipple", (32, 32), detail_rows=0)
    with pytest.raises(ParameterError, match="shape"):
        make_tam("hatching", (4, 32))
    with pytest.raises(ParameterError, match=r"width: .*got -1"):
        make_tam("hatching", (32, 32), width=-1)
    with pytest.raises(ParameterError, match=r"darkness: .*got 0\.95"):
        make_tam("stipple", (32, 32), darkness=0.95)
    with pytest.raises(ParameterError, match=r"unknown TAM parameter 'wrap'.*valid: "):
        make_tam("hatching", (32, 32), wrap=False)
    with pytest.raises(ParameterError, match="makes no TAM.*hatching, stipple"):
        make_tam("noise", (32, 32))
    with pytest.raises(ParameterError, match="did you mean 'hatching'"):
        make_tam("hatchin", (32, 32))
    with pytest.raises(ParameterError, match="levels: 16 detail row.*over the limit"):
        make_art_maps("hatching", (1024, 1024), levels=32, detail_rows=16)
    with pytest.raises(ParameterError, match=r"levels: expected a value in \[2, 32\], got 33"):
        make_tam("hatching", (32, 32), levels=33)
    with pytest.raises(ParameterError, match=r"detail_rows: expected a value in \[1, 16\], got 17"):
        make_art_maps("stipple", (32, 32), detail_rows=17)
    with pytest.raises(ParameterError, match="tam: expected an"):
        tam_darkness(np.zeros((4, 4, 3)))
