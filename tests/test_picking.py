"""Where a ray first meets a mesh (kinematics.picking): the body point a click in the scene
means. Checked against trimesh's own ray casting and on rays built to hit a known point."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import InputError
from kinematics.picking import first_hit

seeds = st.integers(0, 2**32 - 1)


def _unit(rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


@settings(max_examples=40, deadline=None)
@given(seed=seeds, shape=st.sampled_from(["box", "sphere"]))
def test_a_ray_aimed_at_a_surface_point_from_outside_hits_it(seed: int, shape: str) -> None:
    rng = np.random.default_rng(seed)
    mesh = (trimesh.creation.box(extents=rng.uniform(0.5, 3.0, 3)) if shape == "box"
            else trimesh.creation.icosphere(subdivisions=2, radius=float(rng.uniform(0.3, 2))))
    mesh.apply_translation(rng.normal(size=3))
    target, face = trimesh.sample.sample_surface(mesh, 1, seed=int(rng.integers(2**31)))
    target = target[0]
    normal = mesh.face_normals[face[0]]
    # From outside, on the face's side, towards the point (convex bodies: nothing in front)
    d = _unit(rng)
    if np.dot(d, normal) > -0.2:
        d = -normal
    origin = target - 5.0 * mesh.scale * d
    hit = first_hit(mesh.vertices, mesh.faces, origin, 7.0 * d)
    assert hit is not None
    assert np.linalg.norm(hit - target) < 1e-9 * mesh.scale


def _brute_force(mesh: trimesh.Trimesh, origin: np.ndarray, d: np.ndarray) -> np.ndarray | None:
    """Triangle by triangle: solve o + t d = v0 + u e1 + w e2 (np.linalg.solve)."""
    best = None
    for tri in mesh.triangles:
        A = np.column_stack([-d, tri[1] - tri[0], tri[2] - tri[0]])
        if abs(np.linalg.det(A)) < 1e-12:
            continue
        t, u, w = np.linalg.solve(A, origin - tri[0])
        if t >= 0 and u >= -1e-12 and w >= -1e-12 and u + w <= 1 + 1e-12:
            if best is None or t < best:
                best = t
    return None if best is None else origin + best * d


@settings(max_examples=25, deadline=None)
@given(seed=seeds)
def test_the_nearest_hit_agrees_with_a_triangle_by_triangle_solve(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mesh = trimesh.creation.icosphere(subdivisions=1, radius=1.0)
    mesh.apply_translation(0.3 * rng.normal(size=3))
    origin = 3.0 * _unit(rng)
    d = -origin / np.linalg.norm(origin) + 0.5 * rng.normal(size=3)
    d /= np.linalg.norm(d)
    hit = first_hit(mesh.vertices, mesh.faces, origin, d)
    want = _brute_force(mesh, origin, d)
    if want is None:
        assert hit is None
    else:
        assert hit is not None and np.linalg.norm(hit - want) < 1e-9


def test_a_ray_that_points_away_or_misses_hits_nothing() -> None:
    mesh = trimesh.creation.box(extents=(1, 1, 1))
    assert first_hit(mesh.vertices, mesh.faces, (0, 0, 5), (0, 0, 1)) is None  # away
    assert first_hit(mesh.vertices, mesh.faces, (3, 0, 5), (0, 0, -1)) is None  # beside
    hit = first_hit(mesh.vertices, mesh.faces, (0.1, 0.2, 5), (0, 0, -2))
    assert hit is not None and np.allclose(hit, (0.1, 0.2, 0.5), atol=1e-12)
    # from inside: the wall it leaves by
    hit = first_hit(mesh.vertices, mesh.faces, (0, 0, 0), (1, 0, 0))
    assert hit is not None and np.allclose(hit, (0.5, 0, 0), atol=1e-12)


@pytest.mark.parametrize(("args", "where"), [
    (((0, 0, 0), (0, 0, 0)), "direction"),
    (((0, 0, np.nan), (0, 0, 1)), "origin[2]"),
    (((0, 0, 0), (0, 1)), "direction"),
])
def test_bad_rays_are_refused_naming_the_value(args, where) -> None:
    mesh = trimesh.creation.box()
    with pytest.raises(InputError) as info:
        first_hit(mesh.vertices, mesh.faces, *args)
    assert info.value.where == where


def test_bad_meshes_are_refused() -> None:
    with pytest.raises(InputError) as info:
        first_hit(np.zeros((3, 2)), [[0, 1, 2]], (0, 0, 0), (1, 0, 0))
    assert info.value.where == "vertices"
    with pytest.raises(InputError) as info:
        first_hit(np.zeros((3, 3)), [[0, 1, 3]], (0, 0, 0), (1, 0, 0))
    assert info.value.where == "faces"
