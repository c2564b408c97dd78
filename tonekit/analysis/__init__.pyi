# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

from . import plots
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
from .texture_qa import TEXTURE_METRICS, texture_profiles, texture_report, texture_verdicts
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
    "TEXTURE_METRICS",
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
    "plots",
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
    "texture_verdicts",
    "tone_levels",
    "tone_modes",
    "view_angle",
]
