"""The motor-schema behaviours of source 3.4.3, one function each (eq. 3.1-3.12).

Every behaviour returns a desired-motion vector in the robot frame (x ahead, y to the left,
angles counter-clockwise from the heading, REP 103). Vectors are plain (x, y) float tuples:
for 2-vectors that is several times faster than numpy and bit-for-bit deterministic.
An angle `alpha` is always the bearing OF the perceived object, as Figure 3.8 draws it
(docs/design.md#controller).
"""

import math
from typing import Iterable

import numpy as np

Vec2 = tuple[float, float]
ZERO: Vec2 = (0.0, 0.0)


def weighted_sum(*terms: tuple[float, Vec2]) -> Vec2:
    """Sum of gain * vector over (gain, vector) pairs: the motor-schema combination."""
    x = y = 0.0
    for gain, (vx, vy) in terms:
        x += gain * vx
        y += gain * vy
    return (x, y)


def adjust_distance(d: float, alpha: float, d_desired: float, d_camera: float) -> Vec2:
    """Adjust distance (eq. 3.1 with d_expl, eq. 3.5 with d_chain) to an object at (d, alpha).

    Printed, 3.1/3.5 read (d_desired - d) / d_camera * (cos a, sin a), which with alpha the
    object's bearing pushes a robot that is too far and pulls one that is too close - the
    opposite of what the text says. The text wins, so the sign is flipped
    (docs/design.md#deviations):
    attraction when d > d_desired, repulsion when d < d_desired. d, d_desired, d_camera [m].
    """
    k = (d - d_desired) / d_camera
    return (k * math.cos(alpha), k * math.sin(alpha))


def adjust_distance_lost(objects: Iterable[tuple[float, float]], d_lost: float,
                         d_camera: float) -> Vec2:
    """Eq. 3.12: adjust distance to each detected robot, summed; objects are (d [m], alpha).

    Same sign correction as adjust_distance (docs/design.md#deviations): each term attracts
    a robot that
    is farther than d_lost and repels a nearer one.
    """
    x = y = 0.0
    for d, alpha in objects:
        k = (d - d_lost) / d_camera
        x += k * math.cos(alpha)
        y += k * math.sin(alpha)
    return (x, y)


def move_perpendicular(alpha: float) -> Vec2:
    """Eq. 3.2: F_mp = (-sin a, cos a), the object's direction turned by +90 degrees.

    With alpha the bearing of the object this is the direction of clockwise travel around it
    (seen from above): e.g. an object straight ahead (alpha = 0) gives (0, 1), to the left,
    and a robot at world (-1, 0) heading +x that steps to +y moves clockwise around the origin.
    So the formula is used exactly as printed (verified by a kinematic test).
    """
    return (-math.sin(alpha), math.cos(alpha))


#: (cos b_j, sin b_j) of the sensor directions seen so far, by the directions' bytes: every
#: robot has the same 16 sensors, so this holds one entry (bounded in case of odd callers).
_UNIT_VECTORS: dict[tuple, tuple[tuple[float, ...], tuple[float, ...]]] = {}


def _unit_vectors(angles: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """math.cos and math.sin of float64 angles, computed once per set of angles."""
    key = (angles.shape, angles.tobytes())
    found = _UNIT_VECTORS.get(key)
    if found is None:
        if len(_UNIT_VECTORS) >= 64:
            _UNIT_VECTORS.clear()
        values = angles.ravel().tolist()
        found = (tuple(math.cos(b) for b in values), tuple(math.sin(b) for b in values))
        _UNIT_VECTORS[key] = found
    return found


def avoid_collisions(angles: np.ndarray, activations: np.ndarray) -> Vec2:
    """Eq. 3.3: F_ac = -sum_j A_j (cos b_j, sin b_j), repulsion from what the IR sensors feel.

    angles b_j [rad] relative to the heading, activations A_j in [0, 1]. Summed in sensor
    order with the C library's cos and sin (not numpy's dot product, whose order of summation
    and SIMD cosine depend on the CPU): the same bits on every machine, and what the compiled
    control step (_control.c) computes.
    """
    a = np.asarray(activations, dtype=np.float64).ravel().tolist()
    if not any(a):
        return ZERO
    cos_b, sin_b = _unit_vectors(np.asarray(angles, dtype=np.float64))
    x = y = 0.0
    for a_j, cos_j, sin_j in zip(a, cos_b, sin_b):
        x += a_j * cos_j
        y += a_j * sin_j
    return (-x, -y)


def adjust_angle(alpha1: float, alpha2: float) -> Vec2:
    """Eq. 3.6: F_aa = sum of the unit vectors to the previous (alpha1) and next (alpha2) member.

    It vanishes when the two neighbours are opposite each other, i.e. when the chain is
    straight, and otherwise pulls the member towards the line between them.
    """
    return (math.cos(alpha1) + math.cos(alpha2), math.sin(alpha1) + math.sin(alpha2))


def merge(d: float, alpha: float, d_camera: float) -> Vec2:
    """Eq. 3.7: F_me = (d_camera - d) / d_camera * (cos a, sin a), attraction to a same-colour
    member at (d [m], alpha), stronger the closer it is (alpha the object's bearing, as printed).
    """
    k = (d_camera - d) / d_camera
    return (k * math.cos(alpha), k * math.sin(alpha))
