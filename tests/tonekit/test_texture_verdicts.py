"""texture_verdicts: yes/no answers for what a tone texture claims, from texture_report."""

import numpy as np
import pytest

from tonekit import generators
from tonekit.analysis import AnalysisError, texture_report
from tonekit.analysis.texture_qa import TEXTURE_METRICS, texture_verdicts


def verdicts(tex, **kw):
    return {v.claim: v for v in texture_verdicts(texture_report(tex), **kw)}


def test_every_metric_has_a_unit_and_a_meaning():
    report = texture_report(generators.generate("cel", (16, 32), rng=0))
    assert set(report) == set(TEXTURE_METRICS)
    assert all(unit and meaning for unit, meaning in TEXTURE_METRICS.values())


@pytest.mark.parametrize("name", ["stipple", "hatching", "noise", "cel", "xtoon_lod"])
def test_tone_generators_rise_along_x(name):
    tex = generators.generate(name, (64, 128), rng=1)
    v = verdicts(tex)["tone rises along x"]
    assert v.ok and v.required, v.evidence


def test_column_jitter_is_not_a_reversal_but_a_real_one_is():
    tex = generators.generate("stipple", (64, 128), rng=1)
    assert texture_report(tex)["tone_monotonic_fraction"] < 0.9  # dots jitter column to column
    assert verdicts(tex)["tone rises along x"].ok
    inverse = generators.generate("inverse_lighting", (64, 128), rng=1)  # dark where lit
    assert not verdicts(inverse)["tone rises along x"].ok
    dip = np.tile(np.linspace(0, 1, 64, dtype=np.float32)[None, :, None], (8, 1, 4))
    dip[:, 32:40, :3] -= 0.2  # one slice darker than the one before
    v = verdicts(np.clip(dip, 0, 1))["tone rises along x"]
    assert not v.ok and "max reversal" in v.evidence


def test_values_range_uses_the_stored_range_when_given():
    tex = generators.generate("cel", (16, 32), rng=0)
    assert verdicts(tex)["values within [0, 1]"].ok
    v = verdicts(tex, value_range=(0.0, 2.5))["values within [0, 1]"]
    assert not v.ok and "2.5" in v.evidence
    tex[..., 3] = -0.1  # an array handed to the API directly
    assert not verdicts(tex)["values within [0, 1]"].ok


def test_tiling_is_required_only_along_the_named_axes():
    tex = generators.generate("cel", (16, 32), rng=0)
    assert not any(v.required for v in texture_verdicts(texture_report(tex)) if "tiles" in v.claim)
    required = {v.claim for v in texture_verdicts(texture_report(tex), tileable="y") if v.required}
    assert required == {"tone rises along x", "values within [0, 1]", "pattern tiles along y"}
    with pytest.raises(AnalysisError, match="tileable"):
        texture_verdicts(texture_report(tex), tileable="z")
