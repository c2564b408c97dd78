"""frame_report and response curves on a constructed render with AOVs."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tonekit.analysis import (
    AnalysisError,
    aovs_from_channels,
    dog_energy,
    frame_report,
    laplacian_variance,
    local_maps,
    response_curves,
    spearman,
    stroke_orientation,
    view_angle,
)


def sphere_frame(size=96, bands=4, hologram=False, rng=0):
    """A lit sphere on white: toon bands in x, alpha falling with depth, every AOV."""
    rng = np.random.default_rng(rng)
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    u = (xx + 0.5) / size * 2 - 1
    v = 1 - (yy + 0.5) / size * 2
    r = 0.8
    cover = u * u + v * v < r * r
    nz = np.sqrt(np.clip(1 - (u * u + v * v) / r**2, 0, 1))
    normal = np.stack([u / r, v / r, nz], -1) * cover[..., None]
    x = np.clip(normal @ np.array([0.5, 0.5, 0.707], np.float32), 0, 1) * cover
    depth = (3.0 - nz * r) * cover
    d_aov = np.clip((3.0 - depth) / r, 0, 1) * cover  # 1 at the front, 0 at the rim
    tone = 0.15 + 0.8 * np.floor(np.clip(x * bands, 0, bands - 1)) / (bands - 1)
    if hologram:  # mid grey plus noise that grows as D falls (Fig. 12)
        tone = 0.5 + 0.8 * (1 - d_aov) * (rng.random(tone.shape) - 0.5)
    alpha = np.where(cover, 0.2 + 0.8 * d_aov, 0.0).astype(np.float32)
    rgb = np.where(cover[..., None], tone[..., None] * np.array([1.0, 0.8, 0.6]), 1.0)
    color = np.concatenate([rgb, np.ones_like(rgb[..., :1])], -1).astype(np.float32)
    aovs = {
        "x": x.astype(np.float32),
        "D": d_aov.astype(np.float32),
        "depth": depth.astype(np.float32),
        "alpha": alpha,
        "coverage": cover.astype(np.float32),
        "normal": normal.astype(np.float32),
        "uv": np.stack([(u + 1) / 2, (v + 1) / 2], -1).astype(np.float32),
    }
    return color, aovs


@pytest.fixture(scope="module")
def frame():
    return sphere_frame()


def test_report_signatures_of_a_toon_render(frame):
    color, aovs = frame
    r = frame_report(color, aovs)
    assert r["tone_levels"] == 4  # the ramp's bands (Fig. 1)
    assert r["rho_alpha_depth"] < -0.95  # Fig. 3 signature
    assert r["rho_alpha_angle"] < -0.95  # Fig. 4 signature
    assert r["rho_luma_x"] > 0.9
    assert_allclose(r["pixels"], (aovs["coverage"] > 0.5).sum())
    assert_allclose(r["alpha_mean"], aovs["alpha"][aovs["coverage"] > 0.5].mean(), rtol=1e-5)
    assert r["mean_chroma"] > 5
    json.dumps(r)  # plain floats
    assert all(isinstance(v, float) for v in r.values())


def test_report_values_are_the_public_functions(frame):
    color, aovs = frame
    m = aovs["coverage"] > 0.5
    r = frame_report(color, aovs)
    maps = local_maps(color, aovs)
    assert r["rho_luma_depth"] == spearman(maps["luma"], aovs["depth"], mask=m)
    # hf at the sampled pixels comes from integral images, the map from a box
    # filter: equal up to float rounding, which can swap near-tied ranks.
    assert_allclose(r["rho_hf_D"], spearman(maps["hf"], aovs["D"], mask=m), atol=1e-4)
    assert_allclose(
        r["rho_alpha_angle"], spearman(aovs["alpha"], view_angle(aovs["normal"]), mask=m)
    )
    assert_allclose(r["dog_energy"], dog_energy(color, mask=m), rtol=1e-6)
    assert_allclose(r["laplacian_var"], laplacian_variance(color, mask=m), rtol=1e-6)
    assert_allclose(r["local_coherence"], stroke_orientation(color, mask=m)["local_coherence"])


def test_hologram_energy_rises_as_detail_falls():
    color, aovs = sphere_frame(size=128, hologram=True)
    r = frame_report(color, aovs)
    assert r["rho_hf_D"] < -0.5  # Fig. 12 signature
    plain = color.copy()
    plain[aovs["coverage"] > 0.5, :3] = 0.5  # the same object without the noise
    assert r["dog_energy"] > 1e-5
    assert frame_report(plain, aovs)["dog_energy"] < 1e-10  # and no energy from the outline


def test_background_outside_coverage_does_not_matter(frame):
    color, aovs = frame
    other = color.copy()
    cover = aovs["coverage"] > 0.5
    other[~cover, :3] = np.random.default_rng(5).random(((~cover).sum(), 3))
    a, b = frame_report(color, aovs), frame_report(other, aovs)
    for k in a:
        if k != "edge_density":  # Canny's hysteresis may follow background edges in
            assert_allclose(a[k], b[k], rtol=1e-5, atol=1e-7, err_msg=k)


def test_without_aovs_and_with_a_mask(frame):
    color, aovs = frame
    r = frame_report(color)
    assert r["covered_fraction"] == 1.0
    assert not any(k.startswith("rho_") for k in r)
    mask = aovs["coverage"] > 0.5
    assert frame_report(color, mask=mask)["tone_levels"] == 4


def test_constant_aov_gives_nan_not_an_error(frame):
    color, aovs = frame
    r = frame_report(color, {**aovs, "D": np.full_like(aovs["D"], 0.5)})
    assert np.isnan(r["rho_luma_D"])


def test_bad_aovs_are_named(frame):
    color, aovs = frame
    with pytest.raises(AnalysisError, match=r"aovs\['depth'\]"):
        frame_report(color, {"depth": aovs["depth"][:10]})
    with pytest.raises(AnalysisError, match=r"aovs\['normal'\]"):
        frame_report(color, {"normal": aovs["normal"][..., :2]})
    with pytest.raises(AnalysisError, match="coverage"):
        frame_report(color, {"coverage": np.zeros_like(aovs["depth"])})
    with pytest.raises(AnalysisError, match=r"aovs\['depth'\].*NaN"):
        bad = aovs["depth"].copy()
        bad[3, 3] = np.nan
        frame_report(color, {"depth": bad})


def test_aovs_from_exr_channels(frame):
    _, aovs = frame
    ch = {k: v for k, v in aovs.items() if v.ndim == 2}
    ch.update({f"normal.{c}": aovs["normal"][..., i] for i, c in enumerate("XYZ")})
    ch.update({"uv.U": aovs["uv"][..., 0], "uv.V": aovs["uv"][..., 1]})
    back = aovs_from_channels(ch)
    assert set(back) == set(aovs)
    assert_allclose(back["normal"], aovs["normal"])
    with pytest.raises(AnalysisError, match="normal"):
        aovs_from_channels({"normal.X": aovs["D"]})


def test_response_curves(frame):
    color, aovs = frame
    curves = response_curves(color, aovs, bins=6)
    assert set(curves) == {
        (q, k) for q in ("luma", "alpha", "hf", "ink") for k in ("depth", "angle", "D", "x")
    }
    centres, mean, counts = curves[("alpha", "depth")]
    assert np.all(np.diff(mean[counts > 0]) < 0)
    assert counts.sum() == (aovs["coverage"] > 0.5).sum()
    centres, _, _ = curves[("alpha", "angle")]
    assert 0 <= centres.min() and centres.max() <= 90


def test_parallel_lane_gives_the_same_numbers(frame):
    color, aovs = frame
    a = frame_report(color, aovs)
    b = frame_report(color, aovs, parallel=False)
    assert list(a) == list(b)  # same keys, same order
    for k in a:
        assert a[k] == b[k] or (np.isnan(a[k]) and np.isnan(b[k])), k


def test_report_shares_work_without_changing_the_metrics(frame):
    color, aovs = frame
    m = aovs["coverage"] > 0.5
    r = frame_report(color, aovs)
    so = stroke_orientation(color, mask=m)
    assert_allclose(r["orientation"], so["orientation"], rtol=1e-6)
    assert_allclose(r["coherence"], so["coherence"], rtol=1e-6, atol=1e-9)
    from tonekit.analysis import edge_density, local_contrast, luminance_stats
    from tonekit.analysis._filters import erode

    stats = luminance_stats(color, mask=m)
    assert_allclose(r["luma_mean"], stats["mean"], rtol=1e-6)
    assert_allclose(r["luma_std"], stats["std"], rtol=1e-5)
    assert_allclose(r["local_contrast"], local_contrast(color, mask=m, max_samples=20_000))
    assert_allclose(r["edge_density"], edge_density(color, mask=erode(m, 2)))


@pytest.mark.parametrize("name", ["uv", "x", "alpha", "normal"])
def test_nan_in_any_aov_is_reported_even_if_only_sampled(frame, name):
    color, aovs = frame
    bad = aovs[name].copy()
    bad[5, 7] = np.inf  # outside the coverage, where no metric looks
    with pytest.raises(AnalysisError, match=rf"aovs\['{name}'\].*NaN/inf"):
        frame_report(color, {**aovs, name: bad})
