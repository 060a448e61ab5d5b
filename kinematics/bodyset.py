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

The body is a closed (watertight, consistently oriented) triangle mesh.  Everything is
vectorised over the faces; all tolerances are relative to the body's bounding-box diagonal,
so the answer is the same in millimetres and in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError

__all__ = [
    "MinSpeedSet",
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


def _validate(vertices, faces, axis_point, axis_direction):
    try:
        f = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected an (F, 3) array of vertex indices ({exc})", "faces") from None
    v_raw = np.asarray(vertices) if not isinstance(vertices, np.ndarray) else vertices
    if v_raw.size == 0:
        raise EmptyMeshError("the body mesh has no vertices", "vertices")
    if f.size == 0:
        raise EmptyMeshError("the body mesh has no faces", "faces")
    v = _as_finite(vertices, "vertices", "a (V, 3) array", 2)
    if f.ndim != 2 or f.shape[1] != 3:
        raise InputError(f"expected an (F, 3) array of vertex indices, got shape {f.shape}", "faces")
    if not np.issubdtype(f.dtype, np.integer):
        if np.issubdtype(f.dtype, np.floating) and np.all(np.isfinite(f)) and np.all(f == np.round(f)):
            f = f.astype(np.int64)
        else:
            raise InputError("vertex indices must be integers", "faces")
    f = f.astype(np.int64, copy=False)
    lo, hi = int(f.min()), int(f.max())
    if lo < 0 or hi >= len(v):
        bad = lo if lo < 0 else hi
        raise InputError(f"vertex index {bad} is out of range 0..{len(v) - 1}", "faces")
    a = _as_finite(axis_point, "axis_point", "a 3-vector", 1)
    d = _as_finite(axis_direction, "axis_direction", "a 3-vector", 1)
    big = np.abs(d).max()
    if big == 0.0:
        raise ZeroAxisDirectionError(
            "is the zero vector; the screw axis needs a nonzero direction (e.g. ω)",
            "axis_direction")
    d = d / big                       # rescale first: no underflow / overflow in the norm
    e = d / np.linalg.norm(d)
    return v, f, a, e


def _edges_and_closedness(f: np.ndarray, nv: int):
    """Unique undirected edges (lo, hi), the map face-edge → unique edge, and a closedness check.

    The mesh is closed and consistently oriented iff every directed edge a→b is matched by as
    many b→a (then the generalized winding number is an integer off the surface).
    """
    e0 = f.reshape(-1)
    e1 = f[:, [1, 2, 0]].reshape(-1)
    lo = np.minimum(e0, e1)
    hi = np.maximum(e0, e1)
    key = lo * nv + hi
    uniq, inv = np.unique(key, return_inverse=True)
    sign = np.where(e0 < e1, 1.0, np.where(e0 > e1, -1.0, 0.0))
    balance = np.bincount(inv, weights=sign, minlength=len(uniq))
    n_bad = int(np.count_nonzero(balance))
    if n_bad:
        raise OpenMeshError(
            f"the body mesh is not closed: {n_bad} edge(s) are open or inconsistently oriented; "
            "the minimum-speed set is defined for a closed, consistently oriented mesh "
            "(repair it, e.g. trimesh.repair.fill_holes and trimesh.repair.fix_normals)",
            "faces")
    return uniq // nv, uniq % nv, inv.reshape(-1, 3)


# --------------------------------------------------------------------------- geometry kernels


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _nearest_on_segments_2d(a: np.ndarray, b: np.ndarray):
    """Parameter s ∈ [0, 1] and point of each 2D segment a→b nearest the origin."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(dd > 0.0, -np.einsum("ij,ij->i", a, d) / dd, 0.0)
    s = np.clip(s, 0.0, 1.0)
    return s, a + s[:, None] * d


def _point_triangle_distance(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Distance from points p (n, 3) to triangles tri (n, 3, 3), pairwise."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    n = np.cross(b - a, c - a)
    nn = np.linalg.norm(n, axis=1)
    best = np.full(len(p), np.inf)
    ok = nn > 0.0
    if ok.any():
        nh = n[ok] / nn[ok, None]
        pa = p[ok] - a[ok]
        h = np.einsum("ij,ij->i", pa, nh)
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
        s = np.clip(s, 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(p - x0 - s[:, None] * d, axis=1))
    return best


def _winding_numbers(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Generalized winding number of a closed triangle mesh at each point (Van Oosterom–Strackee)."""
    a = tri[None, :, 0, :] - points[:, None, :]
    b = tri[None, :, 1, :] - points[:, None, :]
    c = tri[None, :, 2, :] - points[:, None, :]
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("mfi,mfi->mf", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("mfi,mfi->mf", a, b) * lc
           + np.einsum("mfi,mfi->mf", b, c) * la + np.einsum("mfi,mfi->mf", c, a) * lb)
    return np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)


