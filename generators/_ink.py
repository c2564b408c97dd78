"""What ink-on-paper generators (hatching, stipple) share: colours and the detail axis."""

from __future__ import annotations

from ._registry import Param

#: What falling detail does to the marks: nothing, thinner marks, ink fading to paper,
#: marks flattening into plain tone, or the texture turning transparent (Figs. 16-17).
DETAIL_MODES = ("none", "thin", "fade", "flatten", "transparent")
#: Stippling adds ``drop``: fewer dots (the last-ranked go first), each still ink, so the
#: tone fades to paper by density, as a stippler's far parts do.
STIPPLE_DETAIL_MODES = (*DETAIL_MODES, "drop")
INK = (0.06, 0.06, 0.08)
PAPER = (1.0, 1.0, 1.0)


def ink_params(marks: str, *, modes: tuple[str, ...] = DETAIL_MODES) -> list[Param]:
    """The ink, paper and detail-axis parameters, worded for ``marks`` ('stroke', 'dot');
    ``modes`` are the detail modes the generator draws."""
    return [
        Param("ink", "color", INK, f"{marks} colour (sRGB)"),
        Param("paper", "color", PAPER, "paper colour (sRGB)"),
        Param(
            "paper_alpha",
            "float",
            1.0,
            f"alpha of bare paper (0: {marks}s only)",
            low=0.0,
            high=1.0,
        ),
        Param(
            "detail_mode",
            "choice",
            "transparent",
            f"what falling detail does to the {marks}s",
            choices=modes,
        ),
        Param(
            "detail_gamma",
            "float",
            1.0,
            "detail strength is D ** detail_gamma",
            low=0.05,
            high=20.0,
        ),
    ]
