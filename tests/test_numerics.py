"""The core at its numerical edges: round-off floors, extreme magnitudes, the pair diagnosis.

Exactly rigid data are made with ``fractions.Fraction`` and rounded once to float64
(tests/rigid.py, ``exact_rigid_motion``): the rounding is then the only error, and the
analysis must call them compatible whatever their speed, distance from the origin and scale.

Accuracy bound for ω (first order, worst case). Rounded data are an exactly rigid motion of
the same ω plus velocity errors η_i = δṗ_i − ω × δp_i, ‖η‖_F ≤ u(‖ṗ‖_F + ‖ω‖‖p‖_F)
(u = 2⁻⁵³), so the least-squares ω (8.20) is off by ‖J⁻¹‖₂‖P‖_F‖η‖_F. Rounding the offsets
(u relative each) adds as much again; forming J and Σ r_i × ṙ_i (n-term sums, ‖ṙ‖ ≤ ‖ω‖‖r‖)
and the adjugate solve (J's two largest eigenvalues are within a factor 2, so the error is
O(n u κ(J)) with κ(J) ≤ 2‖P‖²‖J⁻¹‖₂ ≤ 2‖P‖‖p‖‖J⁻¹‖₂) add (4n + 14)u‖J⁻¹‖₂‖P‖‖p‖‖ω‖ at
most. Hence ‖δω‖/‖ω‖ ≤ (4n + 16)·u·‖J⁻¹‖₂‖P‖_F(‖p‖_F + ‖ṗ‖_F/‖ω‖). ω̇ (8.33) likewise, with
the acceleration errors ξ_i = δp̈_i − ω̇ × δp_i − ω × (ω × δp_i) and the error of ω entering
through Ω²P (‖δ(Ω²r)‖ ≤ 4‖ω‖‖δω‖‖r‖).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from kinematics import (
    InputError,
    acceleration_compatibility_residual,
    acceleration_round_off_floor,
    analyze,
    analyze_wrench,
    omega_dot_robust,
    omega_dot_trace,
    omega_robust,
    omega_trace,
    velocity_compatibility_residual,
    velocity_round_off_floor,
)
from kinematics.report import analysis_to_json, json_text
from kinematics.results import Analysis, NoteCode
from kinematics.velocity import collinearity
from tests.rigid import exact_rigid_motion

U = 2.0**-53
seeds = st.integers(0, 2**32 - 1)
sizes = st.integers(3, 8)
log_speed = st.floats(0, 8)  # translation speed / relative speeds, as a power of 10
log_distance = st.floats(0, 8)  # distance from the origin / body size, as a power of 10
scale_k = st.integers(-150, 150)  # every datum times 10^k


def assert_all_finite(x: object, path: str = "analysis") -> None:
    """Every number reported anywhere in a result (dataclasses, tuples, arrays) is finite."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        for f in dataclasses.fields(x):
            assert_all_finite(getattr(x, f.name), f"{path}.{f.name}")
    elif isinstance(x, tuple):
        for k, item in enumerate(x):
            assert_all_finite(item, f"{path}[{k}]")
    elif isinstance(x, np.ndarray):
        assert np.all(np.isfinite(x)), f"{path} has {x}"
    elif isinstance(x, float):
        assert math.isfinite(x), f"{path} is {x}"
    elif isinstance(x, str):
        words = set(x.lower().replace("(", " ").replace(")", " ").replace(",", " ").split())
        assert not words & {"nan", "inf", "-inf"}, f"{path} says {x!r}"


def conditioning(m) -> tuple[float, float, float]:
    """‖J⁻¹‖₂‖P‖_F, ‖p‖_F, ‖P‖_F of the exact data. The bounds below combine them scale-free:
    pass the motion made with ``scale_exponent=0``."""
    p = np.array([[float(x) for x in row] for row in m.exact_points])
    P = p - p.mean(axis=0)
    R = P.T @ P
    J = np.trace(R) * np.eye(3) - R
    return float(np.linalg.norm(P) / np.linalg.eigvalsh(J)[0]), float(np.linalg.norm(p)), \
        float(np.linalg.norm(P))


def omega_bound(m, n: int) -> float:
    """The relative error bound of ω from the module docs."""
    jp, norm_p, _ = conditioning(m)
    v = np.array([[float(x) for x in row] for row in m.exact_velocities])
    return (4 * n + 16) * U * jp * (norm_p + np.linalg.norm(v) / np.linalg.norm(m.omega))


