"""The procedural ant (the paper's ant model is not public).

Orientation: head towards +x, back (gaster) towards -x, y up, legs spread
along +-z; feet rest on the plane y = -0.25. Bounds about x in [-0.95, 1.14]
(antenna tips included), y in [-0.26, 0.75], z in [-0.67, 0.67]: the scale of
the unit sphere. Not centred on purpose: the origin lies under the waist,
between the body (y 0.1 to 0.5) and the ground.

Anatomy, front to back: head with mandibles, eyes and elbowed antennae, a
neck, the mesosoma (thorax, two ellipsoids) carrying six legs, a thin waist
(petiole node), and the gaster, the biggest ellipsoid. Each leg is a chain of
sphere-swept segments (coxa, femur rising to a knee, tibia, tarsus), bent at
the knee; the front pair reaches forward, the hind pair backward.
"""

from __future__ import annotations

import numpy as np

from ._shapes import Part, capsule, combine, ellipsoid


def _pitch(degrees: float) -> np.ndarray:
    """Rotation about +z: positive lifts the +x end."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# (attach x, knee, ankle, foot) offsets per leg pair, for the +z side; mirrored to -z.
_LEGS = (
    # front: reaches forward
    (0.34, (0.46, 0.40, 0.26), (0.66, 0.02, 0.40), (0.80, -0.25, 0.46)),
    # middle: sideways
    (0.22, (0.22, 0.44, 0.34), (0.16, 0.02, 0.56), (0.12, -0.25, 0.66)),
    # hind: reaches backward
    (0.10, (-0.06, 0.44, 0.34), (-0.32, 0.02, 0.54), (-0.50, -0.25, 0.62)),
)


def _leg(x_attach: float, knee, ankle, foot, side: float) -> list[Part]:
    m = np.array([1.0, 1.0, side])
    hip = np.array([x_attach, 0.20, 0.05]) * m
    coxa_end = np.array([x_attach, 0.15, 0.11]) * m
    knee, ankle, foot = (np.asarray(p) * m for p in (knee, ankle, foot))
    return [
        capsule(hip, coxa_end, 0.05, 0.042, nu=12, ncap=4),
        capsule(coxa_end, knee, 0.042, 0.030, nu=12, ncap=4),  # femur, up to the knee
        capsule(knee, ankle, 0.030, 0.020, nu=12, ncap=4),  # tibia, down
        capsule(ankle, foot, 0.019, 0.011, nu=10, ncap=3),  # tarsus, to the ground
    ]


def _antenna(side: float) -> list[Part]:
    m = np.array([1.0, 1.0, side])
    base, elbow, mid, tip = (
        np.array(p) * m
        for p in ((0.80, 0.40, 0.06), (0.74, 0.66, 0.16), (0.96, 0.74, 0.26), (1.12, 0.66, 0.31))
    )
    return [
        capsule(base, elbow, 0.020, 0.016, nu=10, ncap=3),  # scape
        capsule(elbow, mid, 0.016, 0.014, nu=10, ncap=3),  # funiculus, after the elbow
        capsule(mid, tip, 0.014, 0.020, nu=10, ncap=3),  # club at the tip
    ]


def ant() -> Part:
    """The ant as one surface (all parts concatenated; they interpenetrate, not welded)."""
    parts = [
        # gaster: the biggest ellipsoid, at the back, front end raised to meet the waist
        ellipsoid((-0.58, 0.17, 0.0), (0.38, 0.27, 0.26), _pitch(14.0), nu=48, nv=24),
        # waist: thin stalk with the petiole node
        capsule((-0.26, 0.21, 0.0), (0.04, 0.25, 0.0), 0.035),
        ellipsoid((-0.10, 0.27, 0.0), (0.05, 0.08, 0.045), _pitch(-10.0), nu=24, nv=12),
        # mesosoma: propodeum (rear) and pronotum (front), rising towards the head
        ellipsoid((0.12, 0.27, 0.0), (0.15, 0.095, 0.085), _pitch(12.0), nu=32, nv=16),
        ellipsoid((0.31, 0.31, 0.0), (0.15, 0.115, 0.11), _pitch(18.0), nu=32, nv=16),
        # neck and head, face tilted down like a foraging ant
        capsule((0.40, 0.33, 0.0), (0.54, 0.35, 0.0), 0.04),
        ellipsoid((0.68, 0.35, 0.0), (0.17, 0.14, 0.15), _pitch(-20.0), nu=40, nv=20),
    ]
    for side in (1.0, -1.0):
        parts.append(ellipsoid((0.72, 0.40, 0.125 * side), (0.045, 0.035, 0.03), nu=16, nv=8))
        parts.append(capsule((0.80, 0.27, 0.07 * side), (0.90, 0.23, 0.015 * side), 0.028, 0.012))
        parts.extend(_antenna(side))
        for x_attach, knee, ankle, foot in _LEGS:
            parts.extend(_leg(x_attach, knee, ankle, foot, side))
    return combine(parts)
