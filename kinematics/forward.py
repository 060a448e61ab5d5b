"""The forward problem: the rigid velocity and acceleration fields from a twist, and the rigid
field nearest to data that are not rigid ("snap to rigid").

* :func:`velocity_field`: ṗ = ȧ + ω × (p − a) (3.49), from ω and one point's velocity;
* :func:`acceleration_field`: p̈ = ä + ω̇ × (p − a) + ω × [ω × (p − a)] (3.85);
* :func:`twist_from_screw`: the twist of a screw axis (direction e, a point b, pitch h) and
  an angular speed: ω = speed·e, and every point of the axis moves with h ω (3.70);
* :func:`snap_to_rigid`: the least-squares rigid field, min Σ‖ṗ_i − v − ω × (p_i − c)‖²,
  whose solution is v = ċ (8.2) and ω from J ω = Σ (p_i − c) × (ṗ_i − ċ) (8.18–8.20, the
  normal equations); with accelerations, min Σ‖p̈_i − a − ω̇ × r_i − ω × (ω × r_i)‖² for that
  ω: a = c̈ (8.21c) and ω̇ from (8.31–8.33). Collinear points leave ω's component along their
  line free: the minimum-norm ω (orthogonal to the line) is taken, which gives the same
  snapped velocities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kinematics.acceleration import omega_dot_robust
from kinematics.errors import CollinearPointsError, InputError
from kinematics.matrices import J_matrix, R_matrix, as_point_array, cross
from kinematics.precision import BETA_COEFF, EPS
from kinematics.velocity import omega_robust, sum_cross


def as_vector(value: object, name: str) -> np.ndarray:
    """A finite 3-vector as a float array; :class:`InputError` naming ``name`` otherwise."""
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected a 3-vector of numbers ({exc})", name) from None
    if x.shape != (3,):
        raise InputError(f"expected a 3-vector, got shape {x.shape}", name)
    if not np.all(np.isfinite(x)):
        k = int(np.argwhere(~np.isfinite(x))[0][0])
        raise InputError(f"expected a finite number, got {x[k]}", f"{name}[{k}]")
    return x


def unit_vector(value: object, name: str, what: str) -> np.ndarray:
    """``value`` as a finite 3-vector (:func:`as_vector`) scaled to length 1; an
    :class:`InputError` naming ``name`` ("expected a nonzero ``what``") for a zero one."""
    d = as_vector(value, name)
    nd = float(np.linalg.norm(d))
    if nd == 0.0:
        raise InputError(f"expected a nonzero {what}", name)
    return d / nd


def _points(x: object, name: str) -> np.ndarray:
    p = as_point_array(x, name, 1)
    if p.ndim != 2:
        raise InputError(f"expected shape (n, 3), got {p.shape}", name)
    return p


@dataclass(frozen=True, slots=True)
class Twist:
    """The velocity field of a rigid body: ω and the velocity of one point (Sect. 3.4)."""

    omega: np.ndarray
    point: np.ndarray
    velocity: np.ndarray
    """ȧ, the velocity of the body point at ``point``."""


def velocity_field(omega: object, point: object, velocity: object, x: object) -> np.ndarray:
    """Velocities of the body points x (n, 3): ȧ + ω × (x − a) (3.49)."""
    w = as_vector(omega, "omega")
    a = as_vector(point, "point")
    v = as_vector(velocity, "velocity")
    p = _points(x, "points")
    return v + cross(np.broadcast_to(w, p.shape), p - a)


def acceleration_field(omega: object, omega_dot: object, point: object, velocity: object,
                       acceleration: object, x: object) -> np.ndarray:
    """Accelerations of the body points x (n, 3): ä + ω̇ × r + ω × (ω × r), r = x − a (3.85).

    ``velocity`` (ȧ) is not needed by (3.85) itself; it is validated so that the five vectors
    of a motion are always given together."""
    w = as_vector(omega, "omega")
    wd = as_vector(omega_dot, "omega_dot")
    a = as_vector(point, "point")
    as_vector(velocity, "velocity")
    acc = as_vector(acceleration, "acceleration")
    p = _points(x, "points")
    r = p - a
    wb = np.broadcast_to(w, p.shape)
    return acc + cross(np.broadcast_to(wd, p.shape), r) + cross(wb, cross(wb, r))


def twist_from_screw(direction: object, point: object, pitch: float,
                     angular_speed: float) -> Twist:
    """The twist of a screw motion (3.70 read backwards): ω = speed·e (e = direction/‖direction‖),
    and the axis point ``point`` moves along the axis with h ω (h = ``pitch``, a length).

    Raises :class:`InputError` for a zero or non-finite direction, or a non-finite pitch or
    speed."""
    e = unit_vector(direction, "direction", "direction for the screw axis")
    b = as_vector(point, "point")
    for name, value in (("pitch", pitch), ("angular_speed", angular_speed)):
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"expected a finite number, got {value!r}", name)
    w = float(angular_speed) * e
    return Twist(omega=w, point=b, velocity=float(pitch) * w)


@dataclass(frozen=True, slots=True)
class RigidSnap:
    """The rigid field nearest to the data (least squares), and what it changes.

    ``velocities`` are ċ + ω × (p_i − c); ``velocity_displacements`` = snapped − given, and
    ``velocity_rms`` = √(Σ‖Δ_i‖²/n). ``velocity_floor`` bounds what round-off alone can
    displace for data rigid to within :data:`~kinematics.precision.DATA_PRECISION`: the
    velocities' own error, ω times the positions' error, and the arithmetic of the fit (see
    :func:`snap_to_rigid`). The acceleration fields are ``None`` when no accelerations were
    given. ``collinear``: ω's component along the points' line was free (minimum norm taken).
    """

    omega: np.ndarray
    centroid: np.ndarray
    centroid_velocity: np.ndarray
    velocities: np.ndarray
    velocity_displacements: np.ndarray
    velocity_rms: float
    velocity_floor: float
    collinear: bool
    omega_dot: np.ndarray | None = None
    centroid_acceleration: np.ndarray | None = None
    accelerations: np.ndarray | None = None
    acceleration_displacements: np.ndarray | None = None
    acceleration_rms: float | None = None
    acceleration_floor: float | None = None


def _min_norm_solve(r: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """J⁺ rhs for (nearly) singular J (collinear or coincident points): the minimum-norm
    least-squares solution."""
    J = J_matrix(R_matrix(np.swapaxes(r, -1, -2)))
    scale = float(np.trace(J))
    if scale == 0.0:
        return np.zeros(3)
    x, *_ = np.linalg.lstsq(J, rhs, rcond=1e-10)
    return np.asarray(x)


def _kappa(r: np.ndarray) -> float:
    """Condition number of J (2-norm), inf when singular."""
    ev = np.linalg.eigvalsh(J_matrix(R_matrix(np.swapaxes(r, -1, -2))))
    return float(ev[-1] / ev[0]) if ev[0] > 0 else math.inf


def snap_to_rigid(points: object, velocities: object,
                  accelerations: object | None = None) -> RigidSnap:
    """The least-squares rigid velocity (and acceleration) field nearest to the data.

    Velocities: minimise Σ‖ṗ_i − v − ω × (p_i − c)‖² over v and ω: v = ċ (8.2), ω from the
    normal equations J ω = Σ (p_i − c) × (ṗ_i − ċ) = 2 vect(Ṗ Pᵀ) (8.18–8.20), i.e.
    :func:`~kinematics.velocity.omega_robust`. Accelerations (with that ω): minimise
    Σ‖p̈_i − a − ω̇ × r_i − ω × (ω × r_i)‖²: a = c̈ (8.21c), ω̇ by (8.31–8.33),
    :func:`~kinematics.acceleration.omega_dot_robust`.

    Round-off floor of the displacements (first order in ε). For data within DATA_PRECISION
    of an exactly rigid field (:mod:`kinematics.precision`), the given velocities are the rigid
    field at the given positions plus η − ω × Δp (η the velocities' error, Δp the positions'),
    and the fit is an orthogonal projection, which cannot lengthen that error: ‖Δ‖_F ≤
    e(v) + ‖ω‖e(p), e(x) = BETA_COEFF·(‖x‖_F + √(3n)·2⁻¹⁰²²) for the rows x. The fit's own
    arithmetic errs in ω by up to ‖J⁻¹‖ times the error of the normal equations ((n + 2)ε of
    ‖P‖(‖v‖ + ‖ω‖‖p‖) in the right-hand side, of ‖J‖ in J), which moves ω × r by at most
    2.5κ(J)(n + 2)ε(‖v‖_F + ‖ω‖‖p‖_F) (‖P‖² = tr J / 2 ≤ 1.5 λ_max); evaluating ċ + ω × r_i
    and the subtraction add (n + 4)ε(√n‖ċ‖ + ‖ω‖‖P‖_F). Accelerations: the same terms with
    ä and (‖ω̇‖ + ‖ω‖²), plus 2‖ω‖‖δω‖‖P‖ for the error δω of ω (‖δω‖‖P‖ ≤ 1.5κ(J) times the
    velocity floor). Collinear points use κ = 1 (the free component does not move the field).
    """
    p = _points(points, "points")
    v = _points(velocities, "velocities")
    n = p.shape[0]
    if v.shape != p.shape:
        raise InputError(f"expected {n} velocities (one per point), got {v.shape[0]}",
                         "velocities")
    a = None
    if accelerations is not None:
        a = _points(accelerations, "accelerations")
        if a.shape != p.shape:
            raise InputError(f"expected {n} accelerations (one per point), got {a.shape[0]}",
                             "accelerations")
    c = p.mean(axis=0)
    cv = v.mean(axis=0)
    r = p - c
    collinear = n < 3
    if not collinear:
        try:
            w = omega_robust(p, v)
        except CollinearPointsError:
            collinear = True
    if collinear:
        w = _min_norm_solve(r, sum_cross(r, v - cv))
    snapped_v = cv + cross(np.broadcast_to(w, r.shape), r)
    dv = snapped_v - v
    tiny = math.sqrt(3 * n) * 2.0**-1022
    norm_p, norm_r = float(np.linalg.norm(p)) + tiny, float(np.linalg.norm(r))
    nw = float(np.linalg.norm(w))
    kappa = 1.0 if collinear else _kappa(r)
    norm_v = float(np.linalg.norm(v)) + tiny
    floor_v = (BETA_COEFF * (norm_v + nw * norm_p)
               + 2.5 * kappa * (n + 2) * EPS * (norm_v + nw * norm_p)
               + (n + 4) * EPS * (math.sqrt(n) * float(np.linalg.norm(cv)) + nw * norm_r))
    out = dict(omega=w, centroid=c, centroid_velocity=cv, velocities=snapped_v,
               velocity_displacements=dv, velocity_rms=float(np.sqrt(np.mean(np.sum(dv * dv, 1)))),
               velocity_floor=floor_v, collinear=collinear)
    if a is not None:
        ca = a.mean(axis=0)
        if collinear:
            wb = np.broadcast_to(w, r.shape)
            w_cols = (a - ca) - cross(wb, cross(wb, r))
            wd = _min_norm_solve(r, sum_cross(r, w_cols))
        else:
            wd = omega_dot_robust(p, a, w)
        wb = np.broadcast_to(w, r.shape)
        snapped_a = ca + cross(np.broadcast_to(wd, r.shape), r) + cross(wb, cross(wb, r))
        da = snapped_a - a
        nwd = float(np.linalg.norm(wd))
        norm_a = float(np.linalg.norm(a)) + tiny
        k_r = nwd + nw * nw  # ‖ω̇ × r + ω × (ω × r)‖ ≤ k_r ‖r‖
        floor_a = (BETA_COEFF * (norm_a + k_r * norm_p)
                   + 2.0 * nw * 1.5 * kappa * floor_v
                   + 2.5 * kappa * (n + 4) * EPS * (norm_a + k_r * norm_p)
                   + (n + 6) * EPS * (math.sqrt(n) * float(np.linalg.norm(ca)) + 2 * k_r * norm_r))
        out.update(omega_dot=wd, centroid_acceleration=ca, accelerations=snapped_a,
                   acceleration_displacements=da,
                   acceleration_rms=float(np.sqrt(np.mean(np.sum(da * da, 1)))),
                   acceleration_floor=floor_a)
    return RigidSnap(**out)


__all__ = ["RigidSnap", "Twist", "acceleration_field", "as_vector", "snap_to_rigid",
           "twist_from_screw", "velocity_field"]