def omega_dot_bound(m, n: int) -> float:
    """The relative error bound of ω̇: acceleration errors plus ω's error through Ω²P."""
    jp, norm_p, norm_P = conditioning(m)
    a = np.array([[float(x) for x in row] for row in m.exact_accelerations])
    w, wd = m.omega, m.omega_dot
    d_omega = omega_bound(m, n) * np.linalg.norm(w)
    return ((4 * n + 16) * U * jp * (np.linalg.norm(a) + (np.linalg.norm(wd) + w @ w) * norm_p)
            + 4 * jp * norm_P * np.linalg.norm(w) * d_omega) / np.linalg.norm(wd)


def rel_err(x: np.ndarray, exact: np.ndarray) -> float:
    """‖x − exact‖/‖exact‖, computed without overflow for vectors near 1e±308."""
    s = float(np.abs(exact).max())
    return float(np.linalg.norm(x / s - exact / s) / np.linalg.norm(exact / s))


# ----------------------------------------------------------------- exactly rigid float data


@settings(max_examples=150, deadline=None)
@given(seed=seeds, n=sizes, t=log_speed, d=log_distance, k=scale_k, ta=log_speed)
def test_exactly_rigid_data_are_compatible_at_any_speed_distance_and_scale(seed, n, t, d, k, ta):
    shape = {"translation": 10**t, "distance": 10**d, "accel_translation": 10**ta}
    m = exact_rigid_motion(seed, n, scale_exponent=k, **shape)
    m0 = exact_rigid_motion(seed, n, **shape)  # the same motion unscaled, for the bounds
    a = analyze(m.points, m.velocities, m.accelerations)
    assert a.velocity.compatible and a.acceleration.compatible
    assert not a.omega_zero and not a.collinear and a.screw_axis is not None
    assert all(pc.agrees for pc in a.velocity.pairs + a.acceleration.pairs)
    assert rel_err(a.omega, m.omega) <= omega_bound(m0, n)
    assert rel_err(a.omega_dot, m.omega_dot) <= omega_dot_bound(m0, n)
    assert_all_finite(a)
    json_text(analysis_to_json(a))


@settings(max_examples=100, deadline=None)
@given(seed=seeds, n=sizes, t=log_speed, d=log_distance, k=scale_k)
def test_the_floor_is_scale_free_and_tight_for_correctly_rounded_data(seed, n, t, d, k):
    """Correctly rounded data are within ε/2 of exact, and forming the offsets and the residual
    adds at most ~3ε more (fsum centroid, one rounding per offset, the dot products); the floor
    allows 17.5ε (16ε of data, 1.5ε of centring): residuals stay below a quarter of it. And
    the floor is the same whatever power of 10 scales the data."""
    m = exact_rigid_motion(seed, n, translation=10**t, distance=10**d, scale_exponent=k)
    m0 = exact_rigid_motion(seed, n, translation=10**t, distance=10**d)
    a = analyze(m.points, m.velocities, m.accelerations, tol=1e-300)
    b = analyze(m0.points, m0.velocities, m0.accelerations, tol=1e-300)
    for comp in (a.velocity, a.acceleration):
        assert comp.residual <= comp.round_off_floor / 4
    assert a.velocity.round_off_floor == pytest.approx(b.velocity.round_off_floor, rel=1e-9)
    assert a.acceleration.round_off_floor == pytest.approx(b.acceleration.round_off_floor,
                                                           rel=1e-9)


def _strain_along_pair(m, i: int, j: int, size: float) -> np.ndarray:
    """Velocities plus the strain-rate field s e eᵀ (p − c), e along P_iP_j: a stretching, not
    rigid (it changes |P_iP_j| at the rate s|P_iP_j|); s is chosen so that its own residual
    (8.15) is ``size`` (exact arithmetic, one rounding)."""
    from fractions import Fraction

    p = m.points
    P = p - p.mean(axis=0)
    Pd = m.velocities - m.velocities.mean(axis=0)
    e = (p[j] - p[i]) / np.linalg.norm(p[j] - p[i])
    s = size * np.linalg.norm(P) * np.linalg.norm(Pd) / np.linalg.norm(P @ e) ** 2
    c = [sum(row[q] for row in m.exact_points) / len(p) for q in range(3)]
    ef, sf = [Fraction(float(x)) for x in e], Fraction(s)
    out = []
    for pe, ve in zip(m.exact_points, m.exact_velocities):
        along = sf * sum(ef[q] * (pe[q] - c[q]) for q in range(3))
        out.append([float(ve[q] + along * ef[q]) for q in range(3)])
    return np.array(out)


