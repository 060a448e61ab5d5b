"""analyze(..., body=mesh): the minimum-speed set really has the least speed in the body."""

from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import analyze
from kinematics.screw import point_velocity
from tests.rigid import random_rigid_motion, random_rotation


def sample_body(mesh: trimesh.Trimesh, rng: np.random.Generator, k: int = 4000) -> np.ndarray:
    """Vertices, surface samples and convex combinations of vertices (interior of a convex body)."""
    w = rng.dirichlet(np.ones(len(mesh.vertices)) * 0.3, size=k)
    surface = trimesh.sample.sample_surface(mesh, k, seed=int(rng.integers(2**31)))[0]
    return np.vstack([mesh.vertices, surface, w @ mesh.vertices])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), shape=st.sampled_from(["box", "ball", "tetra"]),
       scale=st.sampled_from([1e-3, 1.0, 1e3]))
def test_min_speed_set_is_slowest_among_vertices_and_sampled_points(seed, shape, scale) -> None:
    rng = np.random.default_rng(seed)
    if shape == "box":
        mesh = trimesh.creation.box(extents=rng.uniform(0.5, 2, size=3))
    elif shape == "ball":
        mesh = trimesh.creation.icosphere(subdivisions=2)
    else:
        mesh = trimesh.convex.convex_hull(rng.normal(size=(4, 3)))
    mesh.apply_transform(np.vstack([np.c_[random_rotation(rng), rng.normal(size=3)], [0, 0, 0, 1]]))
    mesh.apply_scale(scale)
    m = random_rigid_motion(seed, 3, scale)
    a = analyze(m.points, m.velocities, body=mesh)
    ms = a.min_speed_set
    speeds_set = np.linalg.norm(point_velocity(a.omega, a.centroid, a.centroid_velocity,
                                               ms.points), axis=1)
    samples = sample_body(mesh, rng)
    speeds = np.linalg.norm(point_velocity(a.omega, a.centroid, a.centroid_velocity, samples),
                            axis=1)
    typical = np.linalg.norm(m.velocities, axis=1).max() + np.linalg.norm(a.omega) * scale
    assert np.all(speeds >= speeds_set.max() - 1e-9 * typical)
    # every point of the set has the same (least) speed
    assert np.ptp(speeds_set) <= 1e-9 * typical
    if ms.kind == "segment_on_axis":
        assert speeds_set.max() == np.float64(a.screw_axis.min_speed) or np.isclose(
            speeds_set.max(), a.screw_axis.min_speed, rtol=1e-9, atol=1e-12 * typical)
