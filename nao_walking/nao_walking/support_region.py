"""The double-support ZMP rectangle: the largest rectangle along the line between the two sole
centres that lies inside the convex hull of the two soles.

The QP preview controller constrains the ZMP to one oriented rectangle per sample. In single
support that is the stance sole; in double support it should be the convex hull of both
soles, but a hull is not a rectangle. This module finds the rectangle aligned with the axis
from the right sole centre to the left one, centred between them, of half length A and half
width B, that fits in the hull.

Geometry, in axis coordinates (u along the axis, v across it, origin midway, the sole centres
at u = -D/2 (right) and u = +D/2 (left)): for a sole rectangle R centred at the origin, let
h(v) be the largest u of R's chord at lateral offset v. The hull holds the segment from the
right sole's chord to the left one's, so at offset v it reaches from ``-D/2 - h_R(-v)`` (R is
centrally symmetric) to ``D/2 + h_L(v)``. The rectangle fits iff for every |v| <= B

    A <= D/2 + min(h_R(-v), h_L(v)),

and since h is concave (R is convex) the minimum over [-B, B] is at v = +-B:
``A(B) = D/2 + min(h_R(+-B), h_L(+-B))``. Among the B on a grid up to the narrower chord
limit, the one with the largest area A B wins, with A >= D/2 (the segment between the sole
centres, which the reference ZMP follows, stays inside). For side-by-side parallel feet this
is the rectangle D/2 + half width long and a half sole length wide.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from nao_walking.footsteps import FootPose, sole_center, sole_half_extent

GRID = 24  # candidate half widths B between 0 and the chord limit
EPS = 1e-12  # m: rounding allowance at a chord's ends (the limit itself has a chord)
MIN_EXTENT = 1e-3  # m: the smallest half extent handed to the QP


def chord_end(half: tuple[float, float], psi: float, v: float) -> float | None:
    """Largest u with (u, v) inside the rectangle of half extents ``half`` = (hx, hy) [m]
    centred at the origin, its x axis at angle ``psi`` [rad] from the u axis (None: the line
    at offset v misses it).

    A point (u, v) has rectangle coordinates x = u cos psi + v sin psi,
    y = -u sin psi + v cos psi; each of |x| <= hx, |y| <= hy bounds u to an interval.
    """
    c, s = math.cos(psi), math.sin(psi)
    lo, hi = -math.inf, math.inf
    for gain, offset, limit in ((c, s * v, half[0]), (-s, c * v, half[1])):
        if abs(gain) < 1e-12:
            if abs(offset) > limit + EPS:
                return None
            continue
        a, b = (-limit - offset) / gain, (limit - offset) / gain
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return hi if lo <= hi + EPS else None


def chord_limit(half: tuple[float, float], psi: float) -> float:
    """Largest |v| at which the rotated rectangle still has a chord [m]."""
    return abs(half[0] * math.sin(psi)) + abs(half[1] * math.cos(psi))


@lru_cache(maxsize=256)  # the controller asks for the same few stances at every tick
def double_support_region(left: FootPose, right: FootPose, margin: float
                          ) -> tuple[tuple[float, float], float, tuple[float, float]]:
    """(centre (x, y) [m], yaw [rad], half extent (A, B) [m]) of the double-support rectangle
    of the soles at ``left`` and ``right``, each shrunk by ``margin`` [m] (module docstring)."""
    a = left.transform(sole_center("l"))
    b = right.transform(sole_center("r"))
    axis = a - b
    distance = float(np.linalg.norm(axis))
    angle = math.atan2(axis[1], axis[0]) if distance > 1e-9 else left.yaw + math.pi / 2
    sole = sole_half_extent() - margin
    half = (max(float(sole[0]), MIN_EXTENT), max(float(sole[1]), MIN_EXTENT))
    psi_l, psi_r = left.yaw - angle, right.yaw - angle
    limit = min(chord_limit(half, psi_l), chord_limit(half, psi_r))
    best = (0.0, distance / 2.0, MIN_EXTENT)  # (area, A, B)
    for k in range(1, GRID + 1):
        width = limit * k / GRID
        ends = [chord_end(half, psi, v) for psi in (psi_l, psi_r) for v in (width, -width)]
        if any(e is None for e in ends):
            continue
        reach = min(ends)
        if reach < 0.0:  # A < D/2: the sole centres would fall outside
            continue
        length = distance / 2.0 + reach
        if length * width > best[0]:
            best = (length * width, length, width)
    _, length, width = best
    center = 0.5 * (a + b)
    return ((float(center[0]), float(center[1])), angle,
            (max(length, MIN_EXTENT), max(width, MIN_EXTENT)))
