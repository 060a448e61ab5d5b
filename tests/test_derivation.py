"""The derivation, step by step: the book's printed matrices (errata applied), exact when the
data are exact and decimals otherwise, verdicts agreeing with the core, offending entries
marked, and plain data a process pool can carry."""

from __future__ import annotations

import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import analyze
from kinematics.derivation import STEP_KEYS, SYMBOLS, Derivation, Reason, Status, derive
from kinematics.errors import KinematicsError
from scenes.presets import load_presets
from tests.rigid import random_rigid_motion

PRESETS = load_presets()
r2, r3, r6 = sp.sqrt(2), sp.sqrt(3), sp.sqrt(6)
R = sp.Rational


def of(pid: str, exact: bool = True) -> Derivation:
    p = PRESETS[pid]
    if p.moments is not None:
        field = p.moments_text if exact else p.moments.tolist()
        return derive(p.points_text if exact else p.points.tolist(), field, kind="wrench")
    assert p.velocities is not None
    acc: object = p.accelerations_text
    if not exact:
        acc = None if p.accelerations is None else p.accelerations.tolist()
    return derive(p.points_text if exact else p.points.tolist(),
                  p.velocities_text if exact else p.velocities.tolist(), acc)


CUBE = of("example-8.2.1c")
PLATE = of("example-8.3.1")


def value(d: Derivation, step: str, key: str) -> sp.Matrix:
    """A quantity's values (floats) as a matrix."""
    return sp.Matrix(d.step(step).quantity(key).values)


def same(d: Derivation, step: str, key: str, book: sp.Matrix | list) -> None:
    """The quantity equals the book's matrix, to 1e-14 (its floats; exactness is tested by
    the text below)."""
    got = np.array(value(d, step, key), dtype=float)
    want = np.array(sp.Matrix(book).evalf(30), dtype=float).reshape(got.shape)
    assert np.allclose(got, want, atol=1e-14, rtol=0), (step, key, got, want)


def col(*entries: object) -> sp.Matrix:
    return sp.Matrix(entries)


# ----------------------------------------------------------------------------- the book


def test_example_8_2_1c_matrices_and_system_as_printed() -> None:
    d = CUBE
    assert d.exact and [s.key for s in d.steps] == list(STEP_KEYS[:6])
    same(d, "centroid", "c", col(0, R(2, 3), R(1, 3)))
    same(d, "centroid", "c_dot", col(0, R(2, 3), R(2, 3)))
    same(d, "matrices", "P", sp.Matrix([[0, 0, 0], [-2, 1, 1], [-1, -1, 2]]) / 3)
    same(d, "matrices", "P_dot", sp.Matrix([[3, 0, -3], [1, 1, -2], [-2, 1, 1]]) / 3)
    same(d, "compatibility", "PtPd", sp.Matrix([[0, -1, 1], [1, 0, -1], [-1, 1, 0]]) / 3)
    assert d.step("compatibility").status is Status.COMPATIBLE
    same(d, "trace_form", "D", sp.Matrix([[3, 0, 0], [2, 2, -1], [1, 1, 1]]) / 6)
    same(d, "trace_form", "vect_Pd", col(3, -1, 1) / 6)
    same(d, "trace_form", "omega_trace", col(1, -1, 1))
    assert d.step("trace_form").rows == (
        "3ω₁ = 3", "2ω₁ + 2ω₂ − ω₃ = −1", "ω₁ + ω₂ + ω₃ = 1")
    assert d.step("trace_form").quantity("D").text == "⅙[[3, 0, 0], [2, 2, −1], [1, 1, 1]]"
    same(d, "robust", "Pdt_omega", col(0, 0, 0))  # Theorem 8.2.1, the book's verification


def test_example_8_2_2_robust_form_with_the_erratum_on_j() -> None:
    d = of("example-8.2.2")
    same(d, "robust", "R", sp.Matrix([[0, 0, 0], [0, 2, 1], [0, 1, 2]]) / 3)
    book_j = sp.Matrix([[4, 0, 0], [0, 2, -1], [0, -1, 2]]) / 6  # printed as J: it is ½J
    same(d, "robust", "J", 2 * book_j)
    book_j_inv = sp.Matrix([[3, 0, 0], [0, 8, 4], [0, 4, 8]]) / 2  # the inverse of ½J
    same(d, "robust", "J_inv", book_j_inv / 2)
    same(d, "robust", "PdPt", sp.Matrix([[0, -3, -3], [0, -1, -2], [0, 2, 1]]) / 3)
    same(d, "robust", "vect_PdPt", col(4, -3, 3) / 6)
    same(d, "robust", "omega", col(1, -1, 1))
    # The system is ½J ω = vect(ṖPᵀ): the book's "J" is its matrix.
    assert d.step("robust").rows == ("4ω₁ = 4", "2ω₂ − ω₃ = −3", "−ω₂ + 2ω₃ = 3")


