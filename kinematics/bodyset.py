"""The points of a rigid body that have minimum speed (Example 8.3.1 (c), Exercise 8.1 (e)).

For a rigid-body motion with angular velocity ω, the velocity of a point X splits into a
component along the instantaneous screw axis (ISA), of the same magnitude s0 = pitch·‖ω‖ for
every point, and a component normal to it, of magnitude ‖ω‖ d(X), d(X) being the distance
from X to the ISA.  The speed is therefore

    ‖ẋ‖ = sqrt(s0² + ‖ω‖² d(X)²),

which grows with the distance from the ISA (eq. 3.70 ff.).  The points of a *body* with
minimum speed are thus the body points nearest the ISA:

* if the ISA meets the body: the part of the ISA inside the body (``"segment_on_axis"``);
* otherwise the body point(s) nearest the ISA — a single point (``"point"``), or a segment
  parallel to the axis when an edge or a face of the body is parallel to it
  (``"segment_near_axis"``).

The body is a closed (watertight, consistently oriented) triangle mesh.  The general method is
vectorised over the faces; a small convex solid (a box, a tetrahedron) is instead clipped
against its few face planes on Python floats, where numpy's cost per call would be most of the
work.  All tolerances are relative to the body's bounding-box diagonal,
so the answer is the same in millimetres and in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import vec3
from .errors import InputError

__all__ = [
    "BodyElement",
    "ClosedMesh",
    "MinSpeedSet",
    "Polygon",
    "Sphere",
    "element_on_mesh",
    "polygon_min_speed_set",
    "slowest",
    "sphere_min_speed_set",
    "closed_mesh",
    "min_speed_set",
    "EmptyMeshError",
    "OpenMeshError",
    "DegenerateMeshError",
    "ZeroAxisDirectionError",
    "RELATIVE_TOLERANCE",
]

#: Lengths below ``RELATIVE_TOLERANCE`` × (bounding-box diagonal of the body) count as zero.
RELATIVE_TOLERANCE = 1e-9


class EmptyMeshError(InputError):
    """The body mesh has no vertices or no faces."""


class OpenMeshError(InputError):
    """The body mesh is not closed (holes) or its faces are not consistently oriented."""


class DegenerateMeshError(InputError):
    """The body mesh has zero extent (all its vertices coincide)."""


class ZeroAxisDirectionError(InputError):
    """The direction of the screw axis is the zero vector."""


@dataclass(frozen=True)
class BodyElement:
    """Which element of the body the slowest points are (typed, for the UI to word).

    kind
        ``"vertex"`` (one corner), ``"edge"`` (a point or a piece of an edge between two
        corners), ``"face"`` (a point or a piece inside a flat face), ``"surface"`` (a point of
        a curved surface: the sphere) or ``"interior"`` (the screw axis crosses the body: the
        slowest points are inside it, on the axis).
    corners
        (k, 3) the corners of the element: 1 for a vertex, 2 for an edge (its end points),
        the polygon's corners for a face when they are known, (0, 3) otherwise.
    data_points
        for each corner, the index of the data point at that corner (None: no data point
        there); filled by :func:`slowest`.
    """

    kind: str
    corners: np.ndarray
    data_points: tuple[int | None, ...] = ()


@dataclass(frozen=True)
class MinSpeedSet:
    """The set of body points with minimum speed.

    kind
        ``"segment_on_axis"`` (the ISA meets the body), ``"segment_near_axis"`` (an edge or a
        face parallel to the ISA is nearest it) or ``"point"``.
    points
        (2, 3) end points of the segment (for a non-convex body: its longest piece), or
        (1, 3) the single point.
    distance
        distance from the set to the ISA (0 when the ISA meets the body).
    segments
        (k, 2, 3) every piece of the set along the line, ordered along the axis direction
        (k = 1 for a convex body; for a non-convex one the line may cross the body several
        times); equal to ``points[None]`` for a convex body, (0, 2, 3) for ``"point"``.
    """

    kind: str
    points: np.ndarray
    distance: float
    segments: np.ndarray
    element: BodyElement | None = None
    """Which element of the body the set is (None: not classified)."""
    speed: float | None = None
    """The body's minimum speed, √((pitch·‖ω‖)² + ‖ω‖² distance²) (set by :func:`slowest`)."""


# --------------------------------------------------------------------------- validation


