"""The motion to play (scenes.player): the loop's track from an analysis, and its clock.

No viser: a track is poses of :mod:`kinematics.motion`, a player is arithmetic on times.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinematics import analyze
from scenes.player import LOOP_SECONDS, SAMPLES, Player, Refusal, Track, track_of
from scenes.presets import load_presets
from scenes.state import state_from_preset

PRESETS = load_presets()


def _analysis(pid: str):
    s = state_from_preset(PRESETS[pid])
    return analyze(s.points(), s.array("velocities"), s.array("accelerations"))


def _track(pid: str, **kw) -> Track:
    track = track_of(_analysis(pid), 1.0, **kw)
    assert isinstance(track, Track), track
    return track


def test_example_8_3_1_loops_one_turn_and_its_points_come_back() -> None:
    a = _analysis("example-8.3.1")
    track = _track("example-8.3.1", with_accelerations=False)
    assert track.kind == "turn" and not track.varying
    assert track.span == pytest.approx(2 * math.pi / np.linalg.norm(a.omega))
    assert track.paths.shape == (SAMPLES, a.n_points, 3)
    assert np.allclose(track.paths[0], a.points, atol=1e-12)
    # after one turn about a screw axis every point has slid pitch × 2π along it
    axis = a.screw_axis
    assert axis is not None
    slide = axis.pitch * 2 * math.pi * axis.direction
    assert np.allclose(track.paths[-1], a.points + slide, atol=1e-9)
    # and each point stays at its distance from the (fixed) axis
    e, b = axis.direction, axis.point
    def dist(x: np.ndarray) -> np.ndarray:
        r = x - b
        return np.linalg.norm(r - np.outer(r @ e, e), axis=-1)
    for k in (0, SAMPLES // 3, SAMPLES - 1):
        assert np.allclose(dist(track.paths[k]), dist(a.points), atol=1e-9)


def test_the_velocity_along_the_track_at_t0_is_the_data() -> None:
    a = _analysis("example-8.3.1")
    track = _track("example-8.3.1", with_accelerations=False)
    h = track.times[1]
    finite_difference = (track.paths[1] - track.paths[0]) / h
    assert np.allclose(finite_difference, a.velocities, atol=5 * h * np.abs(a.velocities).max())


def test_with_accelerations_the_axis_moves() -> None:
    a = _analysis("example-8.3.1")
    assert a.omega_dot is not None and np.linalg.norm(a.omega_dot) > 0
    track = _track("example-8.3.1", with_accelerations=True)
    assert track.varying and track.capped  # ‖ω‖/‖ω̇‖ = 0.866 s, less than a turn (7.26 s)
    assert track.span == pytest.approx(np.linalg.norm(a.omega) / np.linalg.norm(a.omega_dot))
    assert np.allclose(track.axis_directions[0], a.screw_axis.direction, atol=1e-9)
    assert not np.allclose(track.axis_directions[-1], track.axis_directions[0], atol=1e-3)


def test_incompatible_data_have_no_motion_to_play() -> None:
    assert track_of(_analysis("example-8.2.1a"), 1.0) is Refusal.NOT_RIGID


def test_a_body_at_rest_has_nothing_to_play() -> None:
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert track_of(analyze(p, np.zeros((3, 3))), 1.0) is Refusal.AT_REST


def test_a_translation_slides_two_body_sizes() -> None:
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    v = np.tile([0.0, 0.5, 0.0], (3, 1))
    track = track_of(analyze(p, v), 2.0)
    assert isinstance(track, Track) and track.kind == "slide"
    assert np.allclose(track.paths[-1] - track.paths[0], [0, 4.0, 0])


def test_collinear_points_leave_omega_undetermined() -> None:
    p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    v = np.array([[0.0, 0, 0], [0, 1, 0], [0, 2, 0]])
    assert track_of(analyze(p, v), 1.0) is Refusal.UNDETERMINED


def test_the_clock_loops_pauses_and_changes_speed_without_a_jump() -> None:
    track = _track("example-8.3.1", with_accelerations=False)
    span = track.span
    player = Player(track, now=100.0)
    assert player.time(105.0) == 0.0  # not playing yet
    player.play(100.0)
    assert player.time(100.0 + LOOP_SECONDS / 4) == pytest.approx(span / 4)
    assert player.time(100.0 + 1.25 * LOOP_SECONDS) == pytest.approx(span / 4)  # looped
    player.pause(102.0)
    t = player.time(102.0)
    assert player.time(110.0) == t and player.index(110.0) == player.index(102.0)
    player.play(110.0)
    player.set_speed(2.0, 111.0)
    before = player.time(111.0)
    assert player.time(111.0 + 1.0) == pytest.approx(before + 2 * span / LOOP_SECONDS)
    player.rewind(120.0)
    assert player.time(120.0) == 0.0 and player.index(120.0) == 0
    assert 0 <= player.index(120.0 + 7.99 * LOOP_SECONDS) < SAMPLES
