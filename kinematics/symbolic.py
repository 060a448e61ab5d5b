"""Exact (sympy) versions of chapter 8's robust formulas, for display.

The live app computes with floats (numpy). When every input is exact — lists of rows of sympy
numbers as returned by :func:`kinematics.expressions.parse_vectors` — these functions give the
same results in closed form, e.g. ``ω = ½(−1, √2, 0)`` for Example 8.3.1.

Notation (chapter 8): the points ``p_i`` (``n ≥ 3`` rows of the input), their centroid
``c = (1/n) Σ p_i`` (8.1), ``P = [p_1 − c … p_n − c]`` (3×n, 8.4), ``Ṗ`` likewise from the
velocities (8.5), ``P̈`` from the accelerations (8.22), ``R = P Pᵀ`` (8.18),
``J = tr(R) 1 − R`` (8.19b), ``vect(A) = ½[a32 − a23, a13 − a31, a21 − a12]ᵀ`` and
``Ω = CPM(ω)``, the cross-product matrix of ``ω``.

Every function returns ``None`` instead of a result when there is no exact answer to show:
an input is inexact (a float) or too complicated, the points are collinear (J singular), or
the computation runs longer than :data:`TIME_BUDGET` seconds (checked between steps; no
threads or signals; ``time_budget=math.inf`` for a caller that bounds the time itself, as
the exact-forms worker processes do with CPU-time signals). Malformed shapes raise
:class:`~kinematics.errors.InputError`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import sympy

from kinematics.errors import InputError
from kinematics.radicals import expression_cost, is_exact, radical_form

__all__ = ["TIME_BUDGET", "exact_omega", "exact_omega_dot", "exact_screw",
           "exact_slowest_speeds"]

TIME_BUDGET = 2.0
"""Seconds after which an exact computation is abandoned (``None``)."""
MAX_ENTRY_COST = 200
"""Inputs whose entries cost more than this (:func:`~kinematics.radicals.expression_cost`)
are not attempted."""
_SINGULAR_TOLERANCE = sympy.Float("1e-40", 50)

_COMPUTE_ERRORS = (ArithmeticError, TypeError, ValueError, AttributeError, RecursionError,
                   sympy.PolynomialError)


class _Timeout(Exception):
    """The time budget ran out."""


class _Clock:
    def __init__(self, budget: float | None = None) -> None:
        self.deadline = time.perf_counter() + (TIME_BUDGET if budget is None else budget)

    def check(self) -> None:
        if time.perf_counter() > self.deadline:
            raise _Timeout


# ---------------------------------------------------------------------------- inputs


def _rows(data: Any, name: str, count: int | None = None) -> list[list[Any]]:
    """Validate the shape of ``data`` (rows of 3 entries) and return it as lists."""
    if isinstance(data, sympy.MatrixBase):
        data = data.tolist()
    if not isinstance(data, Sequence) or isinstance(data, str):
        raise InputError("expected a list of [x, y, z] triples", name)
    rows = []
    for i, row in enumerate(data):
        if not isinstance(row, Sequence) or isinstance(row, str):
            raise InputError("expected [x, y, z] (a list of 3 components)", f"{name}[{i}]")
        if len(row) != 3:
            raise InputError(f"expected 3 components, got {len(row)}", f"{name}[{i}]")
        rows.append(list(row))
    if count is None:
        if len(rows) < 3:
            raise InputError(f"expected at least 3 points, got {len(rows)}", name)
    elif len(rows) != count:
        raise InputError(f"expected {count} rows (one per point), got {len(rows)}", name)
    return rows


def _exact_matrix(rows: list[list[Any]]) -> sympy.Matrix | None:
    """``rows`` as an n×3 sympy Matrix, or None if an entry is inexact or too costly."""
    out: list[list[sympy.Expr]] = []
    for row in rows:
        entries: list[sympy.Expr] = []
        for x in row:
            if not is_exact(x):
                return None
            e = sympy.Integer(int(x)) if not isinstance(x, sympy.Basic) else x
            if expression_cost(e, MAX_ENTRY_COST + 1) > MAX_ENTRY_COST:
                return None
            entries.append(e)
        out.append(entries)
    return sympy.Matrix(out)


def _omega_vector(omega: Any) -> sympy.Matrix | None:
    if not isinstance(omega, (sympy.MatrixBase, Sequence)) or isinstance(omega, str):
        raise InputError("expected ω as 3 components", "omega")
    entries = list(omega)
    if len(entries) != 3:
        raise InputError(f"expected 3 components, got {len(entries)}", "omega")
    m = _exact_matrix([entries])
    return None if m is None else m.T


# ---------------------------------------------------------------------------- algebra


def _simp(e: sympy.Expr, clock: _Clock) -> sympy.Expr:
    """Canonical form: for sums of square roots of integers (the book's data) the exact
    :func:`~kinematics.radicals.radical_form`, in which zero is ``0``; otherwise sympy's
    ``radsimp`` (rationalized denominators), expanded."""
    clock.check()
    if e.is_Rational:
        return e
    form = radical_form(e, clock.check)
    if form is None:
        form = sympy.expand(sympy.radsimp(sympy.sqrtdenest(sympy.expand(e))))
    clock.check()
    return form


def _simp_matrix(m: sympy.Matrix, clock: _Clock) -> sympy.Matrix:
    return m.applyfunc(lambda e: _simp(e, clock))


def _is_negligible(e: sympy.Expr, scale: sympy.Expr, clock: _Clock) -> bool:
    """True if ``e`` (already simplified) is zero, exactly or within 1e-40 of ``scale``."""
    if e == 0:
        return True
    if e.is_Rational:
        return False
    clock.check()
    value = abs(sympy.N(e, 50))
    size = abs(sympy.N(scale, 50))
    return bool(value <= _SINGULAR_TOLERANCE * size)


def _centered(m: sympy.Matrix, clock: _Clock) -> tuple[sympy.Matrix, sympy.Matrix]:
    """Rows ``x_i`` (n×3) → mean ``x̄`` (3×1) and ``[x_1 − x̄ … x_n − x̄]`` (3×n)."""
    n = m.rows
    mean = _simp_matrix(m.T * sympy.ones(n, 1) / n, clock)
    centered = _simp_matrix(m.T - mean * sympy.ones(1, n), clock)
    return mean, centered


def _vect(a: sympy.Matrix) -> sympy.Matrix:
    """``vect(A) = ½[a32 − a23, a13 − a31, a21 − a12]ᵀ``."""
    return sympy.Matrix([a[2, 1] - a[1, 2], a[0, 2] - a[2, 0], a[1, 0] - a[0, 1]]) / 2


def _cpm(w: sympy.Matrix) -> sympy.Matrix:
    """The cross-product matrix ``CPM(w)``: ``CPM(w) x = w × x``."""
    return sympy.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _solve_j(j: sympy.Matrix, rhs: sympy.Matrix, clock: _Clock) -> sympy.Matrix | None:
    """``J⁻¹ rhs`` via the adjugate, or None when ``J`` is singular (collinear points)."""
    det = _simp(j.det(method="berkowitz"), clock)
    scale = _simp(j.trace() / 3, clock) ** 3
    if _is_negligible(det, scale, clock):
        return None
    clock.check()
    x = j.adjugate() * rhs
    return _simp_matrix(x / det, clock)


def _geometry(points: sympy.Matrix, clock: _Clock
              ) -> tuple[sympy.Matrix, sympy.Matrix, sympy.Matrix, sympy.Matrix]:
    """``c`` (8.1), ``P`` (8.4), ``R = P Pᵀ`` (8.18) and ``J = tr(R) 1 − R`` (8.19b)."""
    c, p = _centered(points, clock)
    r = _simp_matrix(p * p.T, clock)
    j = r.trace() * sympy.eye(3) - r
    return c, p, r, j


def _omega(points: sympy.Matrix, velocities: sympy.Matrix, clock: _Clock
           ) -> sympy.Matrix | None:
    _, p, _, j = _geometry(points, clock)
    _, p_dot = _centered(velocities, clock)
    rhs = _simp_matrix(2 * _vect(p_dot * p.T), clock)
    return _solve_j(j, rhs, clock)


def _given_or_robust_omega(w: sympy.Matrix | None, points: sympy.Matrix,
                           velocities: sympy.Matrix | None, clock: _Clock) -> sympy.Matrix | None:
    """The ω given by the caller, else eq. (8.20) from the velocities (None if neither)."""
    if w is not None:
        return w
    return None if velocities is None else _omega(points, velocities, clock)


def _prepare(points: Any, *others: tuple[Any, str]) -> list[sympy.Matrix | None]:
    """Validate the shapes; the exact n×3 matrices (None where an input is inexact)."""
    rows = _rows(points, "points")
    out = [_exact_matrix(rows)]
    for data, name in others:
        out.append(_exact_matrix(_rows(data, name, len(rows))))
    return out


# ---------------------------------------------------------------------------- public API


def exact_omega(points: Any, velocities: Any, *, time_budget: float | None = None
                ) -> sympy.Matrix | None:
    """Exact angular velocity ``ω = 2 J⁻¹ vect(Ṗ Pᵀ)`` — eq. (8.20).

    ``points`` and ``velocities`` are n×3 rows of exact numbers. Returns a 3×1 sympy Matrix,
    or None if the points are collinear (``J`` singular), an input is inexact, or the
    computation exceeds :data:`TIME_BUDGET`.
    """
    pts, vel = _prepare(points, (velocities, "velocities"))
    if pts is None or vel is None:
        return None
    clock = _Clock(time_budget)
    try:
        return _omega(pts, vel, clock)
    except (_Timeout, *_COMPUTE_ERRORS):
        return None


def exact_omega_dot(points: Any, velocities: Any, accelerations: Any,
                    omega: Any = None, *, time_budget: float | None = None
                    ) -> sympy.Matrix | None:
    """Exact angular acceleration ``ω̇ = 2 J⁻¹ vect(P̈ Pᵀ − Ω² R)`` — eq. (8.33).

    ``omega`` is the exact ω (e.g. from :func:`exact_omega`); when omitted it is computed
    from ``points`` and ``velocities`` with eq. (8.20). Returns a 3×1 sympy Matrix or None.
    """
    pts, vel, acc = _prepare(points, (velocities, "velocities"),
                             (accelerations, "accelerations"))
    w = _omega_vector(omega) if omega is not None else None
    if pts is None or acc is None or (omega is not None and w is None):
        return None
    clock = _Clock(time_budget)
    try:
        w = _given_or_robust_omega(w, pts, vel, clock)
        if w is None:
            return None
        _, p, r, j = _geometry(pts, clock)
        _, p_ddot = _centered(acc, clock)
        big_omega = _cpm(w)
        m = _simp_matrix(p_ddot * p.T - big_omega * big_omega * r, clock)
        return _solve_j(j, 2 * _vect(m), clock)
    except (_Timeout, *_COMPUTE_ERRORS):
        return None


def exact_screw(points: Any, velocities: Any, omega: Any = None, *,
                time_budget: float | None = None) -> dict[str, Any] | None:
    """Exact instantaneous screw axis, from eq. (3.70) with the centroid ``c`` as reference.

    With ``ċ`` the mean of the velocities and ``ω`` the angular velocity (computed with
    eq. (8.20) when omitted), the axis point nearest ``c`` is ``q = c + ω × ċ/‖ω‖²`` and the
    point nearest the origin is ``p₀ = q − (q·ω) ω/‖ω‖²`` (``= (Ω ċ − Ω² c)/‖ω‖²``, eq. 3.70).
    Returns a dict:

    * ``point`` — ``p₀`` (3×1 Matrix), the point of the axis nearest the origin;
    * ``direction`` — ``e = ω/‖ω‖`` (3×1 Matrix);
    * ``pitch`` — ``ω·ċ/‖ω‖²`` (a sympy number);
    * ``axis_velocity`` — ``pitch·ω``, the velocity of every point of the axis (3×1).

    None when ``ω = 0`` (no axis), on collinear points, inexact inputs or timeout.
    """
    pts, vel = _prepare(points, (velocities, "velocities"))
    w = _omega_vector(omega) if omega is not None else None
    if pts is None or vel is None or (omega is not None and w is None):
        return None
    clock = _Clock(time_budget)
    try:
        w = _given_or_robust_omega(w, pts, vel, clock)
        if w is None:
            return None
        c, _ = _centered(pts, clock)
        c_dot, _ = _centered(vel, clock)
        norm2 = _simp(w.dot(w), clock)
        if norm2 == 0:
            return None
        q = _simp_matrix(c + w.cross(c_dot) / norm2, clock)
        point = _simp_matrix(q - q.dot(w) * w / norm2, clock)
        direction = _simp_matrix(w / sympy.sqrt(norm2), clock)
        pitch = _simp(w.dot(c_dot) / norm2, clock)
        axis_velocity = _simp_matrix(pitch * w, clock)
        min_speed = _simp(sympy.Abs(pitch) * sympy.sqrt(norm2), clock)
    except (_Timeout, *_COMPUTE_ERRORS):
        return None
    return {"point": point, "direction": direction, "pitch": pitch,
            "axis_velocity": axis_velocity, "min_speed": min_speed}


def exact_wrench(points: Any, moments: Any, *, time_budget: float | None = None
                 ) -> dict[str, Any] | None:
    """Exact force, line of action and least moment from moments n_k (Exercises 8.10–8.11).

    With n_k = n_O + p_k × f the moments form a velocity-like field with ω = −f, so
    f = −2 J⁻¹ vect(M Pᵀ) (robust counterpart of D f = −vect(M)), and the line of action of
    least moment is that field's screw axis (3.70). Returns ``force``, ``line_point`` (nearest
    the origin), ``line_direction`` (f/‖f‖), ``min_moment`` ((n·f/‖f‖²) f) and ``pitch``; None
    when f = 0, on collinear points, inexact inputs or timeout.
    """
    w = exact_omega(points, moments, time_budget=time_budget)
    if w is None:
        return None
    screw = exact_screw(points, moments, w, time_budget=time_budget)
    if screw is None:
        return None
    return {"force": -w, "line_point": screw["point"], "line_direction": -screw["direction"],
            "min_moment": screw["axis_velocity"], "pitch": -screw["pitch"]}


def exact_slowest_speeds(velocities: Any, *, time_budget: float | None = None
                         ) -> dict[tuple[int, ...], Any] | None:
    """Exact speeds where a body's slowest points can be, from the data alone: keyed ``(i,)``
    the speed ‖ṗᵢ‖ of data point i (the slowest point a vertex there: Example 8.3.1 (c),
    (4 − √3)/4 at P2), keyed ``(i, j)`` the least speed on the line through data points i and
    j (the slowest point inside the edge PᵢPⱼ: Exercise 8.1 (e), √2/2 at the midpoint of
    P1P2). The velocity is affine along the line, ṗᵢ + s(ṗⱼ − ṗᵢ), so its least squared
    length is ‖ṗᵢ‖² − (ṗᵢ·d)²/‖d‖², d = ṗⱼ − ṗᵢ (‖ṗᵢ‖ when d = 0: a line parallel to the
    axis). For up to 4 points (6 lines); None for more, on inexact inputs or timeout."""
    vel = _exact_matrix(_rows(velocities, "velocities"))
    if vel is None or vel.rows > 4:
        return None
    clock = _Clock(time_budget)
    out: dict[tuple[int, ...], Any] = {}
    try:
        rows = [vel.row(i).T for i in range(vel.rows)]
        for i, v in enumerate(rows):
            out[(i,)] = _simp(sympy.sqrt(_simp(v.dot(v), clock)), clock)
        for i in range(len(rows)):
            for j in range(i + 1, len(rows)):
                d = rows[j] - rows[i]
                dd = _simp(d.dot(d), clock)
                if dd == 0:
                    out[(i, j)] = out[(i,)]
                    continue
                vd = _simp(rows[i].dot(d), clock)
                least2 = _simp(rows[i].dot(rows[i]) - vd * vd / dd, clock)
                out[(i, j)] = _simp(sympy.sqrt(least2), clock)
    except (_Timeout, *_COMPUTE_ERRORS):
        return None
    return out
