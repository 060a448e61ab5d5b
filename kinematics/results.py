"""Result types of the analysis (frozen dataclasses); :func:`kinematics.analyze` builds them.

The app and the command line both call :func:`analyze`; neither does any math of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from kinematics.bodyset import MinSpeedSet


class NoteCode(StrEnum):
    """What a :class:`Note` is about: the app and the command line act on the code, never on
    the sentence."""

    COINCIDENT = "coincident"
    """The points coincide: J = O, ω not determined."""
    COLLINEAR = "collinear"
    """The points are collinear: J singular, ω's component along their line is free."""
    NEARLY_COLLINEAR = "nearly_collinear"
    """ω is computed but poorly determined."""
    AT_REST = "at_rest"
    """Every velocity is zero: no screw axis."""
    TRANSLATION = "translation"
    """ω = 0, a pure translation: no screw axis."""
    FIT_TRANSLATION = "fit_translation"
    """Incompatible data whose best rigid fit has ω = 0."""
    VELOCITY_INCOMPATIBLE = "velocity_incompatible"
    LEAST_SQUARES = "least_squares"
    """n > 3 compatible points: ω is the least-squares estimate (and fits exactly)."""
    ACCELERATION_INCOMPATIBLE = "acceleration_incompatible"
    TRACE_NEARLY_SINGULAR = "trace_nearly_singular"
    TRACE_SINGULAR = "trace_singular"
    """D singular although the points are not collinear (8.12)."""
    SPHERICAL_INCOMPATIBLE = "spherical_incompatible"
    VELOCITY_ROUND_OFF = "velocity_round_off"
    """The velocity test's round-off floor exceeds the tolerance: the data's own precision,
    not ``tol``, limits what the test can detect (fast translation or far from the origin)."""
    ACCELERATION_ROUND_OFF = "acceleration_round_off"
    """The same for the acceleration test (8.28)."""
    SPHERICAL_ROUND_OFF = "spherical_round_off"
    """The same for the spherical-motion test (Exercise 8.6)."""
    PURE_COUPLE = "pure_couple"
    """Wrench: all moments equal, f = 0, no line of action."""
    FIT_COUPLE = "fit_couple"
    """Wrench: incompatible moments whose best fit has f = 0."""
    MOMENTS_INCOMPATIBLE = "moments_incompatible"
    """Wrench: the moments do not come from a single wrench."""
    MOMENTS_ROUND_OFF = "moments_round_off"
    """Wrench: the moments' own precision limits the compatibility test (cf. VELOCITY_ROUND_OFF)."""


@dataclass(frozen=True, slots=True)
class Note:
    """A warning or remark of an analysis: a machine-readable ``code`` and the sentence a
    student reads (``str(note)`` is the sentence)."""

    code: NoteCode
    text: str

    def __str__(self) -> str:
        return self.text


class PairCheck(NamedTuple):
    """Rigidity of one pair of points (Example 8.2.1 a/b reasoning).

    ``along_i`` / ``along_j`` are the components of the two points' velocities (or
    accelerations) along the unit vector from P_i to P_j. For velocities a rigid body needs
    them equal; for accelerations it needs ``along_j - along_i == required``, with
    ``required = -‖ṗ_j − ṗ_i‖² / ‖p_j − p_i‖``. ``difference`` is the component of the
    difference itself along the line, u·(ṗ_j − ṗ_i) (or u·(p̈_j − p̈_i)), computed from the
    difference (accurate even where the two components are large and nearly equal).
    ``mismatch`` = |difference − required| divided by the data's own scale (the rms relative
    speed, or the analogue for accelerations: dimensionless); ``round_off_floor`` is what the
    data's precision cannot resolve, on the same scale; ``agrees`` is
    ``mismatch <= max(tolerance, round_off_floor)``.
    """

    i: int
    j: int
    along_i: float
    along_j: float
    required: float
    mismatch: float
    agrees: bool
    difference: float = 0.0
    round_off_floor: float = 0.0


