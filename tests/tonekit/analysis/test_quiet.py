"""The analysis module does not leak library warnings to the user's stderr."""

import warnings

import numpy as np

from tonekit.analysis.tone import tone_modes


def test_tone_modes_of_a_smooth_gradient_emits_no_peak_property_warning():
    # A flat histogram (each grey level equally often) has a plateau whose middle peak has
    # prominence 0 within its window: scipy's find_peaks warns PeakPropertyWarning.
    img = np.repeat(np.arange(256, dtype=np.float32) / 255, 4)[None].repeat(4, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        levels, fractions = tone_modes(img)
    assert len(levels) == 1 and fractions.sum() == 1.0
