"""Bad input gives one clear AnalysisError naming the parameter."""

import numpy as np
import pytest

from tonekit import analysis as an
from tonekit.analysis import AnalysisError
from tonekit.errors import TonekitError


def test_analysis_error_is_a_tonekit_user_error():
    assert issubclass(AnalysisError, TonekitError)


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: an.tone_levels(np.zeros((4, 4, 4, 4))), ["image", "(4, 4, 4, 4)"]),
        (lambda: an.tone_levels(np.zeros((4, 4, 7))), ["image", "C in 1..4"]),
        (lambda: an.tone_levels(np.zeros(5)), ["image", "(5,)"]),
        (lambda: an.tone_levels("not an image"), ["image", "numeric"]),
        (lambda: an.edge_density(np.zeros((0, 4))), ["image", "non-empty"]),
        (
            lambda: an.tone_levels(np.array([[0.1, np.nan], [0.2, 0.3]])),
            ["image", "NaN", "(0, 1)"],
        ),
        (
            lambda: an.tone_levels(np.zeros((4, 4)), mask=np.zeros((4, 4), bool)),
            ["mask", "selects no pixels"],
        ),
        (
            lambda: an.tone_levels(np.zeros((4, 4)), mask=np.ones((3, 4), bool)),
            ["mask", "(4, 4)", "(3, 4)"],
        ),
        (lambda: an.spearman(np.zeros((4, 4)), np.zeros((4, 5))), ["b", "(4, 4)", "(4, 5)"]),
        (lambda: an.tone_levels(np.zeros((4, 4)), min_fraction=2.0), ["min_fraction", "2.0"]),
        (lambda: an.local_contrast(np.zeros((4, 4)), window=0), ["window", "0"]),
        (lambda: an.alpha_coverage(np.zeros((4, 4, 3))), ["image", "alpha"]),
        (lambda: an.covered_fraction(np.zeros((4, 4))), ["frames", "(4, 4)"]),
        (
            lambda: an.response_curve(np.zeros((4, 4)), np.zeros((4, 4)), statistic="max"),
            ["statistic", "max"],
        ),
        (lambda: an.nearest_neighbor_distances([[0, 0]]), ["points", "at least 2"]),
        (lambda: an.texture_report(np.zeros((3, 3, 3, 4))), ["texture"]),
    ],
)
def test_messages_name_the_parameter_and_value(call, words):
    with pytest.raises(AnalysisError) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_numeric_masks_threshold_at_half():
    img = np.tile(np.arange(4, dtype=np.float32) / 4, (4, 1))
    coverage = np.zeros((4, 4), np.float32)
    coverage[:, 2:] = 1.0  # a coverage AOV as floats
    assert an.luminance_stats(img, mask=coverage)["min"] == 0.5


def test_finite_scan_on_views_and_cancelling_infinities():
    from tonekit.analysis._validate import check_finite

    a = np.zeros((6, 8, 4), np.float32)
    check_finite(a[:, ::2], "a")  # a strided view
    a[1, 2, 0], a[3, 4, 1] = np.inf, -np.inf  # a sum would be NaN, not inf: still caught
    with pytest.raises(AnalysisError, match=r"a: expected finite values, got 2"):
        check_finite(a, "a")
    with pytest.raises(AnalysisError, match=r"first at index \(1, 2\)"):
        check_finite(a[..., :1][..., 0], "a")  # a 2-D view
    big = np.full((4, 4), 3e38, np.float32)  # finite, though a float32 sum would overflow
    check_finite(big, "big")