@dataclass(frozen=True, slots=True)
class Compatibility:
    """Verdict of a compatibility test (Thm 8.2.2 / eq. 8.28) with its diagnosis."""

    compatible: bool
    residual: float
    """Dimensionless: ‖PᵀṖ + ṖᵀP‖_F / (2‖P‖_F‖Ṗ‖_F) (8.15), or the analogue of (8.28)."""
    conditions: np.ndarray
    """The n×n matrix of (8.15) / (8.28), divided by the same scale."""
    trace_residual: float
    """Dimensionless |tr(PṖᵀ)| (8.16) or |tr(PP̈ᵀ + ṖṖᵀ)| (8.29): necessary, not sufficient."""
    null_space_residual: float | None
    """‖Ṗᵀω‖ / (‖Ṗ‖‖ω‖) (Thm 8.2.1) or ‖Wᵀω̇‖ / (‖W‖‖ω̇‖) (Thm 8.3.1); None without ω."""
    pairs: tuple[PairCheck, ...]
    mismatched_pairs: tuple[PairCheck, ...]
    tolerance: float
    messages: tuple[str, ...]
    """One plain-words sentence per failing pair (empty when compatible)."""
    round_off_floor: float = 0.0
    """The residual the data's own precision cannot resolve (:mod:`kinematics.precision`),
    in [0, 1]; the verdict is ``residual <= max(tolerance, round_off_floor)``. 1 means the data
    permit no verdict."""


@dataclass(frozen=True, slots=True)
class TraceForm:
    """The trace formulation D ω = vect(Ṗ) (8.9–8.12) and D ω̇ = vect(W) (8.26–8.27).

    Only defined for exactly three points (``rcond`` is None otherwise). ``singular`` is
    judged scale-free by the reciprocal condition number ``rcond`` of D, against
    max(TRACE_SINGULAR_TOL, the round-off floor of rcond for these positions).
    """

    applicable: bool
    singular: bool
    rcond: float | None
    reason: str | None
    omega: np.ndarray | None
    omega_dot: np.ndarray | None


@dataclass(frozen=True, slots=True)
class ScrewAxis:
    """Instantaneous screw axis (Sect. 3.4, eq. 3.70), from ω and the centroid's velocity."""

    direction: np.ndarray
    """Unit vector ω/‖ω‖."""
    point: np.ndarray
    """The point of the axis nearest the origin."""
    pitch: float
    """ω·ċ / ‖ω‖² (a length)."""
    min_speed: float
    """|pitch|·‖ω‖: the speed of the points on the axis."""
    axis_velocity: np.ndarray
    """pitch·ω: the velocity of every point of the axis."""


@dataclass(frozen=True, slots=True)
class Analysis:
    """Everything the chapter computes from one set of point data."""

    n_points: int
    points: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray | None
    centroid: np.ndarray
    centroid_velocity: np.ndarray
    centroid_acceleration: np.ndarray | None
    collinear: bool
    """Points collinear or coincident: J singular, ω not determined."""
    omega: np.ndarray | None
    """Robust form (8.20); the least-squares rigid fit when n > 3 or the data are incompatible."""
    omega_is_fit: bool
    """True when ``omega`` is only the best rigid fit (velocity data incompatible)."""
    omega_zero: bool
    """ω = 0 to within tolerance: pure translation or rest, no screw axis."""
    velocity: Compatibility
    trace_form: TraceForm
    screw_axis: ScrewAxis | None
    min_speed_set: MinSpeedSet | None
    omega_dot: np.ndarray | None
    """Robust form (8.33); None without accelerations or when ω is undetermined."""
    acceleration: Compatibility | None
    fixed_point: np.ndarray | None
    """Spherical motion (Exercise 8.6): the point held fixed, if one was given."""
    spherical: Compatibility | None
    """Compatibility with the fixed point (Exercise 8.6), if one was given."""
    tolerance: float
    warnings: tuple[Note, ...] = field(default=())

    def note(self, *codes: NoteCode) -> Note | None:
        """The first warning with one of ``codes``, or None."""
        return next((w for w in self.warnings if w.code in codes), None)