def test_example_8_3_1_exact_entries_as_the_book_prints_them() -> None:
    d = PLATE
    same(d, "matrices", "P", sp.Matrix([[3, 0, -3], [-r3, 2 * r3, -r3], [0, 0, 0]]) / 6)
    same(d, "centroid", "c_dot", col(0, 0, (12 - r3) / 12))
    same(d, "matrices", "P_dot",
         sp.Matrix([[0, 0, 0], [0, 0, 0], [r3 - 3 * r2, -2 * r3, r3 + 3 * r2]]) / 12)
    same(d, "compatibility", "PtPd", sp.zeros(3, 3))
    same(d, "trace_form", "D",
         sp.Matrix([[2 * r3, 0, 3], [r3, 3, r3], [0, 0, 3 + 2 * r3]]) / 12)
    same(d, "trace_form", "vect_Pd", col(-2 * r3, -r3 + 3 * r2, 0) / 24)
    same(d, "trace_form", "omega_trace", col(-1, r2, 0) / 2)
    same(d, "screw_axis", "w2", [[R(3, 4)]])
    same(d, "screw_axis", "Omega_cd", (12 - r3) / 24 * col(r2, 1, 0))
    same(d, "screw_axis", "p0", (12 - r3) / 18 * col(r2, 1, 0))
    # The text is the book's layout: the rational factor in front, radicals in the entries.
    assert d.step("trace_form").quantity("D").text == (
        "1/12·[[2√3, 0, 3], [√3, 3, √3], [0, 0, 3 + 2√3]]")
    assert d.step("matrices").quantity("P").text == "⅙[[3, 0, −3], [−√3, 2√3, −√3], [0, 0, 0]]"
    assert d.step("matrices").quantity("P_dot").text == (
        "1/12·[[0, 0, 0], [0, 0, 0], [√3 − 3√2, −2√3, 3√2 + √3]]")
    rows = d.step("trace_form").rows
    assert rows[0] == "2√3ω₁ + 3ω₃ = −√3" and rows[2] == "(3 + 2√3)ω₃ = 0"
    assert rows[1] == "√3ω₁ + 3ω₂ + √3ω₃ = (3√2 − √3)/2"
    ml = d.step("trace_form").quantity("D").mathml
    assert "<msqrt><mn>3</mn></msqrt>" in ml and "<mfrac>" in ml and "<mtable>" in ml


def test_example_8_3_1_accelerations_with_the_recomputed_first_row_of_w() -> None:
    d = PLATE
    same(d, "acc_matrices", "c_ddot", col(-r6 / 24, -r3 / 24, 0))
    same(d, "acc_matrices", "P_ddot", sp.Matrix([
        [-6 + 4 * r3 + r6, -8 * r3 - 2 * r6, 6 + 4 * r3 + r6],
        [12 - 3 * r2 + r3, -2 * r3, -12 + 3 * r2 + r3], [0, 0, 0]]) / 24)
    same(d, "acc_compatibility", "PtPdd", sp.Matrix([
        [-21 + 6 * r6, 6 - 24 * r3 - 6 * r6, 15 + 24 * r3],
        [6 + 24 * r3 - 6 * r6, -12, 6 - 24 * r3 + 6 * r6],
        [15 - 24 * r3, 6 + 24 * r3 + 6 * r6, -21 - 6 * r6]]) / 144)
    same(d, "acc_compatibility", "PdtPd", sp.Matrix([
        [21 - 6 * r6, -6 + 6 * r6, -15], [-6 + 6 * r6, 12, -6 - 6 * r6],
        [-15, -6 - 6 * r6, 21 + 6 * r6]]) / 144)
    same(d, "acc_compatibility", "acc_conditions", sp.zeros(3, 3))
    assert d.step("acc_compatibility").status is Status.COMPATIBLE
    same(d, "acc_trace_form", "Omega", sp.Matrix([[0, 0, r2], [0, 0, 1], [-r2, -1, 0]]) / 2)
    same(d, "acc_trace_form", "Omega2", sp.Matrix([[-2, -r2, 0], [-r2, -1, 0], [0, 0, -3]]) / 4)
    same(d, "acc_trace_form", "Omega2P", sp.Matrix([
        [-6 + r6, -2 * r6, 6 + r6], [-3 * r2 + r3, -2 * r3, 3 * r2 + r3], [0, 0, 0]]) / 24)
    # W = P̈ − Ω²P: the first row is garbled in the text; recomputed from the rows above.
    same(d, "acc_trace_form", "W",
         sp.Matrix([[4 * r3, -8 * r3, 4 * r3], [12, 0, -12], [0, 0, 0]]) / 24)
    same(d, "acc_trace_form", "vect_W", col(3, r3, 3 + 2 * r3) / 12)
    same(d, "acc_trace_form", "omega_dot_trace", col(0, 0, 1))
    assert d.step("acc_trace_form").rows == (
        "2√3ω̇₁ + 3ω̇₃ = 3", "√3ω̇₁ + 3ω̇₂ + √3ω̇₃ = √3", "(3 + 2√3)ω̇₃ = 3 + 2√3")
    same(d, "acc_robust", "Wt_omega_dot", col(0, 0, 0))  # Theorem 8.3.1 (with W, not Ṗ)


