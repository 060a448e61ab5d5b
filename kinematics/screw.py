"""The instantaneous screw axis (ISA) of a twist (Sect. 3.4, eq. 3.70).

Given ω and the velocity ȧ of one body point A, every body point x has velocity
ȧ + ω × (x − a). The ISA is the line of points whose velocity is parallel to ω; its points
move with the least speed, |pitch|·‖ω‖, and speed grows with distance from it.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import InputError
from kinematics.matrices import cross
from kinematics.results import ScrewAxis


def screw_axis(omega: object, point: object, velocity: object) -> ScrewAxis:
    """ISA of the twist (ω, ȧ at a): direction, point nearest the origin, pitch (eq. 3.70).

    * pitch p = ω·ȧ / ‖ω‖² (a length; ‖ω‖ = 1 is never assumed);
    * the axis point nearest a is a + ω × ȧ / ‖ω‖², and the one nearest the origin is that
      point minus its component along ω;
    * the points of the axis all move with velocity p ω, of magnitude |p|‖ω‖.

    Raises :class:`InputError` when ω = 0: a translation (or rest) has no screw axis.
    """
    w = np.asarray(omega, dtype=float)
    a = np.asarray(point, dtype=float)
    a_dot = np.asarray(velocity, dtype=float)
    for name, x in (("omega", w), ("point", a), ("velocity", a_dot)):
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise InputError("expected a finite 3-vector", name)
    w2 = float(w @ w)
    if w2 == 0.0:
        raise InputError("ω = 0 (pure translation or rest): there is no screw axis", "omega")
    pitch = float(w @ a_dot) / w2
    nearest_a = a + cross(w, a_dot) / w2
    point0 = nearest_a - (nearest_a @ w) / w2 * w
    return ScrewAxis(
        direction=w / np.sqrt(w2),
        point=point0,
        pitch=pitch,
        min_speed=abs(pitch) * float(np.sqrt(w2)),
        axis_velocity=pitch * w,
    )


def point_velocity(omega: np.ndarray, point: np.ndarray, velocity: np.ndarray,
                   x: np.ndarray) -> np.ndarray:
    """Velocity of body point(s) x: ȧ + ω × (x − a) (eq. 3.49). Broadcasts over x (..., 3)."""
    return velocity + cross(omega, np.asarray(x, dtype=float) - point)
