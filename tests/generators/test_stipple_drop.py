"""The ``drop`` detail mode of stippling: falling detail keeps fewer dots, each still ink."""

from __future__ import annotations

import numpy as np
import pytest
from tonekit.generators import ParameterError, make_art_maps
from tonekit.generators.stipple import stipple, stipple_tam


def _ink(tex):
    return tex[..., 0] < 0.5  # the ink is near black, the paper white


def test_tone_texture_drops_dots_as_detail_falls():
    tex = stipple((64, 256), detail_mode="drop", rng=0)
    none = stipple((64, 256), detail_mode="none", rng=0)
    ink, full = _ink(tex), _ink(none)
    # full detail keeps (nearly) every dot: a dot is kept by the detail at its centre, so a
    # few centred lower down (or wrapped from the bottom edge) are gone from the top rows
    assert ink[:4].sum() >= 0.8 * full[:4].sum()
    rows = ink.mean(axis=1)
    assert rows[:16].mean() > rows[24:40].mean() > rows[48:].mean()  # fewer dots going down
    assert (ink <= full | np.roll(full, 1, 0) | np.roll(full, -1, 0)).all()  # a subset's ink
    assert float(tex[..., 3].min()) == 1.0  # opaque: not faded by alpha
    dark = tex[..., 0][ink]
    assert float(np.median(dark)) < 0.1  # the dots kept are ink


def test_art_map_rows_drop_dots_and_stay_nested():
    maps = make_art_maps("stipple", (64, 64), levels=4, detail_rows=3, detail_mode="drop", rng=1)
    ink = maps[0][..., 0] < 0.5  # (V, L, H, W)
    assert (ink[:, :-1] <= ink[:, 1:]).all()  # nested in tone at every detail row
    assert (ink[1:] <= ink[:-1]).all()  # a row's dots are the row above's, fewer
    assert ink[0].sum() > ink[1].sum() > ink[2].sum() == 0  # D = 0: bare paper
    assert float(maps[0][..., 3].min()) == 1.0


def test_drop_is_stipples_own():
    assert stipple_tam((16, 16), levels=2, detail_mode="drop", rng=0).shape == (2, 16, 16, 4)
    from tonekit.generators import generate

    with pytest.raises(ParameterError, match="detail_mode"):
        generate("hatching", (16, 64), detail_mode="drop")