def longest_pair(p: np.ndarray) -> tuple[int, int]:
    """The pair farthest apart: |P_iP_j| ≥ ‖P‖_F √(2/(n − 1)) (Σ_{i<j} |P_iP_j|² = n‖P‖_F²)."""
    n = len(p)
    return max(((i, j) for i in range(n) for j in range(i + 1, n)),
               key=lambda ij: float(np.linalg.norm(p[ij[1]] - p[ij[0]])))


@settings(max_examples=120, deadline=None)
@given(seed=seeds, n=sizes, t=log_speed, d=log_distance, k=scale_k,
       tol=st.sampled_from([1e-300, 1e-9]))
def test_a_strain_1000_times_the_threshold_is_flagged_on_the_stretched_pair(seed, n, t, d, k,
                                                                           tol):
    """The strain stretches its pair P_iP_j at s|P_iP_j|: on the scale of the rms relative speed
    that is ≥ 1000·√(2n/(n − 1)) × the threshold, far beyond the pair's own floor (≤ ~3n ×
    the global one for the longest pair), so the pair is named."""
    m = exact_rigid_motion(seed, n, translation=10**t, distance=10**d, scale_exponent=k)
    rigid = analyze(m.points, m.velocities, tol=tol)
    threshold = max(tol, rigid.velocity.round_off_floor)
    assume(1e3 * threshold < 0.1)  # a residual cannot exceed 1
    i, j = longest_pair(m.points)
    a = analyze(m.points, _strain_along_pair(m, i, j, 1e3 * threshold), tol=tol)
    assert not a.velocity.compatible and a.omega_is_fit
    assert a.velocity.residual > 100 * threshold
    assert (i, j) in {(pc.i, pc.j) for pc in a.velocity.mismatched_pairs}
    assert a.note(NoteCode.VELOCITY_INCOMPATIBLE) is not None


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes, t=log_speed, d=log_distance)
@example(seed=5326566, n=7, t=6.5, d=6.0625)
def test_millimetres_and_metres_give_the_same_verdicts_and_floors(seed, n, t, d) -> None:
    m = exact_rigid_motion(seed, n, translation=10**t, distance=10**d)
    mm = exact_rigid_motion(seed, n, translation=10**t, distance=10**d, scale_exponent=3)
    a, b = analyze(m.points, m.velocities, m.accelerations), \
        analyze(mm.points, mm.velocities, mm.accelerations)
    assert a.velocity.compatible and b.velocity.compatible
    assert a.acceleration.compatible and b.acceleration.compatible
    assert b.velocity.round_off_floor == pytest.approx(a.velocity.round_off_floor, rel=1e-9)
    threshold = max(a.velocity.tolerance, a.velocity.round_off_floor)
    assume(1e3 * threshold < 0.1)
    bad_m = _strain_along_pair(m, 0, 1, 1e3 * threshold)
    bad_mm = _strain_along_pair(mm, 0, 1, 1e3 * threshold)
    a, b = analyze(m.points, bad_m), analyze(mm.points, bad_mm)
    assert not a.velocity.compatible and not b.velocity.compatible
    # Same verdict for every pair, except a pair whose mismatch lies on its own threshold to
    # within round-off (the strain on P1 strains every pair with P1: one may land there, e.g.
    # seed 5326566, n 7: mismatch 1.5313e-8 in m, 1.5364e-8 in mm, floor 1.5320e-8): no
    # precision decides that one, so it may go either way, and only it.
    for pa, pb in zip(a.velocity.pairs, b.velocity.pairs, strict=True):
        if pa.agrees != pb.agrees:
            edge = max(pa.round_off_floor, a.velocity.tolerance)
            assert abs(pa.mismatch - edge) <= edge / 4 and abs(pb.mismatch - edge) <= edge / 4, \
                (pa, pb)
    assert (0, 1) in {(pc.i, pc.j) for pc in a.velocity.mismatched_pairs}
    assert (0, 1) in {(pc.i, pc.j) for pc in b.velocity.mismatched_pairs}
    # both are within floor/4 of the residual of the same exact data (one rounding each)
    assert abs(b.velocity.residual - a.velocity.residual) <= a.velocity.round_off_floor / 2


# ----------------------------------------------------------------- the reproductions


