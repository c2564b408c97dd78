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
:mod:`.texture_qa` (tone-texture checks) and :mod:`.report` (everything at once).

Examples
--------
>>> import numpy as np
>>> from tonekit.analysis import tone_levels
>>> bands = np.repeat(np.array([0.2, 0.6, 1.0], np.float32), 8)[None].repeat(4, 0)
>>> tone_levels(bands)
3
"""

from ._validate import AnalysisError
from .alpha import alpha_channel, alpha_coverage, mean_alpha
from .correlation import average_ranks, rank_correlations, response_curve, spearman
from .dots import (
    Dots,
    clark_evans_ratio,
    dot_stats,
    find_dots,
    nearest_neighbor_distances,
    normalized_min_distance,
)
from .edges import dog_energy, dog_map, edge_density, edge_map, laplacian_map, laplacian_variance
from .leakage import hidden_surface_leakage, leakage_map
from .orientation import orientation_field, stroke_orientation
from .report import aovs_from_channels, frame_report, local_maps, response_curves, view_angle
from .sequence import covered_fraction, flicker, hole_coherence, sequence_report
from .similarity import chroma_ssim, hue_histogram_distance, mean_chroma, sample_texture
from .spectrum import low_frequency_ratio, point_power_spectrum, radial_power_spectrum
from .texture_qa import texture_profiles, texture_report
from .tone import (
    local_contrast,
    local_contrast_map,
    luma,
    luminance,
    luminance_stats,
    srgb_to_linear,
    tone_levels,
    tone_modes,
)

__all__ = [
    "AnalysisError",
    "Dots",
    "alpha_channel",
    "alpha_coverage",
    "aovs_from_channels",
    "average_ranks",
    "chroma_ssim",
    "clark_evans_ratio",
    "covered_fraction",
    "dog_energy",
    "dog_map",
    "dot_stats",
    "edge_density",
    "edge_map",
    "find_dots",
    "flicker",
    "frame_report",
    "hidden_surface_leakage",
    "hole_coherence",
    "hue_histogram_distance",
    "laplacian_map",
    "laplacian_variance",
    "leakage_map",
    "local_contrast",
    "local_contrast_map",
    "local_maps",
    "low_frequency_ratio",
    "luma",
    "luminance",
    "luminance_stats",
    "mean_alpha",
    "mean_chroma",
    "nearest_neighbor_distances",
    "normalized_min_distance",
    "orientation_field",
    "point_power_spectrum",
    "radial_power_spectrum",
    "rank_correlations",
    "response_curve",
    "response_curves",
    "sample_texture",
    "sequence_report",
    "spearman",
    "srgb_to_linear",
    "stroke_orientation",
    "texture_profiles",
    "texture_report",
    "view_angle",
    "tone_levels",
    "tone_modes",
]