def test_example_8_3_2_robust_acceleration_with_the_erratum_on_omega_squared_r() -> None:
    d = of("example-8.3.2")
    same(d, "robust", "R", sp.diag(1, 1, 0) / 2)
    same(d, "robust", "J", sp.diag(1, 1, 2) / 2)       # printed correctly here
    same(d, "acc_robust", "PddPt",
         sp.Matrix([[-2, -4 - r2, 0], [4 - r2, -1, 0], [0, 0, 0]]) / 8)
    book = sp.Matrix([[2, r2, 0], [r2, 1, 0], [0, 0, 0]]) / 8  # printed with the wrong sign
    same(d, "acc_robust", "Omega2R", -book)
    same(d, "acc_robust", "WPt", sp.Matrix([[0, -1, 0], [1, 0, 0], [0, 0, 0]]) / 2)
    same(d, "acc_robust", "vect_WPt", col(0, 0, R(1, 2)))
    same(d, "acc_robust", "omega_dot", col(0, 0, 1))


# ----------------------------------------------------------------------------- verdicts


def test_singular_trace_forms_say_why() -> None:
    d = of("exercise-8.2")
    tf = d.step("trace_form")
    assert tf.status is Status.SINGULAR and tf.reason is Reason.TRACE_BRACKET
    assert tf.quantity("trP2").text == tf.quantity("tr2P").text == "4"
    assert tf.system is None and d.step("robust").status is Status.SOLVED
    same(d, "robust", "J", sp.Matrix([[4, 1, -2], [1, 4, 1], [-2, 1, 4]]) * R(4, 3))
    assert of("demo-8.12-rotated-frame").step("trace_form").reason is Reason.TRACE_ZERO
    col_d = of("demo-8.3-collinear")
    assert col_d.step("trace_form").reason is Reason.COLLINEAR
    assert col_d.step("robust").status is Status.UNDETERMINED
    assert col_d.step("screw_axis").status is Status.UNDETERMINED
    four = derive([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                  [[0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, 0, 0]])
    assert four.step("trace_form").reason is Reason.NOT_THREE_POINTS
    same(four, "robust", "omega", col(0, 0, 1))


def test_incompatible_data_mark_the_offending_entries() -> None:
    d = of("example-8.2.1a")
    step = d.step("compatibility")
    assert step.status is Status.INCOMPATIBLE
    q = step.quantity("PtPd")
    s = np.array(q.values) + np.array(q.values).T
    assert set(q.marked) == {(i, j) for i in range(3) for j in range(3) if abs(s[i, j]) > 0}
    assert q.mathml.count('data-marked="true"') == len(q.marked) > 0
    assert "(1, 2)" in step.note and d.step("robust").reason is Reason.FIT
    acc = of("exercise-8.8").step("acc_compatibility")
    assert acc.status is Status.INCOMPATIBLE and len(acc.quantity("acc_conditions").marked) == 9
    assert of("example-8.2.1c").step("compatibility").quantity("PtPd").marked == ()


def test_the_wrench_of_exercise_8_11() -> None:
    d = of("exercise-8.11")
    assert d.kind == "wrench" and d.exact
    same(d, "centroid", "n_bar", col(r2 / 12, 0, 0))
    same(d, "trace_form", "force_trace", col(0, r3 / 3, r6 / 3))
    same(d, "robust", "force", col(0, r3 / 3, r6 / 3))
    same(d, "screw_axis", "n0", col(-r2 / 4, 0, 0))
    same(d, "screw_axis", "x0", col(0, r3 / 6, -r6 / 12))
    same(d, "screw_axis", "min_moment", col(0, 0, 0))
    assert d.step("trace_form").rows[2] == "√3f₃ = √2"


def test_exact_and_float_derivations_agree_on_every_preset() -> None:
    for pid in PRESETS:
        exact, floats = of(pid), of(pid, exact=False)
        assert exact.exact and not floats.exact
        assert [s.key for s in exact.steps] == [s.key for s in floats.steps], pid
        for a, b in zip(exact.steps, floats.steps, strict=True):
            assert (a.status, a.reason) == (b.status, b.reason), (pid, a.key)
            assert [q.key for q in a.quantities] == [q.key for q in b.quantities], (pid, a.key)
            for qa, qb in zip(a.quantities, b.quantities, strict=True):
                size = max(1.0, float(np.max(np.abs(qa.values))))
                assert np.allclose(qa.values, qb.values, atol=1e-12 * size, rtol=0), (
                    pid, qa.key)
                assert set(qa.marked) == set(qb.marked), (pid, qa.key)


def test_every_quantity_key_has_a_symbol() -> None:
    for pid in PRESETS:
        for step in of(pid, exact=False).steps:
            for q in step.quantities:
                assert q.key in SYMBOLS and q.symbol == SYMBOLS[q.key][0]


def test_float_data_show_decimals_without_round_off_noise() -> None:
    d = of("example-8.3.1", exact=False)
    assert not d.exact
    q = d.step("acc_compatibility").quantity("acc_conditions")
    assert q.text == "[[0, 0, 0], [0, 0, 0], [0, 0, 0]]"
    assert d.step("trace_form").quantity("omega_trace").text == "(−0.5, 0.707107, 0)"
    assert of("exercise-8.11", exact=False).step("screw_axis").quantity("pitch").text == "0"


def test_a_timeout_falls_back_to_decimals_and_says_so() -> None:
    p = PRESETS["example-8.3.1"]
    d = derive(p.points_text, p.velocities_text, p.accelerations_text, budget=1e-6)
    assert not d.exact and "budget" in d.fallback
    assert d.step("acc_robust").status is Status.SOLVED


@pytest.mark.parametrize(("args", "kwargs", "where"), [
    (([[0, 0, 0], [1, 0, 0]], [[0, 0, 0], [0, 0, 0]]), {}, "points"),
    (([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, "x"], [0, 0, 0]]), {},
     "velocities[1][2]"),
    (([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 0]]), {}, "velocities"),
    (([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0], [0, 0, 0]]), {}, "velocities[1]"),
    (([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, float("nan"), 0], [0, 0, 0]]), {},
     "velocities[1][1]"),
    (([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [["__import__('os')", 0, 0], [0, 0, 0], [0, 0, 0]]),
     {}, "velocities[0][0]"),
    (([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0]] * 3), {"kind": "spin"}, "kind"),
])
def test_bad_input_names_the_entry(args: tuple, kwargs: dict, where: str) -> None:
    with pytest.raises(KinematicsError) as info:
        derive(*args, **kwargs)
    assert getattr(info.value, "where", None) == where


