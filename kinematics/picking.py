"""Where a ray first meets a triangle mesh: the body point a click in the scene means.

:func:`first_hit` intersects the ray x(t) = o + t d, t ≥ 0, with every triangle at once
(Möller–Trumbore: solve o + t d = v0 + u (v1 − v0) + w (v2 − v0) by Cramer's rule, a hit
when u ≥ 0, w ≥ 0, u + w ≤ 1 and t ≥ 0) and returns the nearest hit, or None. Pure numpy;
the mesh is given by its arrays (the app's trimesh body hands over its vertices and faces).
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import InputError
from kinematics.forward import as_vector, unit_vector

EDGE_TOLERANCE = 1e-12
"""Barycentric slack: a ray through an edge or a vertex hits (either face)."""


def first_hit(vertices: object, faces: object, origin: object, direction: object
              ) -> np.ndarray | None:
    """The nearest point where the ray from ``origin`` along ``direction`` meets the mesh
    (``vertices`` (m, 3), ``faces`` (k, 3) vertex indices), or None if it misses.

    Raises :class:`InputError` for a zero or non-finite direction or origin, or malformed
    arrays."""
    o = as_vector(origin, "origin")
    d = unit_vector(direction, "direction", "ray direction")
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3 or not np.all(np.isfinite(v)):
        raise InputError(f"expected finite vertices of shape (m, 3), got {v.shape}", "vertices")
    if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer):
        raise InputError(f"expected integer faces of shape (k, 3), got {f.shape}", "faces")
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise InputError("a face names a vertex that does not exist", "faces")
    if not f.size:
        return None
    v0, v1, v2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    e1, e2 = v1 - v0, v2 - v0
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
    ok = np.abs(det) > 1e-14 * scale  # a ray parallel to a face does not hit it
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - v0
    u = np.einsum("ij,ij->i", s, h) * inv
    q = np.cross(s, e1)
    w = (q @ d) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    tol = EDGE_TOLERANCE
    hit = ok & (u >= -tol) & (w >= -tol) & (u + w <= 1 + tol) & (t >= 0)
    if not np.any(hit):
        return None
    k = int(np.argmin(np.where(hit, t, np.inf)))
    return np.asarray(o + t[k] * d)


__all__ = ["first_hit"]
