"""Measure stylisation: the numbers behind every claim the gallery makes.

Image-first, keyword-only functions on float images ``(H, W)`` or
``(H, W, C)`` (sRGB colour in [0, 1], or any scalar field such as an AOV),
each with an optional boolean ``mask``. Bad input raises
:class:`AnalysisError` naming the parameter.

Colour is measured as luma (:func:`luma`: Rec. 709 weights on the
sRGB-encoded values, the grey level as seen); pass ``luminance(image)`` or
any other 2-D array to measure something else.

Modules, one job each: :mod:`.tone` (luma, luminance, levels, contrast),
:mod:`.edges` (edges, high-frequency energy), :mod:`.orientation`
(structure tensor), :mod:`.dots` and :mod:`.spectrum` (stipples, point
spectra), :mod:`.alpha`, :mod:`.similarity` (chroma against a reference),
:mod:`.correlation` (Spearman, response curves), :mod:`.leakage`
(hidden-surface leakage), :mod:`.sequence` (frame sequences),
:mod:`.texture_qa` (tone-texture checks), :mod:`.report` (everything at once) and
:mod:`.plots` (charts of them as PNG files).

Examples
--------
>>> import numpy as np
>>> from tonekit.analysis import tone_levels
>>> bands = np.repeat(np.array([0.2, 0.6, 1.0], np.float32), 8)[None].repeat(4, 0)
>>> tone_levels(bands)
3
"""

import lazy_loader as _lazy

# The names of __init__.pyi, each imported when first used.
__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