# ----------------------------------------------------------------------------- properties


@settings(max_examples=40, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), scale=st.sampled_from([1e-3, 1.0, 1e3]))
def test_random_rigid_motions_derive_compatible_with_the_true_omega(seed: int,
                                                                   scale: float) -> None:
    m = random_rigid_motion(seed, 3, scale)
    d = derive(m.points.tolist(), m.velocities.tolist(), m.accelerations.tolist())
    assert d.step("compatibility").status is Status.COMPATIBLE
    assert d.step("acc_compatibility").status is Status.COMPATIBLE
    omega = np.array(d.step("robust").quantity("omega").values).ravel()
    omega_dot = np.array(d.step("acc_robust").quantity("omega_dot").values).ravel()
    assert np.allclose(omega, m.omega, rtol=1e-8, atol=1e-8 * np.linalg.norm(m.omega))
    assert np.allclose(omega_dot, m.omega_dot, rtol=1e-7,
                       atol=1e-7 * np.linalg.norm(m.omega_dot))
    a = analyze(m.points, m.velocities, m.accelerations)
    assert (d.step("trace_form").status is Status.SINGULAR) == a.trace_form.singular
    # Broken rigidity: one velocity pushed along the line to another point.
    v = m.velocities.copy()
    v[1] += 0.3 * scale * np.linalg.norm(m.omega) * (m.points[1] - m.points[0])
    bad = derive(m.points.tolist(), v.tolist())
    step = bad.step("compatibility")
    assert step.status is Status.INCOMPATIBLE and (0, 1) in step.quantity("PtPd").marked


# ----------------------------------------------------------------------------- plain data


def test_a_derivation_is_plain_data_that_a_process_pool_carries() -> None:
    p = PRESETS["example-8.3.1"]
    assert p.velocities_text is not None and p.accelerations_text is not None
    args = ([list(r) for r in p.points_text], [list(r) for r in p.velocities_text],
            [list(r) for r in p.accelerations_text])
    with ProcessPoolExecutor(max_workers=1) as pool:
        remote = pool.submit(derive, *args).result(timeout=120)
    assert remote == PLATE
    assert pickle.loads(pickle.dumps(PLATE)) == PLATE