def _as_finite(value, name: str, shape_msg: str, ndim: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected {shape_msg} of numbers ({exc})", name) from None
    if arr.ndim != ndim or arr.shape[-1] != 3:
        raise InputError(f"expected {shape_msg}, got shape {arr.shape}", name)
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = np.argwhere(bad)[0]
        where = name + "".join(f"[{i}]" for i in idx)
        raise InputError(f"is {arr[tuple(idx)]}; every coordinate must be a finite number", where)
    return arr


def _validate_mesh(vertices, faces):
    try:
        f = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected an (F, 3) array of vertex indices ({exc})", "faces") from None
    if np.size(vertices) == 0:
        raise EmptyMeshError("the body mesh has no vertices", "vertices")
    if f.size == 0:
        raise EmptyMeshError("the body mesh has no faces", "faces")
    v = _as_finite(vertices, "vertices", "a (V, 3) array", 2)
    if f.ndim != 2 or f.shape[1] != 3:
        raise InputError(f"expected an (F, 3) array of vertex indices, got shape {f.shape}",
                         "faces")
    if not np.issubdtype(f.dtype, np.integer):
        integral = (np.issubdtype(f.dtype, np.floating) and bool(np.all(np.isfinite(f)))
                    and bool(np.all(f == np.round(f))))
        if integral:
            f = f.astype(np.int64)
        else:
            raise InputError("vertex indices must be integers", "faces")
    f = f.astype(np.int64, copy=False)
    lo, hi = int(f.min()), int(f.max())
    if lo < 0 or hi >= len(v):
        bad = lo if lo < 0 else hi
        raise InputError(f"vertex index {bad} is out of range 0..{len(v) - 1}", "faces")
    return v, f


def _validate_axis(axis_point, axis_direction):
    a = _as_finite(axis_point, "axis_point", "a 3-vector", 1)
    d = _as_finite(axis_direction, "axis_direction", "a 3-vector", 1)
    big = np.abs(d).max()
    if big == 0.0:
        raise ZeroAxisDirectionError(
            "is the zero vector; the screw axis needs a nonzero direction (e.g. ω)",
            "axis_direction")
    x, y, z = (float(c) / big for c in d)  # rescale first: no underflow / overflow
    n = math.sqrt(x * x + y * y + z * z)
    return a, np.array([x / n, y / n, z / n])


def _is_closed(f: np.ndarray, nv: int) -> bool:
    """True iff the mesh is closed and consistently oriented: the directed edges a→b, as a
    multiset, equal their reverses b→a (then the generalized winding number is an integer off
    the surface).  Non-manifold edges are fine."""
    a = f.reshape(-1)
    b = f[:, [1, 2, 0]].reshape(-1)
    keep = a != b                                   # a repeated index: a zero-length edge
    a, b = a[keep], b[keep]
    return bool(np.array_equal(np.sort(a * nv + b), np.sort(b * nv + a)))


def _closed_faces(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The faces, checked to form a closed, consistently oriented mesh.

    A mesh stored with duplicated vertices (one copy per face, as in STL files or "flat
    shaded" meshes) is accepted: coincident vertices are merged before the check.
    """
    if _is_closed(f, len(v)):
        return f
    _, first, inverse = np.unique(v, axis=0, return_index=True, return_inverse=True)
    merged = first[inverse.reshape(-1)][f]       # each vertex → its first coincident copy
    if not _is_closed(merged, len(v)):
        raise OpenMeshError(
            "the body mesh is not closed: some of its edges are open (a hole) or "
            "inconsistently oriented; the minimum-speed set is defined for a closed, "
            "consistently oriented mesh (repair it, e.g. with trimesh.repair.fill_holes and "
            "trimesh.repair.fix_normals)",
            "faces")
    return merged


# --------------------------------------------------------------------------- geometry kernels
# 2D quantities are kept as separate x / y arrays of shape (F, 3): per face, per edge j
# (from vertex j to vertex j+1 mod 3), which keeps the per-call cost of numpy low.

_NEXT = [1, 2, 0]


def _edge_terms(ax: np.ndarray, ay: np.ndarray):
    """For face-edge start points (ax, ay) relative to a 2D point: the parameter s ∈ [0, 1] of the
    point of each edge nearest that point, its squared distance, and cross(start, end), twice
    the signed area of the triangle (point, start, end)."""
    bx, by = ax[:, _NEXT], ay[:, _NEXT]
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    # A zero-length edge has dx = dy = 0, hence s = −0 / 1 = 0. Clipped by two ufuncs:
    # np.clip's wrappers cost more than the work on these (F, 3) arrays.
    s = -(ax * dx + ay * dy) / np.where(dd > 0.0, dd, 1.0)
    np.maximum(s, 0.0, out=s)
    np.minimum(s, 1.0, out=s)
    nx, ny = ax + s * dx, ay + s * dy
    return s, nx * nx + ny * ny, ax * by - ay * bx


def _point_triangle_distance(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Distance from points p (n, 3) to triangles tri (n, 3, 3), pairwise."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    n = np.cross(b - a, c - a)
    nn = np.sqrt(np.einsum("ij,ij->i", n, n))
    best = np.full(len(p), np.inf)
    ok = nn > 0.0
    if ok.any():
        nh = n[ok] / nn[ok, None]
        h = np.einsum("ij,ij->i", p[ok] - a[ok], nh)
        foot = p[ok] - h[:, None] * nh
        inside = np.ones(int(ok.sum()), dtype=bool)
        for x0, x1 in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("ij,ij->i", np.cross(x1[ok] - x0[ok], foot - x0[ok]), nh) >= 0.0
        best[ok] = np.where(inside, np.abs(h), np.inf)
    for x0, x1 in ((a, b), (b, c), (c, a)):
        d = x1 - x0
        dd = np.einsum("ij,ij->i", d, d)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(dd > 0.0, np.einsum("ij,ij->i", p - x0, d) / dd, 0.0)
        np.clip(s, 0.0, 1.0, out=s)
        r = p - x0 - s[:, None] * d
        best = np.minimum(best, np.sqrt(np.einsum("ij,ij->i", r, r)))
    return best


def _winding_numbers_on_axis(X: np.ndarray, Y: np.ndarray, T: np.ndarray,
                             heights: np.ndarray) -> np.ndarray:
    """Generalized winding number of the closed mesh (face vertex coordinates X, Y, T of shape
    (F, 3), in a frame whose t axis is the line) at the points (0, 0, h) of that line
    (solid angles by the Van Oosterom–Strackee formula)."""
    Z = T[None, :, :] - heights[:, None, None]                      # (M, F, 3)
    x, y = X[None], Y[None]
    L = np.sqrt(x * x + y * y + Z * Z)
    x0, x1, x2 = X[:, 0], X[:, 1], X[:, 2]
    y0, y1, y2 = Y[:, 0], Y[:, 1], Y[:, 2]
    z0, z1, z2 = Z[..., 0], Z[..., 1], Z[..., 2]
    l0, l1, l2 = L[..., 0], L[..., 1], L[..., 2]
    det = (x0 * (y1 * z2 - z1 * y2) - y0 * (x1 * z2 - z1 * x2) + z0 * (x1 * y2 - y1 * x2))
    d01 = x0 * x1 + y0 * y1 + z0 * z1
    d12 = x1 * x2 + y1 * y2 + z1 * z2
    d20 = x2 * x0 + y2 * y0 + z2 * z0
    den = l0 * l1 * l2 + d01 * l2 + d12 * l0 + d20 * l1
    return np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)


# --------------------------------------------------------------------------- main function


@dataclass(frozen=True)
class _Triangles:
    """Per-face quantities of a mesh that depend on the mesh alone (computed once, used by
    :func:`element_on_mesh` on every call): the corners, the edge vectors, their squared
    lengths, the unit face normals (0 for a face of zero area) and, per edge, the in-plane
    normal ``n × d`` that points into the face."""

    corners: np.ndarray      # (F, 3 corners, 3)
    edges: np.ndarray        # (F, 3 edges, 3): corner j+1 − corner j
    edge_dd: np.ndarray      # (F, 3)
    normals: np.ndarray      # (F, 3), unit or 0
    inward: np.ndarray       # (F, 3 edges, 3)
    proper: np.ndarray       # (F,) the face has an area


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (np.cross's cost, moveaxis and all, is mostly overhead on
    the small arrays used here)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors: the same products as np.cross, without its cost per call
    (a plate's slowest points take a few of them at every drag step)."""
    return np.array(vec3.cross(a.tolist(), b.tolist()))


def _frame_along(e: np.ndarray) -> np.ndarray:
    """The columns (u, w, e) of a right-handed orthonormal frame whose third axis is the unit
    vector ``e``: u = e × h / ‖e × h‖, h the coordinate axis along e's smallest component
    (the first of equal ones), and w = e × u. Computed on Python floats: for three
    components, numpy's cost per call would be most of the work."""
    ex, ey, ez = (float(x) for x in e)
    ax, ay, az = abs(ex), abs(ey), abs(ez)
    if ax <= ay and ax <= az:       # h = x: e × h = (0, ez, −ey)
        ux, uy, uz = 0.0, ez, -ey
    elif ay <= az:                  # h = y: (−ez, 0, ex)
        ux, uy, uz = -ez, 0.0, ex
    else:                           # h = z: (ey, −ex, 0)
        ux, uy, uz = ey, -ex, 0.0
    n = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / n, uy / n, uz / n
    wx, wy, wz = ey * uz - ez * uy, ez * ux - ex * uz, ex * uy - ey * ux
    return np.array([[ux, wx, ex], [uy, wy, ey], [uz, wz, ez]])


def _triangles(v: np.ndarray, f: np.ndarray) -> _Triangles:
    corners = v[f]
    edges = corners[:, _NEXT] - corners
    n = _cross(edges[:, 0], corners[:, 2] - corners[:, 0])
    nn = np.sqrt(np.einsum("ij,ij->i", n, n))
    proper = nn > 0.0
    normals = np.zeros_like(n)
    normals[proper] = n[proper] / nn[proper, None]
    inward = _cross(np.broadcast_to(normals[:, None], edges.shape), edges)
    return _Triangles(corners, edges, np.einsum("fkj,fkj->fk", edges, edges), normals,
                      inward, proper)


@dataclass(frozen=True)
class ClosedMesh:
    """A body mesh checked once for :func:`min_speed_set` (:func:`closed_mesh`): its vertices,
    its faces as a closed, consistently oriented triangulation (coincident copies merged), its
    bounding box and the length tolerance derived from it."""

    vertices: np.ndarray
    faces: np.ndarray
    low: np.ndarray
    high: np.ndarray
    tol: float
    triangles: _Triangles | None = field(default=None, repr=False, compare=False)
    """Per-face geometry (:func:`closed_mesh` fills it in)."""
    convex: _Convex | None = field(default=None, repr=False, compare=False)
    """The mesh as the planes of its faces, when it is a small convex solid (a box, a
    tetrahedron): :func:`min_speed_set` then clips the axis against them."""


def closed_mesh(vertices: np.ndarray, faces: np.ndarray) -> ClosedMesh:
    """Validate a body mesh once (the checks :func:`min_speed_set` makes of it), for a body
    whose minimum-speed set is asked for many screw axes (a drag). Raises as
    :func:`min_speed_set` does."""
    v, f = _validate_mesh(vertices, faces)
    used = np.bincount(f.reshape(-1), minlength=len(v)) > 0
    ref = v if used.all() else v[used]
    bb_lo, bb_hi = ref.min(axis=0), ref.max(axis=0)
    size = float(np.linalg.norm(bb_hi - bb_lo))
    if not size > 0.0:
        raise DegenerateMeshError("all vertices of the body mesh coincide: it has no extent",
                                  "vertices")
    closed = _closed_faces(v, f)
    tol = RELATIVE_TOLERANCE * size
    geo = _triangles(v, closed)
    return ClosedMesh(v, closed, bb_lo, bb_hi, tol, geo, _convex(ref, geo, size))


def min_speed_set(vertices: np.ndarray | ClosedMesh, faces: np.ndarray | None,
                  axis_point: np.ndarray, axis_direction: np.ndarray) -> MinSpeedSet:
    """The set of points of a rigid body with minimum speed, given its instantaneous screw axis.

    Example 8.3.1 (c), Exercise 8.1 (e); speed grows with distance from the ISA (eq. 3.70 ff.),
    ‖ẋ‖² = s0² + ‖ω‖² d(x)², where s0 = pitch·‖ω‖ is the same for every point and d(x) is
    the distance from x to the ISA.  Hence the minimum-speed set is the set of body points nearest
    the ISA: the part of the ISA inside the body when the ISA meets it, otherwise the body
    point nearest the ISA — or a segment parallel to the ISA when an edge or a face of the body
    is parallel to it.  It does not depend on ‖ω‖ or on the pitch.

    Parameters
    ----------
    vertices : (V, 3) float array, the body's mesh vertices; or a :class:`ClosedMesh` already
        checked by :func:`closed_mesh` (then ``faces`` is ignored: pass None).
    faces : (F, 3) int array, a closed, consistently oriented triangulation (outward or inward;
        non-convex and non-manifold are fine; duplicated coincident vertices are merged).
    axis_point : any point of the ISA, e.g. p0 of eq. (3.70).
    axis_direction : direction of the ISA (e.g. ω); nonzero, need not be unit.

    Raises
    ------
    EmptyMeshError, OpenMeshError, DegenerateMeshError, ZeroAxisDirectionError, InputError
        (all ``ValueError`` subclasses) on an empty, open or zero-size mesh, a zero direction,
        NaN/inf, wrong shapes or out-of-range indices.

    Method: in a frame (u, w, e), e along the ISA, the body is projected onto the plane normal
    to e; the point q* of this "shadow" nearest the ISA gives the distance, and the line
    {q* + t e} meets the body exactly in the wanted set.  Its contact heights t with the
    surface are collected (face interiors, edges, edges parallel to e), merged, and each gap
    between consecutive contacts is classified as inside/on the body or outside it (on-surface
    test, then the generalized winding number), which also handles non-convex bodies.
    Tolerances are RELATIVE_TOLERANCE × bounding-box diagonal. A convex mesh of at most
    CONVEX_MAX_PLANES face planes takes the same steps on its planes instead: the shadow is
    the hull of the vertices seen along e, and the line is clipped against the planes.

    Limitation: when the ISA misses a non-convex body whose nearest points lie on several
    distinct lines parallel to the ISA (an exact tie, e.g. two arms symmetric about it), only
    the pieces on one of those lines are reported.
    """
    if isinstance(vertices, ClosedMesh):
        mesh = vertices
    elif faces is None:
        raise InputError("expected an (F, 3) array of vertex indices, got None", "faces")
    else:
        mesh = closed_mesh(vertices, faces)
    a, e = _validate_axis(axis_point, axis_direction)
    if mesh.convex is not None:
        found = _convex_min_speed_set(mesh, mesh.convex, a, e)
        if found is not None:
            return found
    return _mesh_min_speed_set(mesh, a, e)


def _mesh_min_speed_set(mesh: ClosedMesh, a: np.ndarray, e: np.ndarray) -> MinSpeedSet:
    """:func:`min_speed_set` on any closed mesh (``e`` a unit vector), by the method its
    docstring gives."""
    v, f, bb_lo, bb_hi, tol = mesh.vertices, mesh.faces, mesh.low, mesh.high, mesh.tol
    tol2 = tol * tol

    # Right-handed orthonormal frame (u, w, e), origin at the body's bounding-box centre.
    frame = _frame_along(e)
    centre = 0.5 * (bb_lo + bb_hi)
    pv = (v - centre) @ frame          # vertex coordinates (q_u, q_w, t)
    o = (a - centre) @ frame[:, :2]    # the ISA, seen along e, is this 2D point
    X0, Y0, T = pv[f, 0], pv[f, 1], pv[f, 2]                 # (F, 3) per face vertex

    # (1) nearest point q* of the shadow (union of projected triangles) to the ISA: the
    #     nearest point of the projected edges, or the ISA itself if a face's projection
    #     contains it.
    X, Y = X0 - o[0], Y0 - o[1]
    s, d2, C = _edge_terms(X, Y)
    k = int(np.argmin(d2))
    dmin = float(np.sqrt(d2.flat[k]))
    if dmin > tol and np.any((C > 0).all(axis=1) | (C < 0).all(axis=1)):
        dmin = 0.0
    hit = dmin <= tol
    if hit:
        q_star, distance = o, 0.0
    else:
        fk, jk = divmod(k, 3)
        sk = s[fk, jk]
        q_star = np.array([X0[fk, jk] + sk * (X0[fk, _NEXT[jk]] - X0[fk, jk]),
                           Y0[fk, jk] + sk * (Y0[fk, _NEXT[jk]] - Y0[fk, jk])])
        t_nearest = T[fk, jk] + sk * (T[fk, _NEXT[jk]] - T[fk, jk])
        distance = dmin
        X, Y = X0 - q_star[0], Y0 - q_star[1]
        s, d2, C = _edge_terms(X, Y)

    # (2) heights t at which the line {q* + t e} touches the surface (within tol, laterally).
    # (2a) edges: the point nearest the line, or both ends for an edge (nearly) parallel to e.
    T_next = T[:, _NEXT]
    r2 = X * X + Y * Y
    edge_near = d2 <= tol2
    both = (r2 <= tol2) & (r2[:, _NEXT] <= tol2)
    one = edge_near & ~both
    heights = [T[both], T_next[both], T[one] + s[one] * (T_next[one] - T[one])]
    if not hit:                         # the nearest edge itself, whatever rounding says
        heights.append(np.array([t_nearest]))
    # (2b) faces whose projection contains q*: the barycentric height, a convex combination of
    #      the vertex heights, hence a true surface point (also for grazing or steep faces).
    #      For a face (nearly) parallel to e the weights are rounding noise: keep a height only
    #      if its barycentric point really projects onto q*; such faces count through (2a).
    area2 = C.sum(axis=1)
    orient = np.sign(area2)
    contains = (orient != 0) & ((orient[:, None] * C) >= 0).all(axis=1)
    if contains.any():
        idx = np.flatnonzero(contains)
        lam = C[idx][:, [1, 2, 0]] / area2[idx, None]       # weights of vertices 0, 1, 2
        rx = (lam * X[idx]).sum(axis=1)
        ry = (lam * Y[idx]).sum(axis=1)
        good = rx * rx + ry * ry <= tol2
        contains[idx[~good]] = False
        heights.append((lam[good] * T[idx[good]]).sum(axis=1))
    h = np.sort(np.concatenate(heights))
    if h.size == 0:                     # cannot happen for a closed mesh; be safe anyway
        h = np.array([T[np.unravel_index(int(np.argmin(d2)), d2.shape)]])

    # (3) merge contacts closer than tol into clusters [lo, hi].
    breaks = np.flatnonzero(np.diff(h) > tol)
    cl_lo = h[np.concatenate(([0], breaks + 1))]
    cl_hi = h[np.concatenate((breaks, [h.size - 1]))]

    # (4) classify each gap between consecutive clusters: in the body when its middle is inside
    #     by the generalized winding number, or on the surface (within tol of a face near the
    #     line). The winding number is the cheaper test, so it goes first: a gap that it
    #     finds inside (the usual gap of an axis through the body) needs no distances.
    gap_in = np.zeros(cl_lo.size - 1, dtype=bool)
    if gap_in.size:
        mid_t = 0.5 * (cl_hi[:-1] + cl_lo[1:])
        gap_in = np.abs(_winding_numbers_on_axis(X, Y, T, mid_t)) > 0.5
        rest = np.flatnonzero(~gap_in)
        cidx = np.flatnonzero(contains | edge_near.any(axis=1))
        if rest.size and cidx.size:
            tri_c = np.stack((X[cidx], Y[cidx], T[cidx]), axis=-1)      # (C, 3 vertices, 3)
            mrel = np.zeros((rest.size, 3))
            mrel[:, 2] = mid_t[rest]
            dist = _point_triangle_distance(np.repeat(mrel, cidx.size, axis=0),
                                            np.tile(tri_c, (rest.size, 1, 1)))
            gap_in[rest] = (dist.reshape(rest.size, cidx.size) <= tol).any(axis=1)

    # (5) runs of clusters joined by inside gaps are the pieces of the set.
    pieces = []
    start = 0
    for i in range(cl_lo.size):
        if i == cl_lo.size - 1 or not gap_in[i]:
            pieces.append((cl_lo[start], cl_hi[i]))
            start = i + 1
    pieces_arr = np.asarray(pieces, dtype=float)
    lengths = pieces_arr[:, 1] - pieces_arr[:, 0]

    foot = centre + frame[:, :2] @ q_star          # the line {q* + t e}, at t = 0

    def to_3d(heights_: np.ndarray) -> np.ndarray:
        return foot + heights_[:, None] * frame[:, 2]

    if not np.any(lengths > tol):
        kind = "point"
        points = to_3d(np.atleast_1d(0.5 * (pieces_arr[0, 0] + pieces_arr[0, 1])))
        segs = np.zeros((0, 2, 3))
    else:
        kind = "segment_on_axis" if hit else "segment_near_axis"
        segs = to_3d(pieces_arr.reshape(-1)).reshape(-1, 2, 3)
        points = segs[int(np.argmax(lengths))].copy()
    points.setflags(write=False)
    segs.setflags(write=False)
    found = MinSpeedSet(kind, points, float(distance), segs)
    element = element_on_mesh(mesh, found)
    if kind == "point" and element.kind == "vertex":
        points = element.corners.copy()  # the vertex itself, not the line's round-off near it
        points.setflags(write=False)
    return MinSpeedSet(kind, points, float(distance), segs, element)


# --------------------------------------------------------------------------- small convex bodies
# A box or a tetrahedron has a handful of faces, and numpy's cost per call is most of the
# general method's time on it (a drag asks for the set at every step). A convex solid is the
# intersection of its faces' half-spaces, so the set is found by clipping a line against a few
# planes, on Python floats.

CONVEX_MAX_PLANES = 24
"""Meshes with more distinct face planes (or more than twice as many vertices) take the
general method: numpy's vectorised work then pays."""


@dataclass(frozen=True)
class _Convex:
    """A convex solid as the distinct planes of its faces, n·x ≤ d inside (n unit, outward),
    and its vertices: Python floats."""

    normals: tuple[tuple[float, float, float], ...]
    offsets: tuple[float, ...]
    vertices: tuple[tuple[float, float, float], ...]


def _convex(ref: np.ndarray, geo: _Triangles, size: float) -> _Convex | None:
    """The mesh as a :class:`_Convex` when every vertex ``ref`` lies on the inner side of
    every face's plane (within the tolerance), each plane has a vertex well inside it (a
    solid, not a flat two-sided plate) and there are at most :data:`CONVEX_MAX_PLANES`
    planes; else None."""
    if len(ref) > 2 * CONVEX_MAX_PLANES:
        return None
    tol = RELATIVE_TOLERANCE * size
    normals: list[tuple[float, float, float]] = []
    offsets: list[float] = []
    for n, corner in zip(geo.normals[geo.proper], geo.corners[geo.proper, 0]):
        height = ref @ n - float(n @ corner)
        if height.max() <= tol:
            out = n
        elif height.min() >= -tol:
            out, height = -n, -height
        else:
            return None                                   # not convex
        if height.min() > -1e-6 * size:
            return None                                   # no vertex well inside: flat
        x, y, z = (float(c) for c in out)
        if any(x * a + y * b + z * c > 1.0 - 1e-9 for a, b, c in normals):
            continue                                      # a plane already kept
        normals.append((x, y, z))
        offsets.append(float(out @ corner))
        if len(normals) > CONVEX_MAX_PLANES:
            return None
    return _Convex(tuple(normals), tuple(offsets),
                   tuple((float(p[0]), float(p[1]), float(p[2])) for p in ref))


def _hull_2d(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The convex hull of 2D points, counter-clockwise, without collinear points (Andrew's
    monotone chain)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _convex_min_speed_set(mesh: ClosedMesh, body: _Convex, a: np.ndarray,
                          e: np.ndarray) -> MinSpeedSet | None:
    """:func:`min_speed_set` on a convex solid, by the same steps as the general method on
    its planes: the point q* of the body's shadow (seen along the axis) nearest the axis, then
    the piece of the line {q* + t e} inside the body, by clipping it against the face planes
    (Cyrus–Beck). None when the planes do not bound the line (left to the general method)."""
    tol = mesh.tol
    frame = _frame_along(e)
    (ux, wx, ex), (uy, wy, ey), (uz, wz, ez) = frame.tolist()
    cx, cy, cz = (0.5 * (float(lo) + float(hi)) for lo, hi in zip(mesh.low, mesh.high))
    ax, ay, az = float(a[0]) - cx, float(a[1]) - cy, float(a[2]) - cz
    ox, oy = ax * ux + ay * uy + az * uz, ax * wx + ay * wy + az * wz

    # (1) the shadow: the convex hull of the vertices seen along e; q* its point nearest o.
    shadow = _hull_2d([((x - cx) * ux + (y - cy) * uy + (z - cz) * uz,
                        (x - cx) * wx + (y - cy) * wy + (z - cz) * wz)
                       for x, y, z in body.vertices])
    k = len(shadow)
    inside = k >= 3
    best = math.inf
    qx, qy = ox, oy
    for i in range(k):
        (px, py), (rx, ry) = shadow[i], shadow[(i + 1) % k]
        dx, dy = rx - px, ry - py
        dd = dx * dx + dy * dy
        # An edge within the tolerance long (two corners seen one behind the other) has a
        # direction of round-off: it decides nothing.
        if dd > tol * tol and dx * (oy - py) - dy * (ox - px) < 0.0:
            inside = False
        s = 0.0 if dd == 0.0 else min(max(((ox - px) * dx + (oy - py) * dy) / dd, 0.0), 1.0)
        nx, ny = px + s * dx, py + s * dy
        dist = math.hypot(ox - nx, oy - ny)
        if dist < best:
            best, qx, qy = dist, nx, ny
    hit = inside or best <= tol
    if hit:
        qx, qy, distance = ox, oy, 0.0
    else:
        distance = best

    # (2) the piece of the line inside the body. A plane (nearly) parallel to the line, one
    #     it stays within the tolerance of along the body, bounds nothing (q* is in its
    #     half-space: it is in the shadow).
    lo, hi = -math.inf, math.inf
    for (nx_, ny_, nz_), d in zip(body.normals, body.offsets):
        ne = nx_ * ex + ny_ * ey + nz_ * ez
        if abs(ne) <= RELATIVE_TOLERANCE:
            continue
        r = (d - (nx_ * cx + ny_ * cy + nz_ * cz)
             - qx * (nx_ * ux + ny_ * uy + nz_ * uz) - qy * (nx_ * wx + ny_ * wy + nz_ * wz))
        if ne > 0.0:
            hi = min(hi, r / ne)
        else:
            lo = max(lo, r / ne)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return None
    foot = np.array([cx + qx * ux + qy * wx, cy + qx * uy + qy * wy, cz + qx * uz + qy * wz])

    def to_3d(heights: list[float]) -> np.ndarray:
        return foot + np.array(heights)[:, None] * e

    if hi - lo > tol:
        kind = "segment_on_axis" if hit else "segment_near_axis"
        points = to_3d([lo, hi])
        segs = points[None].copy()
    else:
        kind = "point"
        points = to_3d([0.5 * (lo + hi)])
        segs = np.zeros((0, 2, 3))

    # (3) which element: the planes the set's middle lies on.
    if kind == "segment_on_axis":
        element = BodyElement("interior", np.zeros((0, 3)))
    else:
        element = _convex_element(mesh, body, points.mean(axis=0))
        if kind == "point" and element.kind == "vertex":
            points = element.corners.copy()  # the vertex itself, not the line's round-off
    points.setflags(write=False)
    segs.setflags(write=False)
    return MinSpeedSet(kind, points, float(distance), segs, element)


def _convex_element(mesh: ClosedMesh, body: _Convex, x: np.ndarray) -> BodyElement:
    """:func:`element_on_mesh` for a point ``x`` of a convex solid's surface, by the planes it
    lies on (within 10³ tolerances, as there): none, one, two (the edge of the two planes)
    or three and more (the nearest vertex)."""
    within = 1e3 * mesh.tol
    px, py, pz = (float(c) for c in x)
    on = [(n, d) for n, d in zip(body.normals, body.offsets)
          if abs(vec3.dot(n, (px, py, pz)) - d) <= within]
    if not on:
        return BodyElement("interior", np.zeros((0, 3)))
    if len(on) == 1:
        return BodyElement("face", np.zeros((0, 3)))
    if len(on) >= 3:
        nearest = min(body.vertices, key=lambda v: (v[0] - px) ** 2 + (v[1] - py) ** 2
                      + (v[2] - pz) ** 2)
        return BodyElement("vertex", np.array([nearest]))
    ends = [v for v in body.vertices if all(abs(vec3.dot(n, v) - d) <= within for n, d in on)]
    if len(ends) != 2:                       # not a plain edge (rounding): ask the faces
        return element_on_mesh(mesh, MinSpeedSet("point", x[None], 0.0, np.zeros((0, 2, 3))))
    return BodyElement("edge", np.array(ends))


# --------------------------------------------------------------------------- points of the body


def distance_to_body(vertices: np.ndarray, faces: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance from each of ``points`` (m, 3) to the solid body (0 inside it).

    ``vertices`` and ``faces`` as for :func:`min_speed_set` (a closed triangulation, either
    orientation). Inside is judged by the generalized winding number (> ½), the distance to
    the surface by the nearest face. Used to tell a student that a point they typed is not a
    point of the body (Exercise 8.1 e).
    """
    v = _as_finite(vertices, "vertices", "a (V, 3) array", 2)
    f = np.asarray(faces)
    if v.shape[1:] != (3,) or f.ndim != 2 or f.shape[1:] != (3,) or len(f) == 0:
        raise InputError("expected (V, 3) vertices and (F, 3) faces", "faces")
    x = _as_finite(points, "points", "a (m, 3) array", 2)
    tri = v[f.astype(int)]
    out = np.empty(len(x))
    for k, point in enumerate(x):
        rel = tri - point
        winding = _winding_numbers_on_axis(rel[..., 0], rel[..., 1], rel[..., 2],
                                           np.zeros(1))[0]
        if abs(winding) > 0.5:
            out[k] = 0.0
        else:
            out[k] = float(np.min(_point_triangle_distance(np.repeat(point[None], len(tri), 0),
                                                           tri)))
    return out


# --------------------------------------------------------------------------- which element


def _faces_near(geo: _Triangles, x: np.ndarray, within: float) -> np.ndarray:
    """Which faces the point ``x`` is within ``within`` of (the distance to a triangle: to
    its plane when the foot of ``x`` falls inside it, else to its nearest edge)."""
    rel = x - geo.corners                                          # (F, 3 corners, 3)
    h = np.abs(np.einsum("fj,fj->f", rel[:, 0], geo.normals))
    inside = geo.proper & (np.einsum("fkj,fkj->fk", rel, geo.inward) >= 0.0).all(axis=1)
    near = inside & (h <= within)
    # A zero-length edge (edge_dd = 0) has a zero numerator: s = 0 (as in _edge_terms).
    s = np.einsum("fkj,fkj->fk", rel, geo.edges) / np.where(geo.edge_dd > 0.0, geo.edge_dd,
                                                            1.0)
    np.maximum(s, 0.0, out=s)
    np.minimum(s, 1.0, out=s)
    r = rel - s[..., None] * geo.edges
    return near | (np.einsum("fkj,fkj->fk", r, r) <= within * within).any(axis=1)


def _distinct_directions(normals: np.ndarray) -> list[tuple[float, float, float]]:
    """The unit normals that differ in direction (a zero normal, of a face without area,
    is none), on floats: there are a few, and numpy's cost per call would be most of it."""
    kept: list[tuple[float, float, float]] = []
    for x, y, z in normals.tolist():
        if x == 0.0 and y == 0.0 and z == 0.0:
            continue
        if all(x * a + y * b + z * c < 1.0 - 1e-9 for a, b, c in kept):
            kept.append((x, y, z))
    return kept


def element_on_mesh(mesh: ClosedMesh, ms: MinSpeedSet) -> BodyElement:
    """The element of a closed polyhedral mesh that ``ms`` (from :func:`min_speed_set` on it)
    is: the faces the set's middle point lies on, by their distinct planes — none: inside, one:
    a face, two: an edge, three or more: a vertex. Coplanar triangles (a cube's face cut in
    two) count as one face, so a triangulation's diagonals are no edges."""
    if ms.kind == "segment_on_axis":
        return BodyElement("interior", np.zeros((0, 3)))
    v, f, tol = mesh.vertices, mesh.faces, mesh.tol
    pts = np.asarray(ms.points, float)
    x = pts[0] if len(pts) == 1 else pts.sum(axis=0) / len(pts)
    geo = mesh.triangles if mesh.triangles is not None else _triangles(v, f)
    on = _faces_near(geo, x, 1e3 * tol)
    planes = _distinct_directions(geo.normals[on])
    if not planes:
        return BodyElement("interior", np.zeros((0, 3)))
    if len(planes) == 1:
        return BodyElement("face", np.zeros((0, 3)))
    if len(planes) >= 3:
        k = int(np.argmin(np.linalg.norm(v - x, axis=1)))
        return BodyElement("vertex", v[k][None].copy())
    # An edge: the mesh edge through x (or along the set) between the two planes.
    edges = np.concatenate([f[on][:, [0, 1]], f[on][:, [1, 2]], f[on][:, [2, 0]]])
    a, b = v[edges[:, 0]], v[edges[:, 1]]
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    s = np.clip(np.einsum("ij,ij->i", x - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    r = np.linalg.norm(a + s[:, None] * d - x, axis=1)
    k = int(np.argmin(r))
    return BodyElement("edge", np.array([a[k], b[k]]))


def _frozen(ms: MinSpeedSet) -> MinSpeedSet:
    for arr in (ms.points, ms.segments):
        arr.setflags(write=False)
    return ms


# --------------------------------------------------------------------------- analytic bodies


@dataclass(frozen=True)
class Sphere:
    """A ball, as the preset describes it (Exercise 8.13): not its triangulation."""

    center: np.ndarray
    radius: float


@dataclass(frozen=True)
class Polygon:
    """A flat convex plate: its corners in order (a triangle, Example 8.3.1), thickness 0."""

    corners: np.ndarray


def sphere_min_speed_set(sphere: Sphere, axis_point: np.ndarray,
                         axis_direction: np.ndarray) -> MinSpeedSet:
    """:func:`min_speed_set` for a ball: the chord of the axis when the axis meets the ball
    (its ends exactly on the sphere), else the sphere's point nearest the axis."""
    a, e = _validate_axis(axis_point, axis_direction)
    c = _as_finite(sphere.center, "center", "a 3-vector", 1)
    r = float(sphere.radius)
    if not (np.isfinite(r) and r > 0):
        raise DegenerateMeshError("the ball's radius must be a positive number", "radius")
    foot = a + float((c - a) @ e) * e
    off = c - foot
    h = float(np.linalg.norm(off))
    tol = RELATIVE_TOLERANCE * 2.0 * r
    if h < r - tol:
        half = float(np.sqrt(max(r * r - h * h, 0.0)))
        pts = np.array([foot - half * e, foot + half * e])
        return _frozen(MinSpeedSet("segment_on_axis", pts, 0.0, pts[None].copy(),
                                   BodyElement("interior", np.zeros((0, 3)))))
    if h <= tol:                          # cannot happen with h ≥ r − tol > 0; be safe
        point = c + r * _unit_normal_to(e)
    else:
        point = c - r * off / h
    pts = point[None]
    return _frozen(MinSpeedSet("point", pts, max(h - r, 0.0), np.zeros((0, 2, 3)),
                               BodyElement("surface", np.zeros((0, 3)))))


def _unit_normal_to(e: np.ndarray) -> np.ndarray:
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(e)))] = 1.0
    u = _cross3(e, helper)
    return u / np.linalg.norm(u)


def _segment_line(p: np.ndarray, q: np.ndarray, a: np.ndarray, e: np.ndarray, tol: float
                  ) -> tuple[float, float, bool]:
    """The parameter s ∈ [0, 1] of the point of segment pq nearest the line {a + t e}, its
    distance, and whether the segment is parallel to the line (then every s is as near)."""
    d = q - p
    dp = d - float(d @ e) * e                       # the parts normal to the line
    w = (p - a) - float((p - a) @ e) * e
    dd = float(dp @ dp)
    if dd <= tol * tol:
        return 0.0, float(np.linalg.norm(w)), True
    s = min(1.0, max(0.0, -float(w @ dp) / dd))
    return s, float(np.linalg.norm(w + s * dp)), False


def polygon_min_speed_set(polygon: Polygon, axis_point: np.ndarray,
                          axis_direction: np.ndarray) -> MinSpeedSet:
    """:func:`min_speed_set` for a flat convex plate of zero thickness (its corners in order).

    The axis crosses the plate: that point (``"point"``, distance 0, on the face), or, for an
    axis in the plate's plane, the chord of the plate it cuts (``"segment_on_axis"``). An axis
    parallel to the plane above the plate: the chord under it (``"segment_near_axis"``, on the
    face). Otherwise the nearest point lies on the rim: a corner, a point of an edge, or a
    whole edge parallel to the axis.
    """
    a, e = _validate_axis(axis_point, axis_direction)
    P = _as_finite(polygon.corners, "corners", "a (k, 3) array", 2)
    k = len(P)
    if k < 3:
        raise DegenerateMeshError("a plate needs at least three corners", "corners")
    size = float(np.linalg.norm(P.max(axis=0) - P.min(axis=0)))
    tol = RELATIVE_TOLERANCE * size
    n = np.zeros(3)
    for i in range(1, k - 1):
        n += _cross3(P[i] - P[0], P[i + 1] - P[0])
    nn = float(np.linalg.norm(n))
    if not nn > tol * size:
        raise DegenerateMeshError("the plate's corners are collinear: it has no area", "corners")
    n /= nn
    none = np.zeros((0, 3))
    face = BodyElement("face", P.copy())

    def inside(x: np.ndarray) -> bool:
        return all(float(_cross3(P[(i + 1) % k] - P[i], x - P[i]) @ n) >= -tol * size
                   for i in range(k))

    en = float(e @ n)
    if abs(en) > 1e-12:                               # the axis crosses the plane once
        x = a + float((P[0] - a) @ n) / en * e
        if inside(x):
            return _frozen(MinSpeedSet("point", x[None], 0.0, np.zeros((0, 2, 3)), face))
    else:                                             # parallel: the chord under the axis
        height = float((a - P[0]) @ n)
        base = a - height * n
        ts: list[float] = []
        for i in range(k):
            p, q = P[i], P[(i + 1) % k]
            m = _cross3(e, n)                         # in-plane normal of the line
            fp, fq = float((p - base) @ m), float((q - base) @ m)
            if abs(fp) <= tol and abs(fq) <= tol:
                ts += [float((p - base) @ e), float((q - base) @ e)]
            elif fp * fq <= 0.0 and fp != fq:
                y = p + fp / (fp - fq) * (q - p)
                ts.append(float((y - base) @ e))
        if ts:
            t0, t1 = min(ts), max(ts)
            pts = np.array([base + t0 * e, base + t1 * e])
            dist = abs(height)
            on_axis = dist <= tol
            if t1 - t0 <= tol:
                return _frozen(MinSpeedSet("point", pts[:1], 0.0 if on_axis else dist,
                                           np.zeros((0, 2, 3)), _rim_or_face(P, pts[0], tol,
                                                                             face)))
            kind = "segment_on_axis" if on_axis else "segment_near_axis"
            element = (BodyElement("interior", none) if on_axis
                       else _rim_or_face(P, 0.5 * (pts[0] + pts[1]), tol, face))
            return _frozen(MinSpeedSet(kind, pts, 0.0 if on_axis else dist, pts[None].copy(),
                                       element))
    # The rim: the nearest corner or edge point.
    best: tuple[float, int, float, bool] | None = None
    for i in range(k):
        s, d, parallel = _segment_line(P[i], P[(i + 1) % k], a, e, tol)
        if best is None or d < best[0] - tol or (abs(d - best[0]) <= tol and parallel):
            best = (d, i, s, parallel)
    assert best is not None
    d, i, s, parallel = best
    p, q = P[i], P[(i + 1) % k]
    if parallel:
        pts = np.array([p, q]) if float((q - p) @ e) >= 0 else np.array([q, p])
        return _frozen(MinSpeedSet("segment_near_axis", pts, d, pts[None].copy(),
                                   BodyElement("edge", np.array([p, q]))))
    x = p + s * (q - p)
    return _frozen(MinSpeedSet("point", x[None], d, np.zeros((0, 2, 3)),
                               _rim_or_face(P, x, tol, face)))


def _rim_or_face(P: np.ndarray, x: np.ndarray, tol: float, face: BodyElement) -> BodyElement:
    """A point of a plate: one of its corners, a point of an edge, or inside the face."""
    k = len(P)
    near = np.linalg.norm(P - x, axis=1)
    j = int(np.argmin(near))
    if near[j] <= 1e3 * tol:
        return BodyElement("vertex", P[j][None].copy())
    for i in range(k):
        p, q = P[i], P[(i + 1) % k]
        dq = q - p
        t = float((x - p) @ dq) / float(dq @ dq)
        if 0.0 <= t <= 1.0 and float(np.linalg.norm(p + t * dq - x)) <= 1e3 * tol:
            return BodyElement("edge", np.array([p, q]))
    return face


# --------------------------------------------------------------------------- the slowest speed


def slowest(ms: MinSpeedSet, axis_min_speed: float, omega_norm: float,
            points: np.ndarray | None = None) -> MinSpeedSet:
    """``ms`` with the body's minimum speed, √(s0² + ‖ω‖² d²) (s0 = |pitch|·‖ω‖ the speed on
    the axis, d the set's distance to it), and, for its element's corners, which data points
    sit there (within the set's tolerance of the points' spread)."""
    speed = float(np.hypot(axis_min_speed, omega_norm * ms.distance))
    element = ms.element
    if element is not None and points is not None and len(element.corners):
        pts = np.asarray(points, float)
        spread = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) if len(pts) else 0.0
        tol = 1e-9 * max(spread, 1e-300)
        found: list[int | None] = []
        for corner in element.corners:
            dist = np.linalg.norm(pts - corner, axis=1)
            j = int(np.argmin(dist))
            found.append(j if dist[j] <= tol else None)
        corners = element.corners
        if len(found) > 1 and all(j is not None for j in found):   # P1–P3, not P3–P1
            order = np.argsort([j for j in found if j is not None])
            corners, found = corners[order], [found[i] for i in order]
        element = BodyElement(element.kind, corners, tuple(found))
    return MinSpeedSet(ms.kind, ms.points, ms.distance, ms.segments, element, speed)