# --------------------------------------------------------------------------- main function


def min_speed_set(vertices: np.ndarray, faces: np.ndarray, axis_point: np.ndarray,
                  axis_direction: np.ndarray) -> MinSpeedSet:
    """The set of points of a rigid body with minimum speed, given its instantaneous screw axis.

    Example 8.3.1 (c), Exercise 8.1 (e); speed grows with distance from the ISA (eq. 3.70 ff.):
    ‖ẋ‖² = s0² + ‖ω‖² d(x)², with s0 = pitch·‖ω‖ the same for every point and d(x) the
    distance from x to the ISA.  Hence the minimum-speed set is the set of body points nearest
    the ISA: the part of the ISA inside the body when the ISA meets it, otherwise the body
    point nearest the ISA — or a segment parallel to the ISA when an edge or a face of the body
    is parallel to it.  It does not depend on ‖ω‖ or on the pitch.

    Parameters
    ----------
    vertices : (V, 3) float array, the body's mesh vertices.
    faces : (F, 3) int array, a closed, consistently oriented triangulation (any orientation).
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
    Tolerances are RELATIVE_TOLERANCE × bounding-box diagonal.
    """
    v, f, a, e = _validate(vertices, faces, axis_point, axis_direction)
    ref = v[f.reshape(-1)]
    bb_lo, bb_hi = ref.min(axis=0), ref.max(axis=0)
    size = float(np.linalg.norm(bb_hi - bb_lo))
    if not size > 0.0:
        raise DegenerateMeshError("all vertices of the body mesh coincide: it has no extent",
                                  "vertices")
    tol = RELATIVE_TOLERANCE * size
    e_lo, e_hi, face_edge = _edges_and_closedness(f, len(v))

    # Right-handed orthonormal frame (u, w, e), origin at the body's bounding-box centre.
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(e)))] = 1.0
    u = np.cross(e, helper)
    u /= np.linalg.norm(u)
    w = np.cross(e, u)
    frame = np.column_stack((u, w, e))
    centre = 0.5 * (bb_lo + bb_hi)
    pv = (v - centre) @ frame          # vertex coordinates (q_u, q_w, t)
    q, t = pv[:, :2], pv[:, 2]
    o = (a - centre) @ frame[:, :2]    # the ISA, seen along e, is this 2D point

    # (1) nearest point q* of the shadow (union of projected triangles) to the ISA.
    s, near = _nearest_on_segments_2d(q[e_lo] - o, q[e_hi] - o)
    d2 = np.einsum("ij,ij->i", near, near)
    k = int(np.argmin(d2))
    dmin = float(np.sqrt(d2[k]))
    if dmin > tol:
        tri_q = q[f] - o
        c0 = _cross2(tri_q[:, 0], tri_q[:, 1])
        c1 = _cross2(tri_q[:, 1], tri_q[:, 2])
        c2 = _cross2(tri_q[:, 2], tri_q[:, 0])
        if np.any(((c0 > 0) & (c1 > 0) & (c2 > 0)) | ((c0 < 0) & (c1 < 0) & (c2 < 0))):
            dmin = 0.0
    hit = dmin <= tol
    q_star = o if hit else o + near[k]
    distance = 0.0 if hit else dmin

    # (2) heights t at which the line {q* + t e} touches the surface (within tol, laterally).
    qr = q - q_star
    heights = []
    # (2a) edges: nearest point to the line, or both ends for an edge (nearly) parallel to e.
    ea, eb = qr[e_lo], qr[e_hi]
    ra = np.linalg.norm(ea, axis=1)
    rb = np.linalg.norm(eb, axis=1)
    s, near = _nearest_on_segments_2d(ea, eb)
    edge_near = np.linalg.norm(near, axis=1) <= tol
    both = (ra <= tol) & (rb <= tol)
    heights.append(t[e_lo[both]])
    heights.append(t[e_hi[both]])
    one = edge_near & ~both
    heights.append(t[e_lo[one]] + s[one] * (t[e_hi[one]] - t[e_lo[one]]))
    if not hit:                         # the nearest edge itself, whatever rounding says
        heights.append(np.atleast_1d(t[e_lo[k]] + s[k] * (t[e_hi[k]] - t[e_lo[k]])))
    # (2b) face interiors whose projection contains q* with a margin: barycentric height.
    tri_q = qr[f]
    c0 = _cross2(tri_q[:, 0], tri_q[:, 1])       # ∝ weight of vertex 2
    c1 = _cross2(tri_q[:, 1], tri_q[:, 2])       # ∝ weight of vertex 0
    c2 = _cross2(tri_q[:, 2], tri_q[:, 0])       # ∝ weight of vertex 1
    area2 = c0 + c1 + c2
    orient = np.sign(area2)
    l01 = np.linalg.norm(tri_q[:, 1] - tri_q[:, 0], axis=1)
    l12 = np.linalg.norm(tri_q[:, 2] - tri_q[:, 1], axis=1)
    l20 = np.linalg.norm(tri_q[:, 0] - tri_q[:, 2], axis=1)
    margin = ((orient != 0) & (orient * c0 > tol * l01) & (orient * c1 > tol * l12)
              & (orient * c2 > tol * l20))
    if margin.any():
        tf = t[f[margin]]
        heights.append((c1[margin] * tf[:, 0] + c2[margin] * tf[:, 1] + c0[margin] * tf[:, 2])
                       / area2[margin])
    h = np.sort(np.concatenate(heights))
    if h.size == 0:                     # cannot happen for a closed mesh; be safe anyway
        h = np.atleast_1d(t[e_lo[k]] + s[k] * (t[e_hi[k]] - t[e_lo[k]]))

    # (3) merge contacts closer than tol into clusters [lo, hi].
    breaks = np.flatnonzero(np.diff(h) > tol)
    cl_lo = h[np.concatenate(([0], breaks + 1))]
    cl_hi = h[np.concatenate((breaks, [h.size - 1]))]

    # (4) classify each gap between consecutive clusters: on the surface, inside, or outside.
    gap_in = np.zeros(max(cl_lo.size - 1, 0), dtype=bool)
    if gap_in.size:
        mid_t = 0.5 * (cl_hi[:-1] + cl_lo[1:])
        cand = margin | edge_near[face_edge].any(axis=1)
        inside_tri = ((c0 >= 0) & (c1 >= 0) & (c2 >= 0)) | ((c0 <= 0) & (c1 <= 0) & (c2 <= 0))
        cand |= inside_tri & (orient != 0)
        pv_rel = np.column_stack((qr, t))
        cidx = np.flatnonzero(cand)
        if cidx.size:
            tri_c = pv_rel[f[cidx]]
            mrel = np.column_stack((np.zeros((gap_in.size, 2)), mid_t))
            dist = _point_triangle_distance(np.repeat(mrel, cidx.size, axis=0),
                                            np.tile(tri_c, (gap_in.size, 1, 1)))
            gap_in = (dist.reshape(gap_in.size, cidx.size) <= tol).any(axis=1)
        rest = np.flatnonzero(~gap_in)
        if rest.size:
            mrel = np.column_stack((np.zeros((rest.size, 2)), mid_t[rest]))
            wn = _winding_numbers(mrel, pv_rel[f])
            gap_in[rest] = np.abs(wn) > 0.5

    # (5) runs of clusters joined by inside gaps are the pieces of the set.
    pieces = []
    start = 0
    for i in range(cl_lo.size):
        if i == cl_lo.size - 1 or not gap_in[i]:
            pieces.append((cl_lo[start], cl_hi[i]))
            start = i + 1
    pieces_arr = np.asarray(pieces, dtype=float)
    lengths = pieces_arr[:, 1] - pieces_arr[:, 0]

    def to_3d(heights_: np.ndarray) -> np.ndarray:
        local = np.column_stack((np.broadcast_to(q_star, (heights_.size, 2)), heights_))
        return centre + local @ frame.T

    if not np.any(lengths > tol):
        p = to_3d(np.atleast_1d(0.5 * (pieces_arr[0, 0] + pieces_arr[0, 1])))
        return MinSpeedSet("point", p, float(distance), np.zeros((0, 2, 3)))
    segs = to_3d(pieces_arr.reshape(-1)).reshape(-1, 2, 3)
    kind = "segment_on_axis" if hit else "segment_near_axis"
    longest = int(np.argmax(lengths))
    return MinSpeedSet(kind, segs[longest].copy(), float(distance), segs)
