"""The body's slowest points stated fully (issue 9): which element of the body they are
(typed, :class:`kinematics.bodyset.BodyElement`), the body's minimum speed (exact from the
worker, decimals at once), on the analytic ball and plate rather than their triangulations."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from kinematics.bodyset import (
    Polygon,
    Sphere,
    closed_mesh,
    min_speed_set,
    polygon_min_speed_set,
    slowest,
    sphere_min_speed_set,
)
from scenes.bodies import shared_body
from scenes.exact_worker import compute_forms
from scenes.presets import load_presets
from scenes.results_html import Units, results_blocks
from scenes.state import compute, exact_key, state_from_preset

PRESETS = load_presets()


def _results(pid: str):
    p = PRESETS[pid]
    state = state_from_preset(p)
    assert p.body is not None
    return p, state, compute(state, shared_body(p.body))


def _blocks(pid: str, *, exact: bool = False, pending: bool = False) -> dict[str, str]:
    p, state, results = _results(pid)
    key = exact_key(state)
    forms = compute_forms(key) if exact and key is not None else None
    return dict(results_blocks(results, Units(p), forms, pending))


# ----------------------------------------------------------------------------- the presets


def test_example_8_3_1_c_the_vertex_p2_with_speed_4_minus_sqrt3_over_4() -> None:
    _, _, results = _results("example-8.3.1")
    ms = results.analysis.min_speed_set
    assert ms is not None and ms.kind == "point" and ms.element is not None
    assert ms.element.kind == "vertex" and ms.element.data_points == (1,)
    assert np.allclose(ms.points[0], [0.0, math.sqrt(3) / 3, 0.0], atol=1e-15)
    assert ms.speed == pytest.approx((4 - math.sqrt(3)) / 4, abs=1e-15)
    decimals = _blocks("example-8.3.1")["min_speed"]
    assert "the vertex P2" in decimals and "0.567" in decimals
    exact = _blocks("example-8.3.1", exact=True)["min_speed"]
    assert "the vertex P2" in exact
    assert "Minimum speed of the body:" in exact
    assert 'aria-label="(4 − √3)/4"' in exact or 'aria-label="1 − √3/4"' in exact, exact


def test_exercise_8_1_e_f_a_point_of_the_edge_p1p2_with_speed_sqrt2_over_2() -> None:
    _, _, results = _results("exercise-8.1")
    ms = results.analysis.min_speed_set
    assert ms is not None and ms.element is not None
    assert ms.element.kind == "edge" and ms.element.data_points == (0, 1)
    assert np.allclose(ms.points[0], [0.25, math.sqrt(3) / 4, 0.0], atol=1e-15)
    assert ms.speed == pytest.approx(math.sqrt(2) / 2, abs=1e-15)
    exact = _blocks("exercise-8.1", exact=True)["min_speed"]
    assert "of the edge P1–P2" in exact and 'aria-label="√2/2"' in exact, exact


def test_exercise_8_13_the_chord_ends_on_the_sphere_at_20_20_20() -> None:
    p, _, results = _results("exercise-8.13")
    ms = results.analysis.min_speed_set
    assert ms is not None and ms.kind == "segment_on_axis"
    assert ms.element is not None and ms.element.kind == "interior"
    ends = ms.points[np.argsort(ms.points.sum(axis=1))]
    assert np.allclose(ends[0], [0.0, 0.0, 0.0], atol=1e-12 * 30)
    assert np.allclose(ends[1], [20.0, 20.0, 20.0], atol=1e-12 * 30)
    assert ms.speed == 0.0  # rolling without slipping, zero pitch: the axis is at rest
    html = _blocks("exercise-8.13")["min_speed"]
    assert "(20, 20, 20)" in html


@pytest.mark.parametrize("pid", ["demo-8.12-rotated-frame", "example-8.3.1", "exercise-8.2",
                                 "exercise-8.7", "example-8.3.2", "demo-8.3-converse"])
def test_a_plate_s_slowest_points_lie_in_its_plane(pid: str) -> None:
    p, _, results = _results(pid)
    ms = results.analysis.min_speed_set
    if ms is None:  # no screw axis (ω = 0 or undetermined)
        return
    corners = np.asarray(p.body.vertices, float)
    n = np.cross(corners[1] - corners[0], corners[2] - corners[0])
    n /= np.linalg.norm(n)
    size = np.ptp(corners, axis=0).max()
    assert np.all(np.abs((ms.points - corners[0]) @ n) <= 1e-12 * size), ms.points


def test_the_8_12_demo_s_slowest_point_is_the_midpoint_of_p1p3() -> None:
    _, _, results = _results("demo-8.12-rotated-frame")
    ms = results.analysis.min_speed_set
    assert ms is not None and ms.element is not None
    assert ms.element.kind == "edge" and ms.element.data_points == (0, 2)
    s13 = math.sqrt(13)
    assert np.allclose(ms.points[0], [0.0, 5 / (2 * s13), -1 / (2 * s13)], atol=1e-15)
    assert ms.speed == pytest.approx(math.sqrt(2) / 2, abs=1e-15)


def test_updating_shown_while_the_exact_forms_are_pending_and_gone_after() -> None:
    pending = _blocks("example-8.3.1", pending=True)
    assert "Updating…" in pending["min_speed"] and "0.567" in pending["min_speed"]
    assert "Updating…" in pending["omega"] and "Updating…" in pending["screw"]
    assert "Updating…" in pending["pending"]
    done = _blocks("example-8.3.1", exact=True)
    assert not any("Updating…" in text for text in done.values())
    assert "pending" not in done


# ----------------------------------------------------------------------------- the geometry


def test_sphere_chord_and_nearest_point() -> None:
    ball = Sphere(np.array([1.0, 2.0, 3.0]), 2.0)
    chord = sphere_min_speed_set(ball, [1.0, 2.0, 0.0], [0.0, 0.0, 5.0])
    assert chord.kind == "segment_on_axis"
    assert np.allclose(sorted(chord.points[:, 2]), [1.0, 5.0], atol=1e-15)
    miss = sphere_min_speed_set(ball, [4.0, 0.0, 3.0], [0.0, 1.0, 0.0])  # 3 from the centre
    assert miss.kind == "point" and miss.element is not None and miss.element.kind == "surface"
    assert miss.distance == pytest.approx(1.0)
    assert np.allclose(miss.points[0], [3.0, 2.0, 3.0])


def test_polygon_crossed_parallel_above_and_along_an_edge() -> None:
    tri = Polygon(np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]))
    crossed = polygon_min_speed_set(tri, [1.2, 0.5, 7.0], [0.1, 0.0, 1.0])
    assert crossed.kind == "point" and crossed.distance == 0.0
    assert crossed.element is not None and crossed.element.kind == "face"
    assert np.allclose(crossed.points[0], [0.5, 0.5, 0.0])
    above = polygon_min_speed_set(tri, [0.0, 0.5, 3.0], [1.0, 0.0, 0.0])
    assert above.kind == "segment_near_axis" and above.distance == pytest.approx(3.0)
    assert np.allclose(above.points, [[0.0, 0.5, 0.0], [1.5, 0.5, 0.0]])
    in_plane = polygon_min_speed_set(tri, [0.0, 0.5, 0.0], [1.0, 0.0, 0.0])
    assert in_plane.kind == "segment_on_axis"
    edge = polygon_min_speed_set(tri, [0.0, -1.0, 0.0], [1.0, 0.0, 0.0])
    assert edge.kind == "segment_near_axis" and edge.element is not None
    assert edge.element.kind == "edge" and edge.distance == pytest.approx(1.0)
    corner = polygon_min_speed_set(tri, [-1.0, -1.0, 0.0], [1.0, -1.0, 0.0])
    assert corner.kind == "point" and corner.element is not None
    assert corner.element.kind == "vertex" and np.allclose(corner.points[0], 0.0)
    assert corner.distance == pytest.approx(math.sqrt(2))


def test_mesh_elements_of_a_cube_vertex_edge_face_interior() -> None:
    cube = trimesh.creation.box(extents=(2.0, 2.0, 2.0))  # corners at ±1
    mesh = closed_mesh(np.asarray(cube.vertices), np.asarray(cube.faces))

    def element(point, direction):
        return min_speed_set(mesh, None, point, direction).element

    assert element([2.0, 2.0, 2.0], [1.0, -1.0, 0.0]).kind == "vertex"
    assert element([2.0, 2.0, 0.0], [1.0, -1.0, 0.0]).kind == "edge"   # parallel to x − y
    assert element([2.0, 0.1, 0.2], [0.0, 1.0, 0.3]).kind == "face"    # above the face x = 1
    assert element([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]).kind == "interior"


def test_slowest_speed_is_the_axis_speed_and_the_distance_combined() -> None:
    tri = Polygon(np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]))
    ms = polygon_min_speed_set(tri, [-1.0, -1.0, 0.0], [1.0, -1.0, 0.0])
    out = slowest(ms, 0.3, 2.0, np.array([[0.0, 0, 0], [5, 5, 5], [2, 0, 0]]))
    assert out.speed == pytest.approx(math.hypot(0.3, 2.0 * math.sqrt(2)))
    assert out.element is not None and out.element.data_points == (0,)
