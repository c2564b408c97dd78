"""Alpha coverage and mean alpha."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tonekit.analysis import AnalysisError, alpha_channel, alpha_coverage, mean_alpha


def test_coverage_and_mean_of_a_known_alpha():
    rgba = np.zeros((10, 10, 4), np.float32)
    rgba[:, :3, 3] = 1.0
    rgba[:, 3:5, 3] = 0.4
    assert_allclose(alpha_coverage(rgba), 0.3)
    assert_allclose(alpha_coverage(rgba, threshold=0.3), 0.5)
    assert_allclose(mean_alpha(rgba), (30 + 20 * 0.4) / 100)
    mask = np.zeros((10, 10), bool)
    mask[:, :5] = True
    assert_allclose(mean_alpha(rgba, mask=mask), (30 + 20 * 0.4) / 50)


def test_alpha_from_grey_alpha_and_plain_alpha():
    ga = np.zeros((2, 2, 2), np.float32)
    ga[..., 1] = 0.5
    assert_allclose(alpha_channel(ga), 0.5)
    assert_allclose(mean_alpha(np.full((3, 3), 0.25, np.float32)), 0.25)
    with pytest.raises(AnalysisError, match="alpha"):
        mean_alpha(np.zeros((2, 2, 3)))