def satellite(omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Three points 1 m apart on a satellite at 7 500 m/s turning at ``omega`` rad/s about an
    oblique axis, computed in float64 as a data logger would."""
    p = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, np.sqrt(3) / 2, 0.0]])
    w = omega * np.array([0.3, -0.4, np.sqrt(0.75)])
    return p, np.array([7500.0, 0.0, 0.0]) + np.cross(w, p), w


@pytest.mark.parametrize("omega", [1e-4, 1e-6])
def test_satellite_at_7500_m_per_s_is_rigid_and_not_a_translation(omega) -> None:
    p, v, w = satellite(omega)
    a = analyze(p, v)
    assert a.velocity.compatible and a.velocity.messages == ()
    assert not a.omega_zero and a.note(NoteCode.TRANSLATION) is None
    # ω is known to u·‖v‖/(‖ω‖L) of itself: ~1e-8 at 1e-4 rad/s, ~1e-6 at 1e-6 rad/s
    assert rel_err(a.omega, w) <= 64 * U * np.linalg.norm(v) / (omega * 1.0)
    assert a.velocity.round_off_floor > a.velocity.tolerance or omega > 1e-5
    assert a.screw_axis is not None


def test_a_one_metre_body_1e8_m_from_the_origin_is_rigid() -> None:
    p0 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, np.sqrt(3) / 2, 0.0]])
    p = p0 + np.array([1e8, -3e7, 2e7])
    w = np.array([0.2, 0.5, -0.7])
    v = np.array([1.0, 2.0, 3.0]) + np.cross(w, p - p[0])
    a = analyze(p, v)
    assert a.velocity.compatible and not a.omega_zero
    assert rel_err(a.omega, w) <= 1e-6


def test_near_translation_3e_minus_8_is_rigid_in_all_200_trials() -> None:
    rng = np.random.default_rng(2024)
    for trial in range(200):
        p = rng.normal(size=(3, 3))
        w = rng.normal(size=3)
        w *= 3e-8 / np.linalg.norm(w)  # ‖ω‖L/‖v‖ = 3e-8 with L ~ 1, ‖v‖ ~ 1
        v0 = rng.normal(size=3)
        v = v0 / np.linalg.norm(v0) + np.cross(w, p - p[0])
        a = analyze(p, v)
        assert a.velocity.compatible, f"trial {trial}: residual {a.velocity.residual}"
        assert not a.omega_zero, f"trial {trial}"


def test_a_translation_with_relative_velocities_at_round_off_is_a_translation() -> None:
    v = np.tile([7500.0, 1.0, -2.0], (3, 1))
    v[1, 0] = np.nextafter(7500.0, 8000.0)  # one unit in the last place
    a = analyze(np.eye(3), v)
    assert a.velocity.compatible and a.omega_zero and a.note(NoteCode.TRANSLATION) is not None


# ----------------------------------------------------------------- the pair diagnosis


_COMPONENTS = re.compile(r": (\S+) vs (\S+)$")
_DIFFERENCE = re.compile(r"= (\S+) ≠ 0$")
_NEED_GOT = re.compile(r"needs a difference of (\S+) .*got (\S+)$")


@settings(max_examples=150, deadline=None)
@given(seed=seeds, n=sizes, t=log_speed, d=log_distance, k=scale_k,
       log_size=st.floats(0.5, 6), pair=st.integers(0, 27))
def test_the_pair_diagnosis_never_names_a_pair_whose_printed_numbers_agree(seed, n, t, d, k,
                                                                          log_size, pair):
    m = exact_rigid_motion(seed, n, translation=10**t, distance=10**d, scale_exponent=k)
    rigid = analyze(m.points, m.velocities, m.accelerations, tol=1e-300)
    threshold = rigid.velocity.round_off_floor
    assume(10**log_size * threshold < 0.5)
    i, j = [(i, j) for i in range(n) for j in range(i + 1, n)][pair % (n * (n - 1) // 2)]
    v = _strain_along_pair(m, i, j, 10**log_size * threshold)
    a = analyze(m.points, v, m.accelerations, tol=1e-300)
    assert not a.velocity.compatible
    assert len(a.velocity.messages) == len(a.velocity.mismatched_pairs) > 0
    for msg, pc in zip(a.velocity.messages, a.velocity.mismatched_pairs):
        assert not pc.agrees or len(a.velocity.mismatched_pairs) == 1
        both = _COMPONENTS.search(msg)
        if both:
            assert both.group(1) != both.group(2), msg
        else:
            assert _DIFFERENCE.search(msg).group(1).strip("0.−") != "", msg
    for msg in a.acceleration.messages:  # the velocities changed, so the accelerations fail
        need, got = _NEED_GOT.search(msg).groups()
        assert need != got, msg


def test_a_pair_whose_components_round_to_the_same_float_is_described_by_its_difference():
    from kinematics.compat import Subscripts, velocity_message
    from kinematics.results import PairCheck

    pc = PairCheck(0, 1, 7500.0, 7500.0, 0.0, 5.0, False, 3e-13, 1.0)
    msg = velocity_message(pc, ("P1", "P2"), Subscripts(("P1", "P2")))
    assert " vs " not in msg and "u·(ṗ2 − ṗ1) = 3.000e−13 ≠ 0" in msg


def test_the_satellites_pair_message_prints_digits_that_differ() -> None:
    p, v, _ = satellite(1e-4)
    v = v.copy()
    v[1] += 1e-7 * (p[1] - p[0])  # stretch P1P2 by 1e-7 m/s, far above the floor (~4e-9)
    a = analyze(p, v, tol=1e-12)
    assert not a.velocity.compatible
    (msg,) = [m for m, pc in zip(a.velocity.messages, a.velocity.mismatched_pairs)
              if (pc.i, pc.j) == (0, 1)]
    first, second = _COMPONENTS.search(msg).groups()
    assert first != second and first.startswith("7500.0000") and second.startswith("7500.0000")
    assert a.velocity.mismatched_pairs[0].difference == pytest.approx(1e-7, rel=1e-6)


# ----------------------------------------------------------------- extreme magnitudes


@pytest.mark.parametrize("sp", [1e-300, 1e-56, 1e-45, 1e-20, 1e20, 1e53, 1e150, 1e300])
def test_positions_of_any_magnitude_give_the_right_omega(sp) -> None:
    m = exact_rigid_motion(11, 4, translation=3.0, distance=2.0)
    a = analyze(m.points * sp, m.velocities)
    assert a.velocity.compatible and not a.omega_zero
    assert rel_err(a.omega, m.omega / sp) < 1e-12
    assert_all_finite(a)
    json_text(analysis_to_json(a))


@pytest.mark.parametrize("k", [-300, -56, -45, 53, 150, 300])
def test_all_data_of_any_magnitude_give_the_right_omega_and_omega_dot(k) -> None:
    m = exact_rigid_motion(11, 4, translation=3.0, distance=2.0, scale_exponent=k)
    a = analyze(m.points, m.velocities, m.accelerations)
    assert a.velocity.compatible and a.acceleration.compatible and not a.omega_zero
    assert rel_err(a.omega, m.omega) < 1e-12 and rel_err(a.omega_dot, m.omega_dot) < 1e-10
    assert_all_finite(a)
    json_text(analysis_to_json(a))


@pytest.mark.parametrize("sv", [1e-300, 1e-155, 1e-154, 1e154, 1e155, 1e300])
def test_velocities_of_any_magnitude_give_the_right_omega_and_screw_axis(sv) -> None:
    m = exact_rigid_motion(12, 3, translation=3.0, distance=2.0)
    ref = analyze(m.points, m.velocities)
    a = analyze(m.points, m.velocities * sv)
    assert a.velocity.compatible and not a.omega_zero
    assert rel_err(a.omega, m.omega * sv) < 1e-12
    assert rel_err(a.screw_axis.point, ref.screw_axis.point) < 1e-12
    assert a.screw_axis.pitch == pytest.approx(ref.screw_axis.pitch, rel=1e-12)
    assert_all_finite(a)


def test_subnormal_data_are_analysed_without_nan() -> None:
    m = exact_rigid_motion(13, 4, translation=3.0, distance=2.0, scale_exponent=-310)
    a = analyze(m.points, m.velocities, m.accelerations)
    assert a.velocity.compatible and a.acceleration.compatible
    assert_all_finite(a)
    assert rel_err(a.omega, m.omega) < 1e-6  # the data carry ~14 significant bits here


@pytest.mark.parametrize(("sp", "sv", "match"), [
    (1e-300, 1e300, "ω would be about 1e\\+6"), (1e300, 1e-300, "below the float64 range"),
])
def test_an_omega_float64_cannot_hold_is_refused_by_name(sp, sv, match) -> None:
    m = exact_rigid_motion(14, 3)
    with pytest.raises(InputError, match=match) as info:
        analyze(m.points * sp, m.velocities * sv)
    assert info.value.where == "velocities"


def test_data_at_the_top_of_the_float_range_are_analysed() -> None:
    m = exact_rigid_motion(15, 3, translation=0.2, distance=0.3)
    s = 1e307 / np.abs(m.points).max()
    a = analyze(m.points * s, m.velocities * s, m.accelerations * s)
    assert a.velocity.compatible and a.acceleration.compatible
    assert rel_err(a.omega, m.omega) < 1e-12 and rel_err(a.omega_dot, m.omega_dot) < 1e-10
    assert_all_finite(a)


def test_trace_form_rcond_is_none_for_other_than_three_points() -> None:
    m = exact_rigid_motion(16, 5)
    a = analyze(m.points, m.velocities)
    assert not a.trace_form.applicable and a.trace_form.rcond is None
    assert_all_finite(a)


# ----------------------------------------------------------------- accelerations, spherical, wrench


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes, k=scale_k, kp=st.integers(-100, 100))
def test_spherical_motion_is_compatible_about_its_fixed_point_at_any_scale(seed, n, k, kp):
    """ṗ = ω × (p − o) and p̈ = ω̇ × (p − o) + ω × (ω × (p − o)), exactly, about a fixed point
    o up to 10^8 body sizes from the origin; every datum (o too) times 10^k."""
    m = exact_rigid_motion(seed, n, translation=0.0, accel_translation=0.0,
                           distance=10.0 ** (kp % 9), scale_exponent=k)
    a = analyze(m.points, m.velocities, m.accelerations, fixed_point=m.fixed_point)
    assert a.spherical.compatible and a.velocity.compatible and a.acceleration.compatible
    assert a.spherical.residual <= a.spherical.round_off_floor / 4
    assert_all_finite(a)


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes, k=scale_k, t=log_speed, d=log_distance)
def test_a_wrench_is_recovered_from_exact_moments_at_any_scale(seed, n, k, t, d) -> None:
    """Moments n_k = n_O + p_k × f form a velocity field with ω = −f: exactly rigid data give
    back f to the same bound as ω (Exercises 8.10–8.11)."""
    m = exact_rigid_motion(seed, n, translation=10**t, distance=10**d, scale_exponent=k)
    w = analyze_wrench(m.points, m.velocities)  # the velocities as moments
    assert w.compatible
    assert rel_err(w.force, -m.omega) <= omega_bound(
        exact_rigid_motion(seed, n, translation=10**t, distance=10**d), n)
    assert w.line_point is not None and np.all(np.isfinite(w.line_point))
    assert all(x.code != NoteCode.MOMENTS_INCOMPATIBLE for x in w.warnings)


def test_a_wrench_whose_force_float64_cannot_hold_is_refused() -> None:
    m = exact_rigid_motion(17, 3)
    with pytest.raises(InputError, match="ω would be about"):
        analyze_wrench(m.points * 1e-300, m.velocities * 1e300)


@pytest.mark.parametrize("s", [1e-300, 1e-150, 1e150, 1e300])
def test_batched_functions_give_the_same_answers_at_any_scale(s) -> None:
    ms = [exact_rigid_motion(20 + k, 3, translation=5.0, distance=3.0) for k in range(4)]
    P = np.stack([m.points for m in ms])
    V = np.stack([m.velocities for m in ms])
    A = np.stack([m.accelerations for m in ms])
    W = np.stack([m.omega for m in ms])
    Wd = np.stack([m.omega_dot for m in ms])
    np.testing.assert_allclose(omega_robust(P * s, V), W / s, rtol=1e-12)
    np.testing.assert_allclose(omega_trace(P * s, V * s), W, rtol=1e-9)
    np.testing.assert_allclose(omega_dot_robust(P * s, A * s, W), Wd, rtol=1e-10)
    np.testing.assert_allclose(omega_dot_trace(P * s, A * s, W), Wd, rtol=1e-8)
    res, floor = velocity_compatibility_residual(P * s, V * s), velocity_round_off_floor(P * s,
                                                                                         V * s)
    assert np.all(res <= floor / 4) and np.all(floor < 1e-13)
    res_a = acceleration_compatibility_residual(P * s, V * s, A * s)
    assert np.all(res_a <= acceleration_round_off_floor(P * s, V * s, A * s) / 4)


def test_batched_translation_at_round_off_has_residual_zero() -> None:
    v = np.tile([7500.0, 1.0, -2.0], (3, 1))
    v[1, 0] = np.nextafter(7500.0, 8000.0)
    assert velocity_compatibility_residual(np.eye(3), v) == 0.0


def test_analysis_results_carry_real_types() -> None:
    """Analysis.min_speed_set is typed (no Any, no forward reference to a cycle)."""
    import typing

    hints = typing.get_type_hints(Analysis)
    assert "MinSpeedSet" in str(hints["min_speed_set"])


# ----------------------------------------------------------------- any finite input

finite = st.floats(allow_nan=False, allow_infinity=False)  # subnormals and ±1.8e308 included


@st.composite
def any_rows(draw, n: int) -> np.ndarray:
    return np.array(draw(st.lists(st.lists(finite, min_size=3, max_size=3), min_size=n,
                                  max_size=n)))


@settings(max_examples=300, deadline=None)
@given(data=st.data(), n=st.integers(3, 5), with_acc=st.booleans(), with_o=st.booleans())
def test_any_finite_input_gets_a_finite_analysis_or_an_input_error(data, n, with_acc, with_o):
    p, v = data.draw(any_rows(n)), data.draw(any_rows(n))
    a = data.draw(any_rows(n)) if with_acc else None
    o = data.draw(any_rows(1))[0] if with_o else None
    try:
        result = analyze(p, v, a, fixed_point=o)
    except InputError as exc:
        assert exc.where in ("points", "velocities", "accelerations")
        return
    assert_all_finite(result)
    json_text(analysis_to_json(result))


def test_points_coincident_to_round_off_at_1e122_are_coincident_not_a_zero_division() -> None:
    # Found by hypothesis: two points equal, the third 3e48 away at 1.9e122 (offsets far below
    # the positions' round-off, scaled to ~1e-57: (tr J / 2)³ underflowed to 0).
    p = np.array([[1.90830421e122, 0.0, 0.0], [1.90830421e122, 0.0, 0.0],
                  [1.90830421e122, 0.0, 3.10031316e48]])
    result = analyze(p, np.zeros((3, 3)))
    assert result.note(NoteCode.COINCIDENT) is not None
    assert_all_finite(result)
    json_text(analysis_to_json(result))


def test_points_coincident_to_round_off_at_1e83_raise_collinear_for_omega_dot_not_nan() -> None:
    # Found by hypothesis (CI): the third point 2.6e11 from two equal ones at 1.2e83, ω ~ 3e116:
    # the offsets saturate at ~1e-55 in the scaled path, (tr J / 2)³ underflowed to 0 and the
    # spread was 0/0 = NaN, so ω̇ came out NaN instead of "collinear or coincident".
    from kinematics import CollinearPointsError

    p = np.array([[0.0, 0.0, 1.21416806e83], [0.0, 0.0, 1.21416806e83],
                  [2.59295801e11, 0.0, 1.21416806e83]])
    with pytest.raises(CollinearPointsError):
        omega_dot_robust(p, np.zeros((3, 3)), np.array([2.59295801e11, 0.0, 2.81645385e116]))


def test_collinearity_is_scale_free_down_to_1e_minus_150_and_up_to_1e150() -> None:
    P = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]])
    ref = float(collinearity(P))
    assert 0.1 < ref < 1.0
    for scale in (1e-150, 1e-100, 1e100, 1e150):
        assert float(collinearity(P * scale)) == pytest.approx(ref, rel=1e-12), scale


def test_coincident_points_with_one_moving_give_an_acceleration_floor_not_nan() -> None:
    # Found by hypothesis: P = O (all points at the origin), one velocity component, no
    # accelerations: the floor's terms were 0·∞ = NaN; no verdict is possible: floor 1.
    from kinematics.acceleration import acceleration_round_off_floor

    v = np.zeros((3, 3))
    v[2, 2] = 1.0
    floor = acceleration_round_off_floor(np.zeros((3, 3)), v, np.zeros((3, 3)))
    assert np.isfinite(floor) and 0.0 <= float(floor) <= 1.0


@settings(max_examples=200, deadline=None)
@given(data=st.data(), n=st.integers(3, 4))
def test_batched_functions_on_any_finite_input_answer_finitely_or_raise_a_kinematics_error(
        data, n) -> None:
    from kinematics import KinematicsError

    p, v, a = data.draw(any_rows(n)), data.draw(any_rows(n)), data.draw(any_rows(n))
    w = data.draw(any_rows(1))[0]
    calls = [(omega_robust, (p, v)), (omega_dot_robust, (p, a, w)),
             (velocity_compatibility_residual, (p, v)), (velocity_round_off_floor, (p, v)),
             (acceleration_compatibility_residual, (p, v, a)),
             (acceleration_round_off_floor, (p, v, a))]
    if n == 3:
        calls += [(omega_trace, (p, v)), (omega_dot_trace, (p, a, w))]
    for f, args in calls:
        try:
            out = f(*args)
        except KinematicsError:
            continue
        assert np.all(np.isfinite(out)), f.__name__
        if f.__name__.endswith(("residual", "floor")):
            assert 0.0 <= float(out) <= 1.0 + 1e-12, f.__name__


def test_the_analysis_modules_import_one_way() -> None:
    """No import cycle (module-level or inside functions) among the analysis modules:
    analysis → spherical → compat → precision, wrench → analysis, never back."""
    import ast
    from pathlib import Path

    core = {"analysis", "spherical", "wrench", "compat", "precision", "velocity",
            "acceleration", "results", "vec3", "screw", "bodyset", "matrices", "errors"}
    root = Path(__file__).resolve().parent.parent / "kinematics"
    graph: dict[str, set[str]] = {}
    for name in core:
        tree = ast.parse((root / f"{name}.py").read_text())
        deps = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module:
                mod = node.module.removeprefix("kinematics.").removeprefix(".")
                deps |= {mod} if node.module.startswith(("kinematics.", ".")) or node.level \
                    else set()
                if node.module == "kinematics":
                    deps |= {alias.name for alias in node.names}
        graph[name] = deps & core

    def reaches(start: str, goal: str, seen: set[str]) -> bool:
        return any(d == goal or (d not in seen and reaches(d, goal, seen | {d}))
                   for d in graph[start])

    assert not [m for m in core if reaches(m, m, {m})]
    assert "analysis" not in graph["spherical"] and "analysis" in graph["wrench"]


# ------------------------------------------------- accelerations whose offsets vanish


CUBE_P = np.array([[0.0, 0, 0], [0, 1, 0], [0, 1, 1]])
CUBE_V = np.array([[1.0, 1, 0], [0, 1, 1], [-1, 0, 1]])  # ω = (1, −1, 1), Example 8.2.1 (c)


@pytest.mark.parametrize("accel", [0.0, 9.81, 1e6])
def test_equal_accelerations_of_a_spinning_body_are_flagged_with_a_finite_floor(
        accel: float) -> None:
    """Exercise 8.8 (zero accelerations) and equal ones: P̈ = O, but a turning body needs the
    centripetal Ω²P. The floor is built from absolute error bounds, so P̈ = O (β_P̈ = ∞) gives a
    finite, small floor and a clear verdict, never a NaN in a number or a sentence."""
    a = analyze(CUBE_P, CUBE_V, np.full((3, 3), accel))
    assert a.acceleration is not None and not a.acceleration.compatible
    assert a.acceleration.round_off_floor < 1e-6
    assert_all_finite(a)
    floor = acceleration_round_off_floor(CUBE_P, CUBE_V, np.full((3, 3), accel))
    assert float(floor) == pytest.approx(a.acceleration.round_off_floor, rel=0.5)


def test_a_translation_with_equal_accelerations_is_compatible() -> None:
    v = np.tile([3.0, -2.0, 1.0], (3, 1))
    a = analyze(CUBE_P, v, np.tile([0.0, 0.0, -9.81], (3, 1)))
    assert a.velocity.compatible and a.acceleration is not None and a.acceleration.compatible
    assert a.omega_zero
    assert_all_finite(a)


def test_a_spin_up_from_rest_about_a_fixed_point_is_spherical_with_a_finite_floor() -> None:
    """Zero velocities (Q̇ = O, β_Q̇ = ∞) and the accelerations of ω̇ × p about O: the spherical
    test (Exercise 8.6) is passed, with finite floors."""
    omega_dot = np.array([0.0, 0.0, 2.0])
    a = analyze(CUBE_P + 1.0, np.zeros((3, 3)), np.cross(omega_dot, CUBE_P + 1.0),
                fixed_point=np.zeros(3))
    assert a.spherical is not None and a.spherical.compatible
    assert a.omega_dot is not None and np.allclose(a.omega_dot, omega_dot)
    assert_all_finite(a)


def test_accelerations_whose_round_off_swamps_the_centripetal_terms_permit_no_verdict() -> None:
    """Equal accelerations of 1e20 on a body turning at ‖ω‖ ≈ 1.7 (centripetal terms ≈ 3):
    their round-off (16ε·1e20 ≈ 4e5) exceeds anything rigidity requires, so the data cannot be
    called incompatible; the floor says so (1: no verdict) and a note names the cause."""
    a = analyze(CUBE_P, CUBE_V, np.full((3, 3), 1e20))
    assert a.acceleration is not None and a.acceleration.round_off_floor == 1.0
    assert a.note(NoteCode.ACCELERATION_ROUND_OFF) is not None
    assert_all_finite(a)
