"""Point-to-body distances for tests (numpy + trimesh's triangle routines; no rtree needed)."""

from __future__ import annotations

import numpy as np
import trimesh


def winding_number(mesh: trimesh.Trimesh, pts: np.ndarray) -> np.ndarray:
    """Generalized winding number (sum of signed solid angles / 4π): 1 inside, 0 outside."""
    tri = mesh.triangles  # (F, 3, 3)
    out = np.empty(len(pts))
    for idx, p in enumerate(pts):
        a, b, c = (tri[:, k, :] - p for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc
               + np.einsum("ij,ij->i", b, c) * la + np.einsum("ij,ij->i", c, a) * lb)
        out[idx] = np.sum(2.0 * np.arctan2(det, den)) / (4.0 * np.pi)
    return out


def distance_outside(mesh: trimesh.Trimesh, points: object) -> np.ndarray:
    """How far each point lies outside the closed ``mesh`` (0 for points inside or on it)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    tri = mesh.triangles
    nearest = np.array([
        np.min(np.linalg.norm(
            trimesh.triangles.closest_point(tri, np.repeat(p[None], len(tri), 0)) - p, axis=1))
        for p in pts])
    # Points on the surface have winding numbers between 0 and 1; their distance is ~0 anyway.
    return np.where(winding_number(mesh, pts) > 0.5, 0.0, nearest)
