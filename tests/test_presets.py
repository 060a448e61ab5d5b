"""The presets: every file loads, the data say what the book says, bad files are named.

Three layers of checking for every ``expected`` value: exact sympy arithmetic on the exact
data (independent of the kinematics package), then :func:`kinematics.analyze` to 1e-12, and
for reconstructed data the facts the text states about them.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from kinematics.expressions import parse_value
from scenes.bodies import build_body
from scenes.presets import (
    ANSWERS,
    KINDS,
    PRESETS_DIR,
    Preset,
    PresetError,
    load_preset,
    load_presets,
    natural_key,
    preset_ids,
)

PRESETS = load_presets()
FILES = sorted(PRESETS_DIR.glob("*.toml"))

REQUIRED_IDS = {
    "example-8.2.1a", "example-8.2.1b", "example-8.2.1c", "example-8.2.2", "example-8.3.1",
    "example-8.3.2", "exercise-8.1", "exercise-8.2", "exercise-8.7", "exercise-8.8",
    "exercise-8.11", "exercise-8.13", "demo-8.3-collinear", "demo-8.3-converse",
    "demo-8.12-rotated-frame", "demo-8.6-spherical", "demo-8.4-orthogonality",
    "demo-8.5-omega-squared", "demo-8.9-inertia", "demo-8.10-wrench",
}

TOL = 1e-12


# --------------------------------------------------------------------------- exact helpers


def smat(rows) -> sp.Matrix:
    """n×3 exact rows → 3×n sympy matrix (columns are points)."""
    return sp.Matrix([list(r) for r in rows]).T


def centred(rows) -> tuple[sp.Matrix, sp.Matrix]:
    M = smat(rows)
    c = M * sp.ones(M.shape[1], 1) / M.shape[1]
    return M - c * sp.ones(1, M.shape[1]), c


def svect(A: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]]) / 2


def scpm(w) -> sp.Matrix:
    return sp.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def zero_matrix(A: sp.Matrix) -> bool:
    return all(sp.simplify(x) == 0 for x in A)


def exact_analysis(p: Preset) -> dict:
    """ω, ω̇, verdicts of a preset, in exact arithmetic (eqs. 8.15, 8.20, 8.28, 8.33)."""
    assert p.points_exact is not None
    P, c = centred(p.points_exact)
    R = P * P.T
    J = R.trace() * sp.eye(3) - R
    D = (P.trace() * sp.eye(3) - P) / 2
    out = {"P": P, "c": c, "J": J, "D": D,
           "trace_singular": sp.simplify(D.det()) == 0}
    field = p.velocities_exact if p.moments_exact is None else p.moments_exact
    assert field is not None
    Pd, cd = centred(field)
    out["Pd"], out["cd"] = Pd, cd
    out["compatible"] = zero_matrix(P.T * Pd + Pd.T * P)
    out["collinear"] = sp.simplify(J.det()) == 0
    if out["collinear"]:
        out["omega"] = None  # J singular: ω is not determined (Exercise 8.12)
        return out
    w = (2 * J.inv() * svect(Pd * P.T)).applyfunc(sp.simplify)
    out["omega"] = w
    if p.accelerations_exact is not None:
        Pdd, _ = centred(p.accelerations_exact)
        out["acc_compatible"] = zero_matrix(Pdd.T * P + 2 * Pd.T * Pd + P.T * Pdd)
        W = scpm(w)
        out["omega_dot"] = (2 * J.inv() * svect(Pdd * P.T - W * W * R)).applyfunc(sp.simplify)
    return out


def same_vector(a, b) -> bool:
    return all(sp.simplify(x - y) == 0 for x, y in zip(a, b, strict=True))


# --------------------------------------------------------------------------- loading


def test_every_preset_file_loads():
    assert len(FILES) >= len(REQUIRED_IDS)
    for file in FILES:
        preset = load_preset(file)
        assert preset.path == file.resolve()


def test_all_required_presets_are_present():
    assert REQUIRED_IDS <= set(PRESETS)


def test_ids_are_unique_and_match_file_stems():
    ids = [load_preset(f).id for f in FILES]
    assert len(ids) == len(set(ids))
    assert ids == [f.stem for f in FILES]
    assert set(preset_ids()) == set(ids)


def test_examples_come_first_then_exercises_then_demos_in_book_order():
    ids = preset_ids()
    kinds = [PRESETS[i].kind for i in ids]
    assert kinds == sorted(kinds, key=KINDS.index)
    for kind in KINDS:
        numbers = [PRESETS[i].number for i in ids if PRESETS[i].kind == kind]
        assert numbers == sorted(numbers, key=natural_key)
    assert ids[:6] == ["example-8.2.1a", "example-8.2.1b", "example-8.2.1c", "example-8.2.2",
                       "example-8.3.1", "example-8.3.2"]
    exercises = [i for i in ids if PRESETS[i].kind == "exercise"]
    assert exercises == ["exercise-8.1", "exercise-8.2", "exercise-8.7", "exercise-8.8",
                         "exercise-8.11", "exercise-8.13"]


def test_natural_order_puts_8_2_1_before_8_2_10_and_8_2_before_8_11():
    assert sorted(["8.2.10", "8.2.2", "8.2.1 (c)", "8.2.1 (a)"], key=natural_key) == [
        "8.2.1 (a)", "8.2.1 (c)", "8.2.2", "8.2.10"]
    assert sorted(["8.11", "8.2", "8.13", "8.1"], key=natural_key) == ["8.1", "8.2", "8.11", "8.13"]


def test_every_part_has_a_question_an_answer_kind_and_an_explanation():
    for p in PRESETS.values():
        assert p.parts, p.id
        assert p.title.strip() and p.summary.strip()
        labels = [part.label for part in p.parts]
        assert len(labels) == len(set(labels)), p.id
        for part in p.parts:
            assert part.question.strip(), (p.id, part.label)
            assert part.explanation.strip(), (p.id, part.label)
            assert part.answer in ANSWERS


def test_every_checkable_part_has_an_expected_value():
    for p in PRESETS.values():
        for part in p.parts:
            if part.answer != "text":
                assert part.expected is not None, (p.id, part.label)


def _strings(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _strings(v)
    else:
        yield value


def test_every_expected_value_parses():
    for p in PRESETS.values():
        for part in p.parts:
            if part.expected is None:
                continue
            if isinstance(part.expected, bool):
                assert part.expected_value is part.expected
                continue
            if part.answer == "choice":
                assert part.expected_value in part.options
                continue
            for entry in _strings(part.expected):
                x, exact = parse_value(entry, f"{p.id}:{part.label}")
                assert math.isfinite(x)
                assert exact is not None, "expected values are written exactly"
            if part.answer in ("omega", "omega_dot", "velocity", "force", "min_moment"):
                assert part.expected_value.shape == (3,)
                assert len(part.expected_exact) == 3


def test_data_are_written_exactly_and_arrays_are_read_only():
    for p in PRESETS.values():
        assert p.points_exact is not None, p.id
        assert p.points.shape[1] == 3 and len(p.points) >= 3
        assert len(p.labels) == len(p.points)
        with pytest.raises(ValueError):
            p.points[0, 0] = 1.0
        for name in ("velocities", "accelerations", "moments"):
            arr = getattr(p, name)
            if arr is not None:
                assert arr.shape == p.points.shape
                assert getattr(p, f"{name}_exact") is not None, (p.id, name)
                assert np.allclose(arr, np.array(getattr(p, f"{name}_exact"), dtype=float))


def test_scenes_modules_do_not_import_viser():
    code = ("import sys, scenes.presets, scenes.bodies; "
            "sys.exit(any(m == 'viser' or m.startswith('viser.') for m in sys.modules))")
    root = Path(__file__).resolve().parents[1]
    assert subprocess.run([sys.executable, "-c", code], cwd=root).returncode == 0


# --------------------------------------------------------------------------- exact answers


@pytest.mark.parametrize("p", list(PRESETS.values()), ids=lambda p: p.id)
def test_expected_values_hold_in_exact_arithmetic(p: Preset):
    ex = exact_analysis(p)
    for part in p.parts:
        if part.expected is None:
            continue
        what = f"{p.id} part {part.label}"
        if part.answer in ("compatible", "incompatible"):
            key = "acc_compatible" if part.of == "accelerations" else "compatible"
            assert ex[key] == part.compatible, what
        elif part.answer == "trace_singular":
            assert ex["trace_singular"] == part.expected, what
        elif part.answer == "omega":
            assert same_vector(ex["omega"], part.expected_exact), what
        elif part.answer == "omega_dot":
            assert same_vector(ex["omega_dot"], part.expected_exact), what
        elif part.answer == "velocity":
            k = p.labels.index(part.point)
            x = sp.Matrix(p.points_exact[k])
            v = ex["cd"] + ex["omega"].cross(x - ex["c"])
            assert same_vector(v, part.expected_exact), what
            assert same_vector(p.velocities_exact[k], part.expected_exact), what
        elif part.answer == "force":
            # n_k = n_0 + p_k × f is a velocity field with ω = −f (Exercise 8.10).
            assert same_vector(-ex["omega"], part.expected_exact), what
            f = sp.Matrix(part.expected_exact)
            assert same_vector(ex["D"] * f, -svect(ex["Pd"])), what + ": D f = −vect(M)"
        elif part.answer in ("line_of_action", "min_moment"):
            f = -ex["omega"]
            n0 = sp.Matrix(p.moments_exact[0]) - sp.Matrix(p.points_exact[0]).cross(f)
            if part.answer == "min_moment":
                assert same_vector((n0.dot(f) / f.dot(f)) * f, part.expected_exact), what
            else:
                x0 = sp.Matrix(part.expected_exact["point"])
                d = sp.Matrix(part.expected_exact["direction"])
                assert zero_matrix(d.cross(f)), what + ": direction parallel to f"
                moment = n0 + x0.cross(f)
                assert zero_matrix(moment.cross(f)), what + ": moment on the line is ∥ f"
        elif part.answer == "min_speed_set":
            pass  # checked numerically against the body below
        elif part.answer == "pitch":
            w = ex["omega"]
            assert sp.simplify(w.dot(ex["cd"]) / w.dot(w) - part.expected_exact) == 0, what
        elif part.answer == "min_speed":
            # the speed at the slowest point, ‖ċ + ω × (x − c)‖, is the expected number
            points = next(q for q in p.parts if q.answer == "min_speed_set").expected_exact
            x = sp.Matrix(points[0])
            v = ex["cd"] + ex["omega"].cross(x - ex["c"])
            assert sp.simplify(v.dot(v) - part.expected_exact ** 2) == 0, what
        elif part.answer == "choice":
            assert part.expected in part.options, what  # its meaning: see test_exercise.py
        else:  # pragma: no cover
            pytest.fail(f"{what}: no check for answer {part.answer!r}")


# --------------------------------------------------------------------------- against analyze


def _close(actual, expected, what: str) -> None:
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, what
    err = float(np.max(np.abs(actual - expected)))
    assert err <= TOL * max(1.0, float(np.max(np.abs(expected)))), f"{what}: off by {err:.3g}"


@pytest.mark.parametrize("p", list(PRESETS.values()), ids=lambda p: p.id)
def test_expected_values_agree_with_analyze(p: Preset):
    # Deliberately not skipped: the presets must agree with the package that shows them.
    from kinematics import analyze
    from kinematics.wrench import analyze_wrench

    if p.moments is not None:
        w = analyze_wrench(p.points, p.moments, labels=list(p.labels))
        for part in p.parts:
            what = f"{p.id} part {part.label}"
            if part.expected is None:
                continue
            if part.answer in ("compatible", "incompatible"):
                assert w.compatible == part.compatible, what
            elif part.answer == "trace_singular":
                assert w.force_trace.singular == part.expected, what
            elif part.answer == "force":
                _close(w.force, part.expected_value, what)
            elif part.answer == "min_moment":
                _close(w.min_moment, part.expected_value, what)
            elif part.answer == "line_of_action":
                d = part.expected_value["direction"]
                _close(np.cross(w.line_direction, d), np.zeros(3), what + " direction")
                offset = w.line_point - part.expected_value["point"]
                _close(np.cross(offset, d), np.zeros(3), what + " point on the line")
            else:
                pytest.fail(f"{what}: no wrench check for answer {part.answer!r}")
        return

    a = analyze(p.points, p.velocities, p.accelerations, body=build_body(p.body),
                fixed_point=p.fixed_point, labels=list(p.labels))
    for part in p.parts:
        what = f"{p.id} part {part.label}"
        if part.expected is None:
            continue
        if part.answer in ("compatible", "incompatible"):
            verdict = a.acceleration if part.of == "accelerations" else a.velocity
            assert verdict is not None and verdict.compatible == part.compatible, what
        elif part.answer == "trace_singular":
            assert a.trace_form.singular == part.expected, what
        elif part.answer == "omega":
            _close(a.omega, part.expected_value, what)
        elif part.answer == "omega_dot":
            _close(a.omega_dot, part.expected_value, what)
        elif part.answer == "velocity":
            k = p.labels.index(part.point)
            v = a.centroid_velocity + np.cross(a.omega, p.points[k] - a.centroid)
            _close(v, part.expected_value, what)
        elif part.answer == "min_speed_set":
            got = a.min_speed_set
            assert got is not None, what
            assert got.points.shape == part.expected_value.shape, what
            # A geometric search (distance to the axis), not a closed form: 1e-9.
            assert np.allclose(got.points, part.expected_value, atol=1e-9), what
        elif part.answer == "pitch":
            assert a.screw_axis is not None
            _close(a.screw_axis.pitch, part.expected_value, what)
        elif part.answer == "min_speed":
            got = a.min_speed_set
            assert got is not None and a.omega is not None, what
            speed = np.linalg.norm(a.centroid_velocity
                                   + np.cross(a.omega, got.points[0] - a.centroid))
            assert abs(speed - part.expected_value) <= 1e-9, what
        elif part.answer == "choice":
            pass  # tests/test_exercise.py
        else:
            pytest.fail(f"{what}: no check for answer {part.answer!r}")
    if p.fixed_point is not None:
        assert a.spherical is not None and a.spherical.compatible


# --------------------------------------------------------------------------- min-speed sets


def _speed(p: Preset, x: np.ndarray) -> np.ndarray:
    P, c = p.points, p.points.mean(axis=0)
    v, cd = p.velocities, p.velocities.mean(axis=0)
    Pm, Pdm = (P - c).T, (v - cd).T
    R = Pm @ Pm.T
    J = np.trace(R) * np.eye(3) - R
    A = Pdm @ Pm.T
    w = 2 * np.linalg.solve(J, 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0],
                                                A[1, 0] - A[0, 1]]))
    return np.linalg.norm(cd + np.cross(w, np.atleast_2d(x) - c), axis=1)


@pytest.mark.parametrize("pid", ["example-8.3.1", "exercise-8.1"])
def test_min_speed_point_is_slowest_among_many_body_points(pid):
    p = PRESETS[pid]
    part = next(part for part in p.parts if part.answer == "min_speed_set")
    mesh = build_body(p.body)
    rng = np.random.default_rng(8)
    weights = rng.dirichlet(np.ones(len(mesh.vertices)), size=20000)
    samples = np.vstack([weights @ mesh.vertices, mesh.vertices])  # the bodies are convex
    best = _speed(p, part.expected_value)
    assert np.all(_speed(p, samples) >= best[0] - 1e-12)


def test_example_8_3_1_screw_axis_lies_in_the_plate_plane_but_misses_the_plate():
    p = PRESETS["example-8.3.1"]
    s2, s3 = math.sqrt(2), math.sqrt(3)
    w = np.array([-0.5, s2 / 2, 0.0])
    cd = p.velocities.mean(axis=0)
    near = np.cross(w, cd) / (w @ w)  # c = 0
    assert np.allclose(near, (12 - s3) / 18 * np.array([s2, 1, 0]), atol=1e-15)
    assert abs(w @ cd) < 1e-15  # zero pitch
    circumradius = np.max(np.linalg.norm(p.points, axis=1))
    assert np.isclose(circumradius, s3 / 3)
    assert np.linalg.norm(near) > circumradius + 0.4
    # The slowest vertex is P2, with speed (4 − √3)/4.
    speeds = np.linalg.norm(p.velocities, axis=1)
    assert np.argmin(speeds) == 1 and np.isclose(speeds[1], (4 - s3) / 4)


# --------------------------------------------------------------------------- reconstructed data


def _along(v, a, b):
    e = (b - a) / np.linalg.norm(b - a)
    return float(v @ e)


def _velocity_conditions_hold(p: Preset) -> bool:
    P = (p.points - p.points.mean(axis=0)).T
    Pd = (p.velocities - p.velocities.mean(axis=0)).T
    return bool(np.allclose(P.T @ Pd + Pd.T @ P, 0, atol=1e-12))


@pytest.mark.parametrize("pid, speed", [("example-8.2.1a", math.sqrt(2)), ("example-8.2.1b", 1.0)])
def test_reconstructed_example_8_2_1_matches_what_the_text_says(pid, speed):
    p = PRESETS[pid]
    assert p.reconstructed and "figure" in p.reconstructed.lower()
    assert np.allclose(np.linalg.norm(p.velocities, axis=1), speed)
    p1, p2 = p.points[0], p.points[1]
    assert math.isclose(_along(p.velocities[0], p1, p2), 1.0)
    assert math.isclose(_along(p.velocities[1], p1, p2), 0.0, abs_tol=1e-15)
    assert not _velocity_conditions_hold(p)
    assert p.parts[0].answer == "incompatible" and p.parts[0].compatible is False
    # Along cube edges (unit speed) or face diagonals (speed √2): integer components.
    assert np.array_equal(p.velocities, np.round(p.velocities))


def test_example_8_2_1c_velocities_follow_the_stated_directions():
    p = PRESETS["example-8.2.1c"]
    p1, p2, p3 = p.points
    p4 = np.array([1.0, 1.0, 0.0])  # the cube corner making P4P3 a face diagonal
    assert np.allclose(np.linalg.norm(p.velocities, axis=1), math.sqrt(2))
    assert np.allclose(np.cross(p.velocities[2], p3 - p4), 0)
    assert np.allclose(np.cross(p.velocities[1], p3 - p1), 0)
    assert _velocity_conditions_hold(p)
    # All three cube motions share the cube and the three corners.
    for pid in ("example-8.2.1a", "example-8.2.1b", "example-8.2.2", "exercise-8.8"):
        assert np.array_equal(PRESETS[pid].points, p.points)
        assert PRESETS[pid].body == p.body


S2, S3, S6 = math.sqrt(2), math.sqrt(3), math.sqrt(6)
FIG_3_10 = np.array([[0, 0, 0], [0.5, S3 / 2, 0], [-0.5, S3 / 2, 0], [0, S3 / 3, S6 / 3]])


def test_fig_3_10_placement_is_a_regular_unit_tetrahedron_in_the_described_frame():
    for pid in ("exercise-8.1", "exercise-8.11"):
        p = PRESETS[pid]
        assert p.reconstructed and "3.10" in p.reconstructed
        verts = np.array(p.body.vertices)
        assert np.allclose(verts, FIG_3_10)
        edges = [np.linalg.norm(verts[i] - verts[j]) for i in range(4) for j in range(i)]
        assert np.allclose(edges, 1.0)
        assert np.allclose(p.points, verts[:3])
        m = (verts[1] + verts[2]) / 2
        assert np.allclose(verts[0], 0)                                # origin at P1
        assert np.allclose(m / np.linalg.norm(m), [0, 1, 0])            # Y towards M
        assert np.allclose(verts[:3, 2], 0)                             # X in plane P1P2P3


def test_fig_3_10_placement_makes_the_moments_of_exercise_8_11_consistent():
    p = PRESETS["exercise-8.11"]
    pts, n = p.points, p.moments
    for k in (1, 2):
        assert abs((pts[k] - pts[0]) @ (n[k] - n[0])) < 1e-15
    # With P2 and P3 swapped (P2 at x = −1/2) the same moments are inconsistent.
    swapped = pts[[0, 2, 1]]
    assert abs((swapped[1] - swapped[0]) @ (n[1] - n[0])) > 0.1


def test_exercise_8_1_velocities_satisfy_the_statement():
    p = PRESETS["exercise-8.1"]
    v1, v2, v3 = p.velocities
    p1, p2, p3 = p.points
    p4 = np.array(p.body.vertices[3])
    assert np.allclose(v1, (p4 - p1) / np.linalg.norm(p4 - p1))   # unit, from P1 to P4
    assert np.allclose(np.cross(v2, p3 - p2), 0)                   # ∥ P2P3
    assert abs(v3[2]) < 1e-15                                      # in the plane P1P2P3
    for i, j in ((0, 1), (1, 2), (0, 2)):                          # rigid pairs
        assert abs((p.points[j] - p.points[i]) @ (p.velocities[j] - p.velocities[i])) < 1e-15
    # (b): rigidity of P2P3 alone forces the X component of ṗ3 to 1, so ṗ3 ≠ 0.
    assert math.isclose(_along(v3, p2, p3), _along(v2, p2, p3))
    assert math.isclose(v3[0], 1.0)


def test_exercise_8_13_points_lie_on_the_ball_and_the_contact_point_is_at_rest():
    p = PRESETS["exercise-8.13"]
    centre, r = np.array(p.body.center), p.body.radius
    assert np.allclose(np.linalg.norm(p.points - centre, axis=1), r)
    assert r == 30 and p.unit("length") == "mm" and p.unit("velocity") == "mm/s"
    contact = p.labels.index("C0 (contact)")
    assert np.array_equal(p.points[contact], [0, 0, 0])
    assert np.array_equal(p.velocities[contact], [0, 0, 0])
    p1, p2 = p.points[0], p.points[1]
    assert p1[2] == p2[2] == centre[2] and np.allclose((p1 + p2) / 2, centre)  # horizontal diameter
    assert np.allclose((p2 - p1) / np.linalg.norm(p2 - p1), [0, 1, 0])          # Y from P1 to P2
    assert p.reconstructed and "contact" in p.reconstructed


def test_exercise_8_12_demo_has_zero_trace_and_is_example_8_2_1c_rotated():
    p = PRESETS["demo-8.12-rotated-frame"]
    base = PRESETS["example-8.2.1c"]
    c, s = 2 / math.sqrt(13), -3 / math.sqrt(13)
    assert math.isclose(s / c, -1.5)
    Q = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    assert np.allclose(p.points, base.points @ Q.T, atol=1e-15)
    assert np.allclose(p.velocities, base.velocities @ Q.T, atol=1e-15)
    P = (p.points - p.points.mean(axis=0)).T
    assert abs(np.trace(P)) < 1e-15
    D = 0.5 * (np.trace(P) * np.eye(3) - P)
    R = P @ P.T
    J = np.trace(R) * np.eye(3) - R
    assert abs(np.linalg.det(D)) < 1e-15
    assert np.linalg.cond(J) < 10                                     # J still answers
    P0 = (base.points - base.points.mean(axis=0)).T
    R0 = P0 @ P0.T
    assert np.allclose(J, Q @ (np.trace(R0) * np.eye(3) - R0) @ Q.T)  # frame-invariant
    omega = next(part for part in p.parts if part.answer == "omega").expected_value
    assert np.allclose(omega, Q @ np.array([1, -1, 1]))
    # The exact data make tr P exactly zero, too.
    Pe, _ = centred(p.points_exact)
    assert sp.simplify(Pe.trace()) == 0


def _collinear(points: np.ndarray) -> bool:
    d = points - points[0]
    return bool(np.linalg.matrix_rank(d, tol=1e-12) <= 1)


def test_exercise_8_3_demos_collinear_implies_equal_traces_but_not_conversely():
    col = PRESETS["demo-8.3-collinear"]
    conv = PRESETS["demo-8.3-converse"]
    for p, collinear in ((col, True), (conv, False)):
        Pe, _ = centred(p.points_exact)
        assert sp.simplify((Pe * Pe).trace() - Pe.trace() ** 2) == 0, p.id
        assert _collinear(p.points) is collinear
    Pc, _ = centred(col.points_exact)
    assert Pc.trace() != 0          # the bracket of β vanishes, not merely tr P
    assert np.array_equal(conv.points, PRESETS["exercise-8.2"].points)
    # The converse set stops satisfying tr P² = tr²P in a rotated frame.
    P = (conv.points - conv.points.mean(axis=0)).T
    a = 0.3
    Q = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    QP = Q @ P
    assert abs(np.trace(QP @ QP) - np.trace(QP) ** 2) > 0.1


def test_spherical_demo_keeps_its_fixed_point_at_rest():
    p = PRESETS["demo-8.6-spherical"]
    assert p.fixed_point is not None and np.array_equal(p.fixed_point, [0, 0, 0])
    ex = exact_analysis(p)
    o = sp.Matrix(p.fixed_point_exact)
    w = ex["omega"]
    assert zero_matrix(ex["cd"] + w.cross(o - ex["c"]))
    # Spherical conditions of Exercise 8.6 with O as reference.
    r = [sp.Matrix(x) - o for x in p.points_exact]
    v = [sp.Matrix(x) for x in p.velocities_exact]
    a = [sp.Matrix(x) for x in p.accelerations_exact]
    for i in range(3):
        for j in range(3):
            assert r[i].dot(v[j]) + r[j].dot(v[i]) == 0
            assert a[i].dot(r[j]) + 2 * v[i].dot(v[j]) + r[i].dot(a[j]) == 0


def test_exercise_8_8_zero_accelerations_are_incompatible_and_formulations_disagree():
    p = PRESETS["exercise-8.8"]
    ex = exact_analysis(p)
    assert ex["acc_compatible"] is False
    W = scpm(ex["omega"])
    trace_form = ex["D"].inv() * svect(-W * W * ex["P"])
    assert not same_vector(trace_form, ex["omega_dot"])
    assert same_vector(trace_form, [sp.Rational(-5, 3), sp.Rational(1, 3), sp.Rational(-17, 3)])


# --------------------------------------------------------------------------- malformed files

GOOD = '''\
id = "{stem}"
kind = "example"
number = "8.2.1 (c)"
title = "Cube"
summary = "A test preset."

[body]
shape = "cube"
origin = ["0", "0", "0"]
size = "1"

[data]
points = [["0", "0", "0"], ["0", "1", "0"], ["0", "1", "1"]]
velocities = [["1", "1", "0"], ["0", "1", "1"], ["-1", "0", "1"]]

[[parts]]
label = "a"
question = "Is it compatible?"
answer = "compatible"
expected = true
explanation = "Yes."
'''


def write(tmp_path: Path, text: str, stem: str = "case") -> Path:
    path = tmp_path / f"{stem}.toml"
    path.write_text(text.replace("{stem}", stem), encoding="utf-8")
    return path


def test_the_malformed_file_template_itself_loads(tmp_path):
    p = load_preset(write(tmp_path, GOOD))
    assert p.id == "case" and p.parts[0].compatible is True


def error_of(tmp_path: Path, text: str, stem: str = "case") -> str:
    with pytest.raises(PresetError) as info:
        load_preset(write(tmp_path, text, stem))
    msg = str(info.value)
    assert msg.startswith(f"{stem}.toml: "), msg
    return msg


def test_toml_syntax_error_names_the_file_and_the_line(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('title = "Cube"', 'title = "Cube'))
    assert "TOML syntax error" in msg and re.search(r"line 4\b", msg), msg


def test_missing_title_is_named(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('title = "Cube"\n', ""))
    assert "missing field 'title'" in msg


def test_bad_shape_lists_the_shapes(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('shape = "cube"', 'shape = "sphere"'))
    assert "body.shape: expected one of cube, plate, tetrahedron, ball, mesh, got 'sphere'" in msg


def test_bad_expression_names_the_entry(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('["0", "1", "1"], ["-1"', '["0", "1", "x"], ["-1"'))
    assert "data.velocities[1][2]" in msg and "'x'" in msg, msg


def test_mismatched_counts_are_named(tmp_path):
    msg = error_of(tmp_path, GOOD.replace(', ["-1", "0", "1"]]', "]"))
    assert "data.velocities" in msg and "expected 3 rows" in msg and "got 2" in msg


def test_two_points_are_refused(tmp_path):
    text = GOOD.replace(', ["0", "1", "1"]]', "]").replace(', ["-1", "0", "1"]]', "]")
    msg = error_of(tmp_path, text)
    assert "data.points" in msg and "at least 3 points" in msg


def test_nan_is_refused_with_its_position(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('points = [["0", "0", "0"]', 'points = [["0", nan, "0"]'))
    assert "data.points[0][1]" in msg and "finite" in msg


def test_infinite_expression_value_is_refused(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('points = [["0", "0", "0"]', 'points = [["0", inf, "0"]'))
    assert "data.points[0][1]" in msg


def test_wrong_number_of_components_is_named(tmp_path):
    text = GOOD.replace('["0", "1", "0"], ["0", "1", "1"]]', '["0", "1"], ["0", "1", "1"]]')
    msg = error_of(tmp_path, text)
    assert "data.points[1]" in msg and "3 components" in msg


def test_id_must_match_the_file_name(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('id = "{stem}"', 'id = "other"'))
    assert "id:" in msg and "file name" in msg


def test_unknown_fields_are_refused(tmp_path):
    msg = error_of(tmp_path, GOOD.replace('title = "Cube"', 'title = "Cube"\ntitel = "x"'))
    assert "titel" in msg and "unknown field" in msg
    msg = error_of(tmp_path, GOOD.replace('size = "1"', 'size = "1"\nradius = "2"'))
    assert "body.radius" in msg


def test_bad_kind_and_answer_are_named(tmp_path):
    assert "kind: expected one of example, exercise, demo" in error_of(
        tmp_path, GOOD.replace('kind = "example"', 'kind = "lesson"'))
    msg = error_of(tmp_path, GOOD.replace('answer = "compatible"', 'answer = "angular"'))
    assert "parts[0].answer: expected one of" in msg and "'angular'" in msg


def test_duplicate_part_labels_are_refused(tmp_path):
    extra = '\n[[parts]]\nlabel = "a"\nquestion = "Again?"\nanswer = "text"\nexplanation = "."\n'
    msg = error_of(tmp_path, GOOD + extra)
    assert "parts[1].label" in msg and "duplicate" in msg


def test_expected_value_must_fit_the_answer(tmp_path):
    msg = error_of(tmp_path, GOOD.replace("expected = true", 'expected = ["1", "2", "3"]'))
    assert "parts[0].expected" in msg and "true or false" in msg
    omega = GOOD.replace('answer = "compatible"', 'answer = "omega"')
    msg = error_of(tmp_path, omega.replace("expected = true", 'expected = ["1", "-1", "y"]'))
    assert "parts[0].expected[2]" in msg and "'y'" in msg
    msg = error_of(tmp_path, omega.replace("expected = true", 'expected = ["1", "-1"]'))
    assert "parts[0].expected" in msg and "3 components" in msg


def test_velocity_part_must_name_a_known_point(tmp_path):
    text = GOOD.replace('answer = "compatible"\nexpected = true',
                        'answer = "velocity"\npoint = "P9"\nexpected = ["1", "1", "0"]')
    msg = error_of(tmp_path, text)
    assert "parts[0].point" in msg and "P9" in msg


def test_accelerations_part_needs_accelerations(tmp_path):
    text = GOOD.replace("expected = true", 'of = "accelerations"\nexpected = true')
    msg = error_of(tmp_path, text)
    assert "parts[0].of" in msg


def test_missing_mesh_file_is_named(tmp_path):
    text = GOOD.replace('shape = "cube"\norigin = ["0", "0", "0"]\nsize = "1"',
                        'shape = "mesh"\nfile = "nowhere.stl"')
    msg = error_of(tmp_path, text)
    assert "body.file" in msg and "nowhere.stl" in msg


def test_degenerate_bodies_are_refused(tmp_path):
    plate = GOOD.replace('shape = "cube"\norigin = ["0", "0", "0"]\nsize = "1"',
                         'shape = "plate"\n'
                         'vertices = [["0", "0", "0"], ["1", "1", "1"], ["2", "2", "2"]]')
    assert "body.vertices" in error_of(tmp_path, plate) and "collinear" in error_of(tmp_path, plate)
    msg = error_of(tmp_path, GOOD.replace('size = "1"', 'size = "-1"'))
    assert "body.size" in msg and "positive" in msg


def test_duplicate_ids_across_a_folder_are_impossible_and_load_presets_orders(tmp_path):
    write(tmp_path, GOOD.replace('kind = "example"', 'kind = "demo"'), "zz-demo")
    write(tmp_path, GOOD.replace('number = "8.2.1 (c)"', 'number = "8.10"')
          .replace('kind = "example"', 'kind = "exercise"'), "b-ex10")
    write(tmp_path, GOOD.replace('number = "8.2.1 (c)"', 'number = "8.2"')
          .replace('kind = "example"', 'kind = "exercise"'), "c-ex2")
    write(tmp_path, GOOD, "y-example")
    assert list(load_presets(tmp_path)) == ["y-example", "c-ex2", "b-ex10", "zz-demo"]


def test_a_bad_file_in_a_folder_is_named_by_load_presets(tmp_path):
    write(tmp_path, GOOD, "fine")
    write(tmp_path, GOOD.replace('size = "1"', 'size = "1/0"'), "broken")
    with pytest.raises(PresetError, match=r"^broken\.toml: body\.size"):
        load_presets(tmp_path)


def test_a_menu_title_longer_than_the_box_shows_is_refused_by_name(tmp_path: Path) -> None:
    from scenes.presets import MENU_MAX, PRESETS_DIR, PresetError, load_preset

    text = (PRESETS_DIR / "example-8.2.1c.toml").read_text(encoding="utf-8")
    path = tmp_path / "example-8.2.1c.toml"
    path.write_text(text.replace('menu = "Cube, compatible motion"',
                                 'menu = "' + "x" * (MENU_MAX + 1) + '"'), encoding="utf-8")
    with pytest.raises(PresetError, match=r"example-8\.2\.1c\.toml: menu: expected 1 to 28"):
        load_preset(path)
