"""Stipple that reads as ink (issue 18, section 5), on a model the gallery does not use.

At 512 x 512, ``stipple_tam`` drew its dots as light grey specks (a dot's centre 0.55 to
0.8 in luma): the object-space pattern blended three projections, the renderer filtered
dots of 1.25 texels into grey, and the depth map faded every dot by alpha. Dots on paper
are ink: in the mid tones most dots' cores reach the ink's darkness, and depth fades the
marks by dropping dots, not by turning each one grey.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from tonekit.generators.color import srgb_to_linear

pytestmark = [pytest.mark.gl, pytest.mark.slow]

SIZE = 512
MODEL = "builtin:torus"  # not in the gallery
#: A dot's core is ink: at most this luma over white (sRGB; the ink itself is 0.06, and
#: 0.25 is 95 % ink coverage in linear light).
INK_CORE = 0.25
#: A dot: a connected blob darker than this (its soft edge included).
DOT_LUMA = 0.75


@pytest.fixture(scope="module")
def frame():
    from tonekit.renderer import Renderer

    from tonekit.presets import load_preset
    from tonekit.scene import load_scene, render_scene

    scene = load_scene(load_preset("stipple_tam"), model=MODEL, size=(SIZE, SIZE))
    with Renderer(size=(SIZE, SIZE)) as r:
        return render_scene(r, scene, aovs=True)


def luma_over_white(frame) -> np.ndarray:
    c = frame.color
    over = c[..., :3] * c[..., 3:4] + (1.0 - c[..., 3:4])  # sRGB over white paper
    return over @ np.array([0.2126, 0.7152, 0.0722])


def dots(frame, mask):
    """(core luma of each dot, dot count): blobs darker than DOT_LUMA inside ``mask``."""
    y = luma_over_white(frame)
    labels, n = ndimage.label((y < DOT_LUMA) & mask)
    if n == 0:
        return np.zeros(0), 0
    cores = ndimage.minimum(y, labels, index=np.arange(1, n + 1))
    sizes = ndimage.sum(np.ones_like(y), labels, index=np.arange(1, n + 1))
    keep = sizes >= 2
    return np.asarray(cores)[keep], int(keep.sum())


def interior(frame):
    cov = frame.aovs["coverage"] >= 1.0
    return ndimage.binary_erosion(cov, iterations=3)


def facing_mid_tones(frame):
    """Interior pixels in the mid tones on surfaces facing the camera (view normal z >= 0.7;
    at grazing angles the projected pattern is foreshortened into streaks, as the gallery's
    dot measurements also leave out)."""
    a = frame.aovs
    return interior(frame) & (a["x"] > 0.3) & (a["x"] < 0.7) & (a["normal"][..., 2] >= 0.7)


def test_mid_tone_dots_are_ink(frame):
    mid = facing_mid_tones(frame)
    assert mid.sum() > 5000
    cores, n = dots(frame, mid)
    assert n > 80, n
    ink = float((cores <= INK_CORE).mean())
    print(f"mid-tone dots {n}, cores: median luma {np.median(cores):.2f}, ink share {ink:.2f}")
    assert ink >= 0.5, f"{ink:.2f} of the {n} mid-tone dots have an ink core"
    assert np.median(cores) <= INK_CORE


def test_depth_fades_by_dropping_dots_not_by_greying_them(frame):
    a = frame.aovs
    inside = interior(frame)
    # no alpha fade: the tone stays opaque paper where the depth map lowers the detail (the
    # alpha AOV: the output's alpha is the composite over the opaque background)
    assert float(a["alpha"][inside].min()) > 0.99, float(a["alpha"][inside].min())
    dark = 1.0 - srgb_to_linear(luma_over_white(frame))
    for lo, hi in ((0.3, 0.5), (0.5, 0.7)):  # the same tones, near and far
        band = inside & (a["x"] > lo) & (a["x"] < hi)
        near, far = band & (a["D"] >= 0.6), band & (a["D"] <= 0.45)
        assert near.sum() > 1000 and far.sum() > 300, (lo, near.sum(), far.sum())
        # the far part is lighter: fewer dots (each dot's ink is tested on the art map)
        assert dark[far].mean() < 0.8 * dark[near].mean(), (lo, dark[far].mean(), dark[near].mean())


def test_the_art_maps_detail_rows_drop_ink_dots():
    """stipple_tam's detail rows: fewer dots as D falls, every dot left still ink, alpha 1."""
    from tonekit.generators import make_art_maps

    from tonekit.presets import load_preset

    t = load_preset("stipple_tam").texture
    params = dict(t["params"])
    assert params["detail_mode"] == "drop"
    maps = make_art_maps("stipple", tuple(t["shape"]), levels=t["tam_levels"],
                         detail_rows=t["detail_rows"], rng=0, **params)  # fmt: skip
    rows = maps[0][:, t["tam_levels"] // 2]  # a mid-tone level, every detail row: (V, H, W, 4)
    assert float(rows[..., 3].min()) == 1.0
    ink_luma = srgb_to_linear(np.asarray(params.get("ink", (0.06, 0.06, 0.08)))).mean()
    counts = []
    for row in rows[:-1]:  # the last row (D = 0) is bare paper
        lum = srgb_to_linear(row[..., :3].astype(np.float64)).mean(axis=-1)
        labels, n = ndimage.label(lum < 0.5)
        cores = np.asarray(ndimage.minimum(lum, labels, index=np.arange(1, n + 1)))
        counts.append(int((lum < 0.5).sum()))  # ink area: dots merge, so not a dot count
        assert np.median(cores) <= ink_luma + 0.01  # ink, not grey
    assert all(b < 0.9 * a for a, b in zip(counts, counts[1:], strict=False)), counts
    assert float(rows[-1][..., :3].min()) > 0.99  # D = 0: paper
