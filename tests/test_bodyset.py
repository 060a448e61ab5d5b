"""Tests of kinematics.bodyset.min_speed_set: the body points of minimum speed.

Expected answers are computed independently of the implementation: by hand, by 2D
line/edge intersection, by Cyrus–Beck clipping of the axis against the face planes of a
convex body, and by exact line/segment distances over every mesh edge.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from kinematics.bodyset import (
    BodyElement,
    DegenerateMeshError,
    EmptyMeshError,
    MinSpeedSet,
    OpenMeshError,
    ZeroAxisDirectionError,
    _mesh_min_speed_set,
    _validate_axis,
    closed_mesh,
    min_speed_set,
)
from kinematics.errors import InputError

SQ2, SQ3 = math.sqrt(2.0), math.sqrt(3.0)


# --------------------------------------------------------------------------- helpers


def unit_cube() -> trimesh.Trimesh:
    return trimesh.creation.box(bounds=[[0, 0, 0], [1, 1, 1]])


def box(lo, hi) -> trimesh.Trimesh:
    return trimesh.creation.box(bounds=[lo, hi])


def prism(polygon, triangles, z0, z1) -> trimesh.Trimesh:
    """Closed prism over a CCW polygon (n, 2) triangulated by CCW `triangles` (indices)."""
    poly = np.asarray(polygon, dtype=float)
    n = len(poly)
    verts = np.vstack([np.column_stack([poly, np.full(n, z0)]),
                       np.column_stack([poly, np.full(n, z1)])])
    tri = np.asarray(triangles)
    faces = [tri[:, ::-1], tri + n]                       # bottom (normal −z), top (+z)
    for i in range(n):
        j = (i + 1) % n
        faces.append([[i, j, n + j], [i, n + j, n + i]])  # side, outward for a CCW outline
    mesh = trimesh.Trimesh(verts, np.vstack(faces), process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    return mesh


def plate(vertices_2d, half_thickness=0.01) -> trimesh.Trimesh:
    return prism(vertices_2d, [[0, 1, 2]], -half_thickness, half_thickness)


PLATE = [(0.5, -SQ3 / 6), (0.0, SQ3 / 3), (-0.5, -SQ3 / 6)]   # Example 8.3.1, CCW


def regular_tetrahedron() -> trimesh.Trimesh:
    """Unit-edge tetrahedron in the frame of Exercise 8.1: P1 at the origin, Y towards M."""
    p = np.array([[0, 0, 0], [0.5, SQ3 / 2, 0], [-0.5, SQ3 / 2, 0],
                  [0, SQ3 / 3, math.sqrt(6) / 3]])
    mesh = trimesh.Trimesh(p, [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]], process=False)
    mesh.fix_normals()
    assert mesh.is_watertight and mesh.volume > 0
    return mesh


def u_shape() -> trimesh.Trimesh:
    """A U-shaped (non-convex) prism: arms [0,1]×[1,2] and [2,3]×[1,2] on the bar [0,3]×[0,1]."""
    outline = [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (2, 2), (2, 1), (1, 1), (1, 2),
               (0, 2), (0, 1)]
    tris = [[0, 1, 8], [0, 8, 11], [1, 2, 7], [1, 7, 8], [2, 3, 4], [2, 4, 7], [7, 4, 5],
            [7, 5, 6], [11, 8, 9], [11, 9, 10]]
    return prism(outline, tris, 0.0, 1.0)


def run(mesh, point, direction) -> MinSpeedSet:
    return min_speed_set(np.asarray(mesh.vertices), np.asarray(mesh.faces),
                         np.asarray(point, float), np.asarray(direction, float))


def dist_to_line(x, a, d):
    """Distance of points x (n, 3) from the line through a along d."""
    e = np.asarray(d, float) / np.linalg.norm(d)
    r = np.atleast_2d(x) - a
    return np.linalg.norm(r - np.outer(r @ e, e), axis=1)


def line_segment_distance(a, d, p0, p1):
    """Exact distances from the line (a, d) to segments p0[i]–p1[i] (minimise a quadratic in s)."""
    e = np.asarray(d, float) / np.linalg.norm(d)
    perp = lambda v: v - np.outer(v @ e, e)                  # noqa: E731
    r0, r1 = perp(p0 - a), perp(p1 - p0)
    rr = np.einsum("ij,ij->i", r1, r1)
    s = np.where(rr > 0, -np.einsum("ij,ij->i", r0, r1) / np.where(rr > 0, rr, 1), 0.0)
    s = np.clip(s, 0, 1)
    return np.linalg.norm(r0 + s[:, None] * r1, axis=1)


def clip_line_convex(mesh, a, d):
    """Cyrus–Beck: the parameter interval [t0, t1] (along unit d) of the line inside a convex mesh,
    or None when the line misses it."""
    e = np.asarray(d, float) / np.linalg.norm(d)
    n = mesh.face_normals
    v = mesh.vertices[mesh.faces[:, 0]]
    num = np.einsum("ij,ij->i", n, v - a)            # need (n·e) t ≤ num
    den = n @ e
    t0, t1 = -np.inf, np.inf
    for nu, de in zip(num, den):
        if abs(de) < 1e-14:
            if nu < 0:
                return None
        elif de > 0:
            t1 = min(t1, nu / de)
        else:
            t0 = max(t0, nu / de)
    return (t0, t1) if t0 <= t1 else None


def chord_2d(p, d, polygon):
    """End points of the chord of the 2D line p + s d across a convex polygon (edge crossings)."""
    p, d = np.asarray(p, float), np.asarray(d, float)
    ss = []
    for i in range(len(polygon)):
        A, B = np.asarray(polygon[i], float), np.asarray(polygon[(i + 1) % len(polygon)], float)
        M = np.column_stack([d, A - B])              # p + s d = A + r (B − A)
        if abs(np.linalg.det(M)) < 1e-15:
            continue
        s, r = np.linalg.solve(M, A - p)
        if -1e-15 <= r <= 1 + 1e-15:
            ss.append(s)
    return p + min(ss) * d, p + max(ss) * d


def assert_close(actual, expected, tol=1e-9):
    np.testing.assert_allclose(np.asarray(actual), np.asarray(expected), rtol=0, atol=tol)


def assert_ordered_along(result, d):
    for seg in result.segments:
        assert (seg[1] - seg[0]) @ d >= -1e-12
    if len(result.segments) > 1:
        starts = result.segments[:, 0] @ d
        assert np.all(np.diff(starts) > 0)


# --------------------------------------------------------------------------- unit cube


def test_axis_through_cube_centre_along_x_is_the_central_segment():
    r = run(unit_cube(), [0.5, 0.5, 0.5], [2.0, 0, 0])       # direction need not be unit
    assert r.kind == "segment_on_axis"
    assert r.distance == 0.0
    assert_close(r.points, [[0, 0.5, 0.5], [1, 0.5, 0.5]])
    assert r.segments.shape == (1, 2, 3)
    assert_close(r.segments[0], r.points)


def test_segment_is_ordered_along_the_axis_direction():
    r = run(unit_cube(), [0.3, 0.5, 0.5], [-1.0, 0, 0])
    assert_close(r.points, [[1, 0.5, 0.5], [0, 0.5, 0.5]])


def test_axis_along_a_space_diagonal_gives_the_diagonal():
    r = run(unit_cube(), [2.0, 2.0, 2.0], [1.0, 1.0, 1.0])
    assert r.kind == "segment_on_axis"
    assert_close(r.points, [[0, 0, 0], [1, 1, 1]])


def test_axis_lying_in_a_face_gives_the_segment_on_that_face():
    r = run(unit_cube(), [0.5, 0.0, 0.25], [1.0, 0, 0])
    assert r.kind == "segment_on_axis" and r.distance == 0.0
    assert_close(r.points, [[0, 0, 0.25], [1, 0, 0.25]])


def test_axis_along_a_cube_edge_gives_that_edge():
    r = run(unit_cube(), [0.5, 1.0, 1.0], [1.0, 0, 0])
    assert r.kind == "segment_on_axis"
    assert_close(r.points, [[0, 1, 1], [1, 1, 1]])


def test_axis_missing_the_cube_parallel_to_an_edge_gives_that_edge():
    r = run(unit_cube(), [2.0, 2.0, 0.3], [0, 0, 1.0])
    assert r.kind == "segment_near_axis"
    assert_close(r.points, [[1, 1, 0], [1, 1, 1]])
    assert r.distance == pytest.approx(SQ2, abs=1e-12)


def test_axis_missing_the_cube_parallel_to_a_face_gives_a_segment_across_that_face():
    r = run(unit_cube(), [0.3, 2.0, 0.5], [1.0, 0, 0])
    assert r.kind == "segment_near_axis"
    assert_close(r.points, [[0, 1, 0.5], [1, 1, 0.5]])
    assert r.distance == pytest.approx(1.0, abs=1e-12)


def test_skew_axis_missing_the_cube_nearest_a_vertex_gives_that_vertex():
    # distance² from (x, y, z) to the line z = 2, x + y = 4 is (2 − z)² + (x + y − 4)²/2,
    # least over the cube at the single vertex (1, 1, 1): √3.
    r = run(unit_cube(), [2.0, 2.0, 2.0], [1.0, -1.0, 0])
    assert r.kind == "point"
    assert_close(r.points, [[1, 1, 1]])
    assert r.distance == pytest.approx(SQ3, abs=1e-12)
    assert r.segments.shape == (0, 2, 3)


def test_a_point_of_minimum_speed_at_a_vertex_is_that_vertex_exactly():
    # Axes near the skew one above, turned and moved a little (seeded): the set stays the
    # vertex (1, 1, 1). The line's own nearest point carries round-off (e.g. 1 − 2⁻⁵³); the
    # answer is the vertex itself, so that the drawing does not move while a drag keeps it.
    rng = np.random.default_rng(7)
    for _ in range(40):
        point = np.array([2.0, 2.0, 2.0]) + 0.05 * rng.normal(size=3)
        direction = np.array([1.0, -1.0, 0.0]) + 0.05 * rng.normal(size=3)
        r = run(unit_cube(), point, direction)
        assert r.kind == "point" and r.element is not None and r.element.kind == "vertex"
        assert r.points.tolist() == [[1.0, 1.0, 1.0]]


def test_skew_axis_missing_the_cube_nearest_an_edge_interior_gives_that_edge_point():
    # the line (0.5, 2 + s, 2 − s): distance² from (x, 1, 1) is (x − 0.5)² + 2
    r = run(unit_cube(), [0.5, 2.0, 2.0], [0, 1.0, -1.0])
    assert r.kind == "point"
    assert_close(r.points, [[0.5, 1, 1]])
    assert r.distance == pytest.approx(SQ2, abs=1e-12)


def test_axis_touching_the_cube_only_at_a_vertex_gives_that_point_at_distance_zero():
    r = run(unit_cube(), [1.0, 1.0, 1.0], [1.0, -1.0, 0])
    assert r.kind == "point" and r.distance == 0.0
    assert_close(r.points, [[1, 1, 1]])


# --------------------------------------------------------------------------- Example 8.3.1


def example_831_isa():
    p0 = (12 - SQ3) / 18 * np.array([SQ2, 1.0, 0.0])
    omega = 0.5 * np.array([-1.0, SQ2, 0.0])
    return p0, omega


def test_example_831c_isa_misses_the_plate_and_vertex_p2_has_minimum_speed():
    # The ISA of Example 8.3.1 lies in the plate's plane but misses the triangle: the vertex
    # speeds (4 ∓ √2)/4, (4 − √3)/4 are all positive, and the speed is linear in the plane.
    # The slowest plate point is P2, with speed (4 − √3)/4 = ‖ω‖ d, ‖ω‖ = √3/2.
    p0, omega = example_831_isa()
    r = run(plate(PLATE), p0, omega)
    assert r.kind == "point"
    assert_close(r.points, [[0.0, SQ3 / 3, 0.0]])
    assert r.distance == pytest.approx((4 - SQ3) / (2 * SQ3), abs=1e-12)
    c_dot = np.array([0, 0, (12 - SQ3) / 12])
    speed = np.linalg.norm(c_dot + np.cross(omega, r.points[0]))   # c = 0
    assert speed == pytest.approx((4 - SQ3) / 4, abs=1e-12)
    assert speed == pytest.approx(np.linalg.norm(omega) * r.distance, abs=1e-12)


@pytest.mark.parametrize("shift", [0.0, 0.3, -0.25, -0.5])
def test_axis_in_the_mid_plane_of_a_thin_plate_gives_its_chord_across_the_triangle(shift):
    # the Example's ISA direction, moved so that it crosses the plate (the flat case)
    _, omega = example_831_isa()
    n2 = np.array([SQ2, 1.0]) / SQ3                      # unit normal of the line in the plane
    p2 = shift * n2
    expected = chord_2d(p2, omega[:2], PLATE)
    r = run(plate(PLATE), [*p2, 0.0], omega)
    assert r.kind == "segment_on_axis" and r.distance == 0.0
    assert_close(r.points, [[*expected[0], 0.0], [*expected[1], 0.0]])


def test_axis_in_the_plane_of_a_zero_thickness_two_sided_plate_gives_its_chord():
    p = np.array([[*q, 0.0] for q in PLATE])
    faces = np.array([[0, 1, 2], [0, 2, 1]])             # closed: front and back
    d = np.array([1.0, 0.2, 0.0])
    expected = chord_2d([0.0, 0.0], d[:2], PLATE)
    r = min_speed_set(p, faces, np.zeros(3), d)
    assert r.kind == "segment_on_axis"
    assert_close(r.points, [[*expected[0], 0.0], [*expected[1], 0.0]])


# --------------------------------------------------------------------------- tetrahedron, ball


def test_tetrahedron_altitude_axis_gives_the_altitude():
    t = regular_tetrahedron()
    p = t.vertices
    foot = p[:3].mean(axis=0)
    r = run(t, foot, p[3] - foot)
    assert r.kind == "segment_on_axis"
    assert_close(r.points, [foot, p[3]])


def exercise_81_motion():
    """Exercise 8.1 (a)–(d), solved from rigidity: v1 unit along P1P4, v2 ∥ P2P3, v3 in P1P2P3."""
    p = regular_tetrahedron().vertices
    v1 = p[3] - p[0]
    u23 = p[2] - p[1]
    alpha = (v1 @ (p[1] - p[0])) / (u23 @ (p[1] - p[0]))    # (v2 − v1)·(p2 − p1) = 0
    v2 = alpha * u23
    normal = np.cross(p[1] - p[0], p[2] - p[0])
    A = np.array([p[2] - p[0], p[2] - p[1], normal])
    b = np.array([v1 @ (p[2] - p[0]), v2 @ (p[2] - p[1]), 0.0])
    v3 = np.linalg.solve(A, b)
    cpm = lambda x: np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])  # noqa: E731
    # v_i − v1 = ω × (p_i − p1) = −CPM(p_i − p1) ω
    M = np.vstack([-cpm(p[1] - p[0]), -cpm(p[2] - p[0])])
    omega, *_ = np.linalg.lstsq(M, np.concatenate([v2 - v1, v3 - v1]), rcond=None)
    assert np.allclose(M @ omega, np.concatenate([v2 - v1, v3 - v1]), atol=1e-12)
    return p[0], v1, omega


def test_exercise_81e_returned_points_are_the_slowest_points_of_the_tetrahedron():
    t = regular_tetrahedron()
    p1, v1, omega = exercise_81_motion()
    p0 = p1 + np.cross(omega, v1) / (omega @ omega)          # a point of the ISA (3.70)
    r = run(t, p0, omega)
    speed = lambda x: np.linalg.norm(v1 + np.cross(omega, np.atleast_2d(x) - p1), axis=1)  # noqa
    rng = np.random.default_rng(81)
    inside = rng.dirichlet(np.ones(4), 4000) @ t.vertices
    surface, _ = trimesh.sample.sample_surface(t, 4000, seed=81)
    candidates = np.vstack([t.vertices, inside, surface])
    s_set = speed(r.points)
    assert np.ptp(s_set) < 1e-12                              # the whole set has the same speed
    assert s_set.min() <= speed(candidates).min() + 1e-12
    s0 = abs(v1 @ omega) / np.linalg.norm(omega)             # speed along the ISA
    assert s_set[0] == pytest.approx(math.hypot(s0, np.linalg.norm(omega) * r.distance), abs=1e-12)


def test_ball_axis_through_antipodal_vertices_gives_that_diameter():
    ball = trimesh.creation.icosphere(subdivisions=2, radius=2.0)
    v = ball.vertices[0]
    assert np.isclose(ball.vertices, -v, rtol=0, atol=1e-12).all(axis=1).any()   # antipode present
    r = run(ball, [0, 0, 0], v)
    assert r.kind == "segment_on_axis"
    assert_close(r.points, [-v, v])


def test_ball_axis_missing_it_gives_the_nearest_surface_point():
    ball = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    a, d = np.array([0.3, 2.5, -0.4]), np.array([1.0, 0.2, 0.3])
    r = run(ball, a, d)
    edges = ball.edges_unique
    expected = line_segment_distance(a, d, ball.vertices[edges[:, 0]], ball.vertices[edges[:, 1]])
    assert r.distance == pytest.approx(expected.min(), abs=1e-12)
    assert r.kind == "point"
    assert dist_to_line(r.points, a, d)[0] == pytest.approx(r.distance, abs=1e-12)


# --------------------------------------------------------------------------- non-convex bodies


def two_boxes():
    return trimesh.util.concatenate([box([0, 0, 0], [1, 1, 1]), box([2, 0, 0], [3, 1, 1])])


def test_two_disjoint_boxes_along_the_axis_give_two_segments():
    r = run(two_boxes(), [-5.0, 0.5, 0.5], [1.0, 0, 0])
    assert r.kind == "segment_on_axis"
    assert_close(r.segments, [[[0, .5, .5], [1, .5, .5]], [[2, .5, .5], [3, .5, .5]]])
    assert any(np.allclose(r.points, s) for s in r.segments)


def test_two_boxes_missing_the_axis_give_two_nearest_edges():
    r = run(two_boxes(), [0.0, 2.0, 2.0], [1.0, 0, 0])
    assert r.kind == "segment_near_axis"
    assert r.distance == pytest.approx(SQ2, abs=1e-12)
    assert_close(r.segments, [[[0, 1, 1], [1, 1, 1]], [[2, 1, 1], [3, 1, 1]]])


def test_u_shape_axis_across_both_arms_gives_two_segments():
    r = run(u_shape(), [0.0, 1.5, 0.5], [1.0, 0, 0])
    assert_close(r.segments, [[[0, 1.5, .5], [1, 1.5, .5]], [[2, 1.5, .5], [3, 1.5, .5]]])
    assert_ordered_along(r, np.array([1.0, 0, 0]))


def test_u_shape_axis_along_the_notch_floor_is_one_segment_through_arms_and_floor():
    r = run(u_shape(), [0.0, 1.0, 0.5], [1.0, 0, 0])
    assert r.kind == "segment_on_axis"
    assert_close(r.segments, [[[0, 1, .5], [3, 1, .5]]])


def test_u_shape_axis_through_the_notch_gives_only_the_bar():
    r = run(u_shape(), [1.5, 5.0, 0.5], [0, -1.0, 0])
    assert_close(r.segments, [[[1.5, 1, .5], [1.5, 0, .5]]])


def test_u_shape_axis_above_both_arms_gives_both_arm_tops():
    r = run(u_shape(), [0.0, 3.0, 0.5], [1.0, 0, 0])
    assert r.kind == "segment_near_axis" and r.distance == pytest.approx(1.0, abs=1e-12)
    assert_close(r.segments, [[[0, 2, .5], [1, 2, .5]], [[2, 2, .5], [3, 2, .5]]])


def test_axis_along_the_arm_tops_of_a_u_shape_does_not_bridge_the_notch():
    # the line (s, 2, 0.5) lies on the arms' top faces y = 2 and crosses the notch in the air
    r = run(u_shape(), [5.0, 2.0, 0.5], [1.0, 0, 0])
    assert r.kind == "segment_on_axis" and r.distance == 0.0
    assert_close(r.segments, [[[0, 2, .5], [1, 2, .5]], [[2, 2, .5], [3, 2, .5]]])


def test_axis_grazing_a_u_shape_at_two_corners_only_gives_a_point_not_a_bridge():
    # the line (1 + s, 2, s) touches the arm tops only at the corners (1, 2, 0) and (2, 2, 1)
    r = run(u_shape(), [1.0, 2.0, 0.0], [1.0, 0, 1.0])
    assert r.kind == "point" and r.distance == 0.0
    assert_close(r.points, [[1, 2, 0]])


# --------------------------------------------------------------------------- properties

SHAPES = ("box", "tetra", "ball")
MODES = ("random", "through_interior", "edge_parallel", "vertex", "through_vertex", "along_edge",
         "face_plane")


def random_rotation(rng):
    q = rng.normal(size=4)
    return trimesh.transformations.quaternion_matrix(q / np.linalg.norm(q))[:3, :3]


def random_case(shape, seed, log_scale, mode):
    """A randomly rotated, translated and scaled convex mesh and an axis (point, direction)."""
    rng = np.random.default_rng(seed)
    if shape == "box":
        mesh = trimesh.creation.box(extents=rng.uniform(0.2, 1.0, 3))
    elif shape == "tetra":
        mesh = regular_tetrahedron()
    else:
        mesh = trimesh.creation.icosphere(subdivisions=int(rng.integers(1, 3)))
    scale = 10.0 ** log_scale
    R = random_rotation(rng)
    v = (mesh.vertices @ R.T + rng.uniform(-2, 2, 3)) * scale
    mesh = trimesh.Trimesh(v, mesh.faces, process=False)
    size = np.linalg.norm(np.ptp(v, axis=0))
    if mode == "random":
        a = mesh.vertices.mean(axis=0) + rng.normal(size=3) * size
        d = rng.normal(size=3)
    elif mode == "through_interior":
        a = rng.dirichlet(np.ones(len(v))) @ v
        d = rng.normal(size=3)
    elif mode == "edge_parallel":
        i, j = mesh.edges_unique[rng.integers(len(mesh.edges_unique))]
        d = v[j] - v[i]
        off = np.cross(d, rng.normal(size=3))
        a = 0.5 * (v[i] + v[j]) + off / np.linalg.norm(off) * size * rng.uniform(-0.5, 0.5)
    elif mode == "vertex":  # near a vertex
        a = v[rng.integers(len(v))] + rng.normal(size=3) * size * 0.05
        d = rng.normal(size=3)
    elif mode == "through_vertex":
        a = v[rng.integers(len(v))]
        d = rng.normal(size=3)
    elif mode == "along_edge":
        i, j = mesh.edges_unique[rng.integers(len(mesh.edges_unique))]
        a, d = v[i] + rng.uniform(-2, 2) * (v[j] - v[i]), v[j] - v[i]
    else:  # in the plane of a face, crossing it or not
        f = mesh.faces[rng.integers(len(mesh.faces))]
        w = rng.dirichlet(np.ones(3)) * rng.uniform(0.5, 1.5)
        a = v[f[0]] + w[1] * (v[f[1]] - v[f[0]]) + w[2] * (v[f[2]] - v[f[0]])
        d = rng.normal(size=2) @ np.array([v[f[1]] - v[f[0]], v[f[2]] - v[f[0]]])
    return mesh, a, d * 10.0 ** rng.uniform(-3, 3)


case_args = dict(shape=st.sampled_from(SHAPES), seed=st.integers(0, 2**32 - 1),
                 log_scale=st.floats(-3, 3),
                 mode=st.sampled_from(MODES))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**case_args)
def test_returned_set_lies_in_the_body_at_the_stated_distance_and_nothing_is_nearer(
        shape, seed, log_scale, mode):
    mesh, a, d = random_case(shape, seed, log_scale, mode)
    e = d / np.linalg.norm(d)
    size = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    tol = 1e-8 * size
    r = run(mesh, a, d)

    # every returned point is in/on the (convex) body, at `distance` from the axis
    pts = np.vstack([r.points, r.segments.reshape(-1, 3)])
    n, v0 = mesh.face_normals, mesh.vertices[mesh.faces[:, 0]]
    assert (np.einsum("fj,pfj->pf", n, pts[:, None, :] - v0[None]) <= tol).all()
    assert np.abs(dist_to_line(pts, a, d) - r.distance).max() <= tol
    if r.kind != "point":
        seg = r.points[1] - r.points[0]
        assert np.linalg.norm(seg - (seg @ e) * e) <= tol and seg @ e > 0
        assert len(r.segments) == 1 and np.allclose(r.segments[0], r.points, rtol=0, atol=tol)

    # the distance from the body to the axis, computed independently
    clip = clip_line_convex(mesh, a, e)
    edges = mesh.edges_unique
    d_edges = line_segment_distance(a, e, mesh.vertices[edges[:, 0]], mesh.vertices[edges[:, 1]])
    expected = 0.0 if clip is not None else d_edges.min()
    assert abs(r.distance - expected) <= tol
    if clip is not None and clip[1] - clip[0] > tol:
        assert r.kind == "segment_on_axis"
        assert_close(r.points, [a + clip[0] * e, a + clip[1] * e], tol)
    if r.kind == "segment_on_axis":
        assert r.distance == 0.0
    # an edge parallel to the axis at the least distance must be part of the set
    ends = np.column_stack([dist_to_line(mesh.vertices[edges[:, k]], a, e) for k in (0, 1)])
    full = np.flatnonzero((ends <= expected + tol * 1e-2).all(axis=1))
    if full.size:
        assert r.kind != "point"
        t_set = np.sort((r.points - a) @ e)
        for i, j in edges[full]:
            for x in (mesh.vertices[i], mesh.vertices[j]):
                assert t_set[0] - tol <= (x - a) @ e <= t_set[1] + tol

    # nothing in the body is nearer the axis: vertices, surface samples, interior samples
    rng = np.random.default_rng(seed ^ 0x5EED)
    surface, _ = trimesh.sample.sample_surface(mesh, 2000, seed=rng)
    interior = rng.dirichlet(np.ones(len(mesh.vertices)) * 0.3, 1000) @ mesh.vertices
    others = np.vstack([mesh.vertices, surface, interior])
    assert dist_to_line(others, a, d).min() >= r.distance - tol


@settings(max_examples=100, deadline=None)
@given(**case_args)
def test_result_scales_with_the_body_mm_and_m_give_the_same_set(shape, seed, log_scale, mode):
    mesh, a, d = random_case(shape, seed, log_scale, mode)
    size = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    r1 = run(mesh, a, d)
    r2 = min_speed_set(mesh.vertices * 1000.0, mesh.faces, a * 1000.0, d)
    assert r1.kind == r2.kind
    assert r2.distance == pytest.approx(1000.0 * r1.distance, rel=1e-9, abs=1e-9 * size * 1000)
    assert_close(r2.points / 1000.0, r1.points, 1e-9 * size)
    assert r2.segments.shape == r1.segments.shape


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), log_scale=st.floats(-3, 3))
def test_two_boxes_on_a_random_rigid_placement_give_two_segments(seed, log_scale):
    rng = np.random.default_rng(seed)
    R, shift, scale = random_rotation(rng), rng.uniform(-3, 3, 3), 10.0 ** log_scale
    m = two_boxes()
    v = (m.vertices @ R.T + shift) * scale
    y, z = rng.uniform(0.05, 0.95, 2)
    a = (np.array([rng.uniform(-5, 5), y, z]) @ R.T + shift) * scale
    d = R[:, 0] * rng.choice([-1.0, 1.0])
    r = min_speed_set(v, m.faces, a, d)
    expected = (np.array([[[0, y, z], [1, y, z]], [[2, y, z], [3, y, z]]]) @ R.T + shift) * scale
    if d @ R[:, 0] < 0:
        expected = expected[::-1, ::-1]
    assert r.kind == "segment_on_axis"
    assert_close(r.segments, expected, 1e-9 * scale * 4)


U_CELLS = [([0, 0, 0], [1, 1, 1]), ([1, 0, 0], [2, 1, 1]), ([2, 0, 0], [3, 1, 1]),
           ([0, 1, 0], [1, 2, 1]), ([2, 1, 0], [3, 2, 1])]          # the U as a union of boxes


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), log_scale=st.floats(-3, 3),
       mode=st.sampled_from(("random", "through_interior", "principal")))
def test_non_convex_u_shape_set_is_the_union_of_its_convex_cells_sets(seed, log_scale, mode):
    rng = np.random.default_rng(seed)
    R, shift, scale = random_rotation(rng), rng.uniform(-3, 3, 3), 10.0 ** log_scale
    place = lambda x: (np.asarray(x, float) @ R.T + shift) * scale          # noqa: E731
    u = u_shape()
    v = place(u.vertices)
    cells = [box(lo, hi) for lo, hi in U_CELLS]
    cells = [trimesh.Trimesh(place(c.vertices), c.faces, process=False) for c in cells]
    if mode == "random":
        a, d = place(rng.uniform(-1, 4, 3)), rng.normal(size=3)
    elif mode == "through_interior":
        a, d = place(rng.uniform([0, 0, 0], [3, 1, 1])), rng.normal(size=3)
    else:
        a, d = place(rng.uniform(-1, 4, 3)), R[:, rng.integers(3)]
    e = d / np.linalg.norm(d)
    size = np.linalg.norm(np.ptp(v, axis=0))
    tol = 1e-8 * size
    r = min_speed_set(v, u.faces, a, d)

    # independent answer: clip the axis against each convex cell and merge the intervals
    clips = sorted(c for c in (clip_line_convex(m, a, e) for m in cells) if c is not None)
    merged = []
    for lo, hi in clips:
        if merged and lo <= merged[-1][1] + tol:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    if merged:
        assert r.distance == 0.0
        if all(hi - lo > tol for lo, hi in merged):
            assert r.kind == "segment_on_axis"
            expected = np.array([[a + lo * e, a + hi * e] for lo, hi in merged])
            assert_close(r.segments, expected, tol)
    else:
        d_min = min(line_segment_distance(a, e, m.vertices[m.edges_unique[:, 0]],
                                          m.vertices[m.edges_unique[:, 1]]).min() for m in cells)
        assert r.distance == pytest.approx(d_min, abs=tol)
        assert r.kind != "segment_on_axis"

    pts = np.vstack([r.points, r.segments.reshape(-1, 3)])
    assert np.abs(dist_to_line(pts, a, d) - r.distance).max() <= tol
    in_cell = np.zeros(len(pts), bool)
    for m in cells:
        n, v0 = m.face_normals, m.vertices[m.faces[:, 0]]
        in_cell |= (np.einsum("fj,pfj->pf", n, pts[:, None, :] - v0[None]) <= tol).all(axis=1)
    assert in_cell.all()
    samples = np.vstack([v, trimesh.sample.sample_surface(
        trimesh.Trimesh(v, u.faces, process=False), 3000, seed=rng)[0]])
    assert dist_to_line(samples, a, d).min() >= r.distance - tol


def test_mesh_with_one_vertex_copy_per_face_gives_the_same_set_as_the_merged_mesh():
    ball = trimesh.creation.icosphere(subdivisions=2)
    soup_v = ball.vertices[ball.faces].reshape(-1, 3)          # STL-like: no shared vertices
    soup_f = np.arange(len(soup_v)).reshape(-1, 3)
    a, d = [0.2, -0.1, 0.3], [1.0, 2.0, -0.5]
    assert_close(min_speed_set(soup_v, soup_f, a, d).segments, run(ball, a, d).segments)


def test_any_point_of_the_axis_gives_the_same_set_even_far_along_it():
    c = unit_cube()
    d = np.array([1.0, 0.3, -0.2])
    r1 = run(c, [0.5, 0.5, 0.5], d)
    r2 = run(c, np.array([0.5, 0.5, 0.5]) + 1e6 * d, d)
    assert_close(r2.points, r1.points, 1e-8)


def test_unreferenced_vertices_are_ignored():
    c = unit_cube()
    v = np.vstack([c.vertices, [[1e9, 1e9, 1e9]]])
    r = min_speed_set(v, c.faces, [2.0, 2.0, 2.0], [1.0, -1.0, 0])
    assert r.kind == "point"
    assert_close(r.points, [[1, 1, 1]])


def test_result_arrays_are_read_only():
    r = run(unit_cube(), [0.5, 0.5, 0.5], [1.0, 0, 0])
    with pytest.raises(ValueError):
        r.points[0, 0] = 7.0
    with pytest.raises(ValueError):
        r.segments[0, 0, 0] = 7.0


# --------------------------------------------------------------------------- bad input


def test_zero_axis_direction_is_refused():
    c = unit_cube()
    with pytest.raises(ZeroAxisDirectionError, match="axis_direction.*zero"):
        min_speed_set(c.vertices, c.faces, np.zeros(3), np.zeros(3))
    assert issubclass(ZeroAxisDirectionError, ValueError)


@pytest.mark.parametrize("which", ["vertices", "axis_point", "axis_direction"])
def test_nan_input_is_refused_naming_the_value(which):
    c = unit_cube()
    args = dict(vertices=np.array(c.vertices), faces=c.faces, axis_point=np.zeros(3),
                axis_direction=np.ones(3))
    args[which] = np.array(args[which], dtype=float)
    args[which].flat[1] = np.nan
    with pytest.raises(InputError, match=which + r"\[.*finite"):
        min_speed_set(**args)


def test_empty_mesh_is_refused():
    with pytest.raises(EmptyMeshError, match="no vertices"):
        min_speed_set(np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros(3), np.ones(3))
    c = unit_cube()
    with pytest.raises(EmptyMeshError, match="no faces"):
        min_speed_set(c.vertices, np.zeros((0, 3), int), np.zeros(3), np.ones(3))
    assert issubclass(EmptyMeshError, ValueError)


def test_open_or_inconsistently_oriented_mesh_is_refused():
    c = unit_cube()
    with pytest.raises(OpenMeshError, match="not closed"):
        min_speed_set(c.vertices, c.faces[1:], np.zeros(3), np.ones(3))
    flipped = np.array(c.faces)
    flipped[0] = flipped[0, ::-1]
    with pytest.raises(OpenMeshError, match="inconsistently oriented"):
        min_speed_set(c.vertices, flipped, np.zeros(3), np.ones(3))


def test_inward_oriented_closed_mesh_gives_the_same_set():
    c = unit_cube()
    r1 = run(c, [0.2, 0.5, 0.5], [1, 0.1, 0])
    r2 = min_speed_set(c.vertices, np.array(c.faces)[:, ::-1], [0.2, 0.5, 0.5], [1, 0.1, 0])
    assert r1.kind == r2.kind
    assert_close(r2.segments, r1.segments)


@pytest.mark.parametrize("faces, message", [
    (np.array([[0, 1, 99]]), "out of range"),
    (np.array([[0.5, 1, 2]]), "integers"),
    (np.array([0, 1, 2]), "shape"),
])
def test_malformed_faces_are_refused(faces, message):
    c = unit_cube()
    with pytest.raises(InputError, match=message):
        min_speed_set(c.vertices, faces, np.zeros(3), np.ones(3))


def test_wrong_shapes_and_zero_size_mesh_are_refused():
    c = unit_cube()
    with pytest.raises(InputError, match="axis_point.*3-vector"):
        min_speed_set(c.vertices, c.faces, np.zeros(2), np.ones(3))
    with pytest.raises(InputError, match="vertices.*\\(V, 3\\)"):
        min_speed_set(c.vertices[:, :2], c.faces, np.zeros(3), np.ones(3))
    with pytest.raises(DegenerateMeshError, match="coincide"):
        min_speed_set(np.ones((3, 3)), np.array([[0, 1, 2], [0, 2, 1]]), np.zeros(3), np.ones(3))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_mesh_checked_once_gives_the_same_set_as_the_raw_arrays(seed):
    rng = np.random.default_rng(seed)
    mesh = trimesh.creation.icosphere(subdivisions=1, radius=float(rng.uniform(0.1, 10.0)))
    if rng.random() < 0.5:
        mesh = trimesh.creation.box(extents=rng.uniform(0.1, 5.0, 3))
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    a, d = rng.normal(size=3) * 2.0, rng.normal(size=3)
    raw = min_speed_set(v, f, a, d)
    checked = min_speed_set(closed_mesh(v, f), None, a, d)
    assert raw.kind == checked.kind
    assert np.array_equal(raw.points, checked.points)
    assert raw.distance == checked.distance


def test_raw_vertices_without_faces_are_refused_naming_faces():
    with pytest.raises(InputError, match="got None") as err:
        min_speed_set(np.eye(3), None, np.zeros(3), np.ones(3))
    assert err.value.where == "faces"


def test_a_mesh_is_checked_when_prepared():
    with pytest.raises(OpenMeshError):
        closed_mesh(np.eye(3), np.array([[0, 1, 2]]))


# --------------------------------------------------------------------------- element kernel


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(1e-3, 1e3))
def test_faces_near_a_point_are_those_within_the_point_triangle_distance(seed, scale):
    """The precomputed per-face kernel of element_on_mesh picks exactly the faces the plain
    point-to-triangle distance puts within reach, at any scale."""
    from kinematics.bodyset import _faces_near, _point_triangle_distance, _triangles

    rng = np.random.default_rng(seed)
    mesh = trimesh.creation.icosphere(subdivisions=1, radius=scale)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    geo = _triangles(v, f)
    for _ in range(5):
        x = v[rng.integers(len(v))] * rng.uniform(0.9, 1.1) + rng.normal(0, 0.05 * scale, 3)
        within = rng.uniform(0.0, 0.3) * scale
        dist = _point_triangle_distance(np.repeat(x[None], len(f), 0), v[f])
        clear = np.abs(dist - within) > 1e-9 * scale  # not on the boundary of the test
        assert np.array_equal(_faces_near(geo, x, within)[clear], (dist <= within)[clear])


# --------------------------------------------------------------------------- the convex method


def corner_rows(element) -> list[tuple[float, ...]]:
    return sorted(tuple(row) for row in np.round(np.asarray(element.corners), 9))


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(shape=st.sampled_from(("box", "tetra")), seed=st.integers(0, 2**32 - 1),
       log_scale=st.floats(-3, 3), mode=st.sampled_from(MODES))
@example(shape="box", seed=3082371864, log_scale=0.3822714627843746, mode="edge_parallel")
def test_the_convex_method_gives_the_general_method_s_set(shape, seed, log_scale, mode):
    """A box or a tetrahedron is clipped against its face planes; the general method on its
    triangles gives the same set, distance and element, axes through vertices, along edges and
    in face planes included."""
    mesh, a, d = random_case(shape, seed, log_scale, mode)
    checked = closed_mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    assert checked.convex is not None
    size = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    fast = min_speed_set(checked, None, a, d)
    general = _mesh_min_speed_set(checked, *_validate_axis(a, d))
    assert fast.kind == general.kind
    assert fast.distance == pytest.approx(general.distance, rel=1e-9, abs=1e-9 * size)
    assert_close(fast.points, general.points, 1e-9 * size)
    assert fast.segments.shape == general.segments.shape
    assert fast.element is not None and general.element is not None
    assert fast.element.kind == general.element.kind
    scaled = 10.0 ** round(-math.log10(size))  # compare corners at the body's own scale
    assert corner_rows(BodyElement(fast.element.kind, fast.element.corners * scaled)) == \
        corner_rows(BodyElement(general.element.kind, general.element.corners * scaled))


def test_only_small_convex_solids_take_the_convex_method():
    def convex(mesh) -> bool:
        return closed_mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)).convex is not None

    assert convex(unit_cube()) and convex(regular_tetrahedron()) and convex(plate(PLATE))
    assert not convex(u_shape())                                      # not convex
    assert not convex(two_boxes())                                    # two solids
    flat = trimesh.Trimesh(np.array([[*q, 0.0] for q in PLATE]), [[0, 1, 2], [0, 2, 1]],
                           process=False)
    assert not convex(flat)                                           # no inside
    assert not convex(trimesh.creation.icosphere(subdivisions=1))     # 80 planes: numpy's
