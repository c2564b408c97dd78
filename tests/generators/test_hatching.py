"""Hatching tonal art map: contract, nesting, cross-hatching, tone, detail axis, tiling."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from tonekit.generators import generate, get
from tonekit.generators._strokes import segments_log_transmission
from tonekit.generators._validate import ParameterError
from tonekit.generators.color import luminance, srgb_to_linear
from tonekit.generators.hatching import DETAIL_MODES, hatching, hatching_levels, hatching_strokes

SHAPE = (64, 256)  # 4 levels -> 64 x 64 strips
LEVELS = 4


def coverage(tex, ink=(0.06, 0.06, 0.08), paper=(1.0, 1.0, 1.0)):
    """Ink coverage recovered from the colour (mixing is linear in linear light)."""
    li = float(luminance(np.array(ink, dtype=np.float32)))
    lp = float(luminance(np.array(paper, dtype=np.float32)))
    return (lp - luminance(tex)) / (lp - li)


def orientation_shares(img):
    """Share of gradient energy whose direction is within 22.5 deg of 45 and of 135 deg.

    Gradient angles are in (col, row) coordinates, so a stroke drawn at 45 deg
    (up-right on screen) has its gradient at 45 deg and one at 135 deg at 135.
    """
    gy, gx = np.gradient(np.asarray(img, dtype=np.float64))
    phi = np.degrees(np.arctan2(gy, gx)) % 180.0
    energy = gx**2 + gy**2

    def share(a):
        d = np.abs((phi - a + 90.0) % 180.0 - 90.0)
        return energy[d < 22.5].sum() / energy.sum()

    return share(45.0), share(135.0)


def seam_ratio(a, axis):
    """Mean jump across the wrap seam over the mean jump between neighbours."""
    a = np.asarray(a, dtype=np.float64)
    inner = np.abs(np.diff(a, axis=axis)).mean()
    seam = np.abs(np.take(a, 0, axis=axis) - np.take(a, -1, axis=axis)).mean()
    return seam / inner


@pytest.mark.parametrize("mode", DETAIL_MODES)
def test_contract_shape_dtype_range(mode):
    tex = hatching((32, 128), levels=4, detail_mode=mode, rng=0)
    assert tex.shape == (32, 128, 4)
    assert tex.dtype == np.float32
    assert np.isfinite(tex).all()
    assert tex.min() >= 0.0 and tex.max() <= 1.0


def test_deterministic_and_seed_dependent():
    a = hatching(SHAPE, levels=LEVELS, rng=7)
    b = hatching(SHAPE, levels=LEVELS, rng=7)
    c = hatching(SHAPE, levels=LEVELS, rng=8)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, c)


def test_registry_matches_direct_call():
    g = get("hatching")
    assert g.category == "hatching" and g.figure == "17"
    direct = hatching((32, 128), levels=4, width=2.0, rng=3)
    assert_array_equal(generate("hatching", (32, 128), rng=3, levels=4, width=2.0), direct)


def test_levels_are_nested_pixelwise():
    tam = hatching_levels(SHAPE, levels=LEVELS, rng=1)
    assert tam.shape == (LEVELS, SHAPE[0], SHAPE[1] // LEVELS)
    # A darker level holds every stroke of the lighter one: coverage never drops.
    assert (tam[:-1] >= tam[1:]).all()
    ink = tam > 0.05
    assert (ink[1:] <= ink[:-1]).all()
    # ...and adds strokes: each level is strictly darker; the last is paper.
    means = tam.mean(axis=(1, 2))
    assert (np.diff(means) < -0.1).all()
    assert tam[-1].max() == 0.0


def test_level_coverage_hits_targets():
    darkness = 0.8
    tam = hatching_levels(SHAPE, levels=LEVELS, darkness=darkness, rng=2)
    target = darkness * (1 - np.arange(LEVELS) / (LEVELS - 1))
    assert_allclose(tam.mean(axis=(1, 2)), target, atol=0.02)


def test_texture_strips_show_the_nested_levels():
    # With no detail effect, strip k of the texture is level k, same place.
    tex = hatching(SHAPE, levels=LEVELS, detail_mode="none", rng=4)
    cov = coverage(tex)
    pw = SHAPE[1] // LEVELS
    strips = [cov[:, k * pw : (k + 1) * pw] > 0.2 for k in range(LEVELS)]
    for dark, light in zip(strips[:-1], strips[1:], strict=True):
        # Per-column calibration may push a faint edge across the threshold.
        assert (light & ~dark).sum() <= 0.02 * max(light.sum(), 1)
    assert not strips[-1].any()


def _continued(a, b):
    """Share of ink pixels of column a with ink in column b within one row."""
    ink_a, ink_b = a > 0.5, b > 0.5
    near = ink_b | np.roll(ink_b, 1) | np.roll(ink_b, -1)
    return (ink_a & near).sum() / ink_a.sum()


def test_strokes_continue_across_level_boundaries():
    # The patch is periodic with the strip width and levels nest, so the ink
    # of the lighter strip's first column continues into the darker strip.
    tex = hatching(SHAPE, levels=LEVELS, detail_mode="none", rng=5)
    cov = coverage(tex)
    pw = SHAPE[1] // LEVELS
    inside = np.mean([_continued(cov[:, j], cov[:, j - 1]) for j in range(2 * pw + 1, 3 * pw)])
    across = _continued(cov[:, 2 * pw], cov[:, 2 * pw - 1])
    unrelated = _continued(cov[:, 2 * pw], np.roll(cov[:, 2 * pw - 1], 17))
    assert across >= inside - 0.03
    assert across > unrelated + 0.05


def test_cross_hatching_only_below_threshold():
    tam = hatching_levels(
        SHAPE,
        levels=LEVELS,
        angle=45.0,
        cross_angle=90.0,
        cross_threshold=0.5,
        angle_jitter=4.0,
        rng=6,
    )
    # Level tones 0, 1/3 are below the threshold; 2/3 is not.
    main, cross = orientation_shares(tam[2])
    assert main > 0.8 and cross < 0.05
    for k in (0, 1):
        main, cross = orientation_shares(tam[k])
        assert main > 0.15 and cross > 0.15
    none = hatching_levels(SHAPE, levels=LEVELS, cross_threshold=0.0, angle_jitter=4.0, rng=6)
    assert orientation_shares(none[0])[1] < 0.05


@pytest.mark.parametrize("mode", DETAIL_MODES)
def test_column_mean_luminance_is_monotonic(mode):
    tex = hatching(SHAPE, levels=LEVELS, detail_mode=mode, rng=9)
    m = luminance(tex).mean(axis=0)
    assert np.diff(m).min() >= -2e-6  # float32 rounding of equal columns
    assert m[-1] > m[0] + 0.3


def test_detail_transparent_alpha_goes_to_zero():
    tex = hatching(SHAPE, levels=LEVELS, detail_mode="transparent", rng=0)
    a = tex[..., 3]
    assert_allclose(a[0], 1.0)
    assert_allclose(a[-1], 0.0, atol=1e-7)
    assert (np.diff(a.mean(axis=1)) <= 1e-7).all()
    # Colour is untouched by transparency: the strokes are still there.
    assert coverage(tex)[-1].mean() > 0.2


def test_detail_thin_makes_strokes_narrower():
    tex = hatching(SHAPE, levels=LEVELS, detail_mode="thin", rng=0)
    cov = coverage(tex)[:, 2 * 64 : 3 * 64]  # a light level: little overlap
    h = SHAPE[0]
    top = cov[: h // 8].mean()  # D in [0.875, 1]
    mid = cov[h // 2 : 5 * h // 8].mean()  # D in [0.375, 0.5]
    assert 0.25 < mid / top < 0.6  # width ~ D
    assert cov[-1].max() < 1e-6  # zero width at D = 0


def test_detail_fade_and_flatten():
    faded = coverage(hatching(SHAPE, levels=LEVELS, detail_mode="fade", rng=0))
    assert faded[-1].max() < 1e-5
    assert faded[0].std() > 10 * faded[-5].std()
    flat = coverage(hatching(SHAPE, levels=LEVELS, detail_mode="flatten", rng=0))
    pw = SHAPE[1] // LEVELS
    for k in range(LEVELS):
        last = flat[-1, k * pw : (k + 1) * pw]
        assert last.std() < 1e-3  # one flat tone per level at D = 0: a cel ramp
        assert_allclose(last.mean(), flat[:, k * pw : (k + 1) * pw].mean(), atol=0.02)


def test_paper_alpha_zero_leaves_only_strokes():
    tex = hatching((32, 128), levels=4, paper_alpha=0.0, detail_mode="none", rng=0)
    cov = coverage(tex)
    assert_allclose(tex[..., 3], cov, atol=1e-3)


def test_colours_are_used():
    ink, paper = (0.6, 0.1, 0.1), (0.9, 0.9, 0.7)
    tex = hatching((32, 128), levels=4, ink=ink, paper="#e6e6b3", detail_mode="none", rng=0)
    assert_allclose(tex[:, -1, :3].mean(axis=0), paper, atol=2e-3)
    lin = srgb_to_linear(tex[..., :3])
    assert (lin[..., 0] >= lin[..., 2] - 1e-6).all()  # reddish ink over yellowish paper


def test_rasteriser_wraps_exactly():
    # A stroke moved by whole pixels on the torus is the same image rolled.
    args = dict(theta=np.array([0.7]), length=np.array([20.0]), width=np.array([1.5]), taper=0.5)
    near_edge = segments_log_transmission((24, 32), np.array([1.3]), np.array([2.6]), **args)
    middle = segments_log_transmission((24, 32), np.array([17.3]), np.array([14.6]), **args)
    assert_allclose(np.roll(near_edge, (12, 16), axis=(0, 1)), middle, atol=1e-12)
    clipped = segments_log_transmission(
        (24, 32), np.array([1.3]), np.array([2.6]), wrap=(False, False), **args
    )
    assert clipped.sum() > near_edge.sum()  # clipping loses the ink that wrapped
    assert (clipped[:, -4:] == 0).all()


def test_wrap_tiles_each_strip_along_x_and_y():
    ratios = {True: [], False: []}
    for wrap in (True, False):
        for seed in range(4):
            tam = hatching_levels(SHAPE, levels=LEVELS, wrap=wrap, rng=seed)
            ratios[wrap] += [seam_ratio(tam[1], 0), seam_ratio(tam[1], 1)]
    assert 0.8 < np.mean(ratios[True]) < 1.2
    assert np.mean(ratios[False]) > np.mean(ratios[True]) + 0.2


def test_parameter_errors_name_the_parameter():
    with pytest.raises(ParameterError, match="levels"):
        hatching((16, 8), levels=16)
    with pytest.raises(ParameterError, match="detail_mode"):
        hatching((16, 64), detail_mode="blurry")
    with pytest.raises(ParameterError, match="width"):
        hatching((16, 64), width=-1.0)
    with pytest.raises(ParameterError, match="ink"):
        hatching((16, 64), ink=(2.0, 0.0, 0.0))


def test_stroke_list_matches_the_levels():
    st = hatching_strokes(SHAPE, levels=LEVELS, cross_threshold=0.5, rng=3)
    assert st["level"].max() == LEVELS - 2  # the last level is paper
    tones = st["level"] / (LEVELS - 1)
    assert not st["cross"][tones >= 0.5].any()
    assert st["cross"][tones < 0.5].mean() > 0.3
    # Same random stream as the texture: the level images agree stroke for stroke.
    pw = SHAPE[1] // LEVELS
    tam = hatching_levels(SHAPE, levels=LEVELS, cross_threshold=0.5, rng=3)
    k = 1
    sel = st["level"] >= k
    logt = segments_log_transmission(
        (SHAPE[0], pw),
        st["cx"][sel],
        st["cy"][sel],
        st["theta"][sel],
        st["length"][sel],
        st["width"][sel],
        taper=get("hatching").param("taper").default,  # hatching_levels draws with the default
    )
    assert_allclose(1 - np.exp(logt), tam[k], atol=1e-5)


def test_band_rasteriser_is_the_whole_patch_rasteriser():
    """Strokes are rasterised only near their centre line; the sum is what the whole
    bounding patch gives (every pixel's coverage computed the same way, zero elsewhere)."""
    from tonekit.generators import _strokes

    def whole_patch(shape, cx, cy, theta, length, width, *, taper, row_scale, wrap):
        h, w = shape
        ux, uy = np.cos(theta), -np.sin(theta)
        half = 0.5 * length
        kx = int(np.ceil(np.max(np.abs(ux) * half + 0.5 * width + 1.0)))
        ky = int(np.ceil(np.max(np.abs(uy) * half + 0.5 * width + 1.0)))
        cols = np.floor(cx).astype(np.int64)[:, None, None] + np.arange(-kx, kx + 1)
        rows = np.floor(cy).astype(np.int64)[:, None, None] + np.arange(-ky, ky + 1)[:, None]
        qx, qy = cols + 0.5 - cx[:, None, None], rows + 0.5 - cy[:, None, None]
        u_x, u_y = ux[:, None, None], uy[:, None, None]
        along, perp = qx * u_x + qy * u_y, qy * u_x - qx * u_y
        hl = half[:, None, None]
        excess = np.maximum(np.abs(along) - hl, 0.0)
        dist = np.sqrt(perp * perp + excess * excess)
        wid = width[:, None, None] * (1.0 - taper * np.minimum(np.abs(along) / hl, 1.0) ** 2)
        if row_scale is not None:
            rr = np.mod(rows, h) if wrap[1] else np.clip(rows, 0, h - 1)
            wid = wid * row_scale[rr]
        cov = _strokes.box_overlap(dist, wid)
        r, c = (np.broadcast_to(a, cov.shape) for a in (rows, cols))
        return _strokes._scatter(shape, r, c, cov, wrap).reshape(h, w)

    rng = np.random.default_rng(11)
    n = 200
    cx, cy = rng.uniform(-10, 60, n), rng.uniform(-10, 50, n)
    theta = np.concatenate([rng.uniform(0, 2 * np.pi, n - 4), [0.0, np.pi / 2, np.pi, -np.pi / 2]])
    length, width = rng.uniform(1, 80, n), rng.uniform(0.3, 6, n)
    for wrap in ((True, True), (False, False), (True, False)):
        for taper, row_scale in ((0.0, None), (0.8, np.linspace(1.0, 0.0, 40))):
            kw = {"taper": taper, "row_scale": row_scale, "wrap": wrap}
            ours = _strokes.segments_log_transmission((40, 50), cx, cy, theta, length, width, **kw)
            ref = whole_patch((40, 50), cx, cy, theta, length, width, **kw)
            assert ours.tobytes() == ref.tobytes(), (wrap, taper)
