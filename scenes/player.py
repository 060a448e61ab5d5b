"""Playing the instantaneous motion: the track of one loop, and the clock that walks it.

"Play" animates what the data say at this instant: the body turns about the screw axis and
slides along it (a constant twist, :func:`kinematics.motion.screw_motion`'s closed form, through
:func:`kinematics.motion.poses`), or — with accelerations given and compatible — the motion
whose twist varies as ω̇ and the centroid's acceleration say, so the axis moves
(:func:`kinematics.motion.axes_at`).

:func:`track_of` precomputes one loop of that motion (:func:`kinematics.motion.loop_span`: one
turn, or two body sizes of travel) at :data:`SAMPLES` instants: poses, the paths of the points
and the axis at each instant. :class:`Player` is the clock: which instant to show at a given
wall-clock time, at a chosen speed, paused or playing, looping. Neither draws anything
(:mod:`scenes.motion_view` does) nor knows viser.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from kinematics.errors import KinematicsError
from kinematics.motion import Motion, axes_at, loop_span, motion, poses
from kinematics.results import Analysis

SAMPLES = 361
"""Instants of one loop precomputed (a tick shows the nearest: at ×1 a loop lasts
:data:`LOOP_SECONDS`, about 160 ticks)."""
LOOP_SECONDS = 8.0
"""Wall-clock seconds one loop lasts at speed ×1."""
TICK_HZ = 20.0
"""Frames per second sent while playing (a few in-place node changes each)."""
SPEEDS: dict[str, float] = {"×¼": 0.25, "×½": 0.5, "×1": 1.0, "×2": 2.0, "×4": 4.0}
"""The speed choices (how many loops per :data:`LOOP_SECONDS`)."""


class Refusal(Enum):
    """Why there is no motion to play."""

    NO_RESULT = "no result"
    NOT_RIGID = "not rigid"
    UNDETERMINED = "undetermined"
    AT_REST = "at rest"


REFUSALS: dict[Refusal, str] = {
    Refusal.NO_RESULT: "the data have no result to play (see the message above)",
    Refusal.NOT_RIGID: "the velocities are not those of a rigid body (no rigid motion has "
                       "them): make the data compatible first",
    Refusal.UNDETERMINED: "the points are collinear: ω about their line is not determined",
    Refusal.AT_REST: "every point is at rest: nothing moves",
}


@dataclass(frozen=True)
class Track:
    """One loop of the motion, precomputed at :data:`SAMPLES` instants."""

    span: float
    """Motion time of one loop (the data's time unit)."""
    times: np.ndarray
    """(S,) from 0 to ``span``."""
    rotations: np.ndarray
    """(S, 3, 3): the body point at x (t = 0) is at Q x + d."""
    translations: np.ndarray
    """(S, 3) d."""
    paths: np.ndarray
    """(S, n, 3) the data's points along the loop."""
    axis_points: np.ndarray
    """(S, 3) the instantaneous screw axis's point nearest the origin at each instant."""
    axis_directions: np.ndarray
    """(S, 3) its unit direction (0 where ``turning`` is False)."""
    turning: np.ndarray
    """(S,) bool: ω(t) ≠ 0 (else a translation at that instant: no axis)."""
    varying: bool
    """The twist varies (accelerations given): the axis moves."""
    kind: str
    """"turn" (the body turns) or "slide" (a translation)."""
    capped: bool
    """The loop is shorter than one turn: ω would change by more than its own size within
    a turn (:func:`kinematics.motion.loop_span`)."""
    motion: Motion | None = None
    """The motion the loop integrates (for checks along it, Exercise 8.9)."""


def track_of(analysis: Analysis | None, size: float, *,
             with_accelerations: bool = True) -> Track | Refusal:
    """The loop to play for ``analysis`` (its ω, centroid and centroid velocity; with
    ``with_accelerations`` and compatible accelerations, ω̇ and the centroid's acceleration
    too), for a body of size ``size``; or why there is none."""
    a = analysis
    if a is None:
        return Refusal.NO_RESULT
    if a.collinear or a.omega is None:
        return Refusal.UNDETERMINED
    if a.omega_is_fit or not a.velocity.compatible:
        return Refusal.NOT_RIGID
    omega = np.zeros(3) if a.omega_zero else a.omega
    accelerated = (with_accelerations and a.omega_dot is not None
                   and a.centroid_acceleration is not None and a.acceleration is not None
                   and a.acceleration.compatible)
    try:
        m = (motion(omega, a.centroid, a.centroid_velocity, a.omega_dot,
                    a.centroid_acceleration) if accelerated
             else motion(omega, a.centroid, a.centroid_velocity))
        span = loop_span(m, size)
        nw = float(np.linalg.norm(omega))
        if span is None:
            return Refusal.AT_REST
        times = np.linspace(0.0, span, SAMPLES)
        p = poses(m, times)
        axis_points, axis_directions, turning = axes_at(m, times)
    except KinematicsError:
        return Refusal.NO_RESULT
    return Track(span, times, p.rotations, p.translations, p.apply(a.points),
                 axis_points, axis_directions, turning, not m.constant_twist,
                 "turn" if nw > 0.0 else "slide", nw > 0.0 and span * nw < 2 * math.pi * 0.999,
                 m)


class Player:
    """The clock of a playing track: motion time from wall-clock time, at a speed, looping.

    All times are passed in (``now``, seconds of a monotonic clock), so it is deterministic.
    """

    def __init__(self, track: Track, now: float, *, speed: float = 1.0) -> None:
        self.track = track
        self.speed = speed
        self.playing = False
        self._origin = 0.0
        """Motion time at ``_since`` (or the paused time)."""
        self._since = now

    @property
    def rate(self) -> float:
        """Motion time per wall-clock second."""
        return self.track.span / LOOP_SECONDS * self.speed

    def time(self, now: float) -> float:
        """Motion time shown at ``now``, in [0, span)."""
        t = self._origin + (now - self._since) * self.rate if self.playing else self._origin
        span = self.track.span
        return t - span * math.floor(t / span) if span > 0 else 0.0

    def index(self, now: float) -> int:
        """The precomputed instant nearest :meth:`time`."""
        t = self.time(now)
        return min(len(self.track.times) - 1, round(t / self.track.span * (SAMPLES - 1)))

    def play(self, now: float) -> None:
        if not self.playing:
            self._since = now
            self.playing = True

    def pause(self, now: float) -> None:
        if self.playing:
            self._origin = self.time(now)
            self.playing = False

    def rewind(self, now: float) -> None:
        self._origin, self._since = 0.0, now

    def set_speed(self, speed: float, now: float) -> None:
        self._origin, self._since = self.time(now), now
        self.speed = speed
