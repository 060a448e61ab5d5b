"""The opening camera of every preset (scenes.camera): pure geometry, no browser."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenes.bodies import shared_body
from scenes.camera import (
    APART,
    MIN_DISTANCE,
    PANEL_PX_PRESENT,
    Screen,
    basis,
    camera_content,
    fit_angular,
    frame,
    plane_normal,
    seen_apart,
    view_direction,
)
from scenes.drawing import fit_scales
from scenes.presets import load_presets
from scenes.state import compute, state_from_preset

PRESETS = load_presets()
SCREENS = (Screen(1280, 720), Screen(1280, 860), Screen(1920, 1080, PANEL_PX_PRESENT))


def to_px(points: np.ndarray, eye: np.ndarray, target: np.ndarray, screen: Screen
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel (x right, y up, from the screen's centre) and depth of each point."""
    forward = (target - eye) / np.linalg.norm(target - eye)
    right, up, f = basis(-forward)
    assert np.allclose(f, forward)
    d = np.asarray(points, float) - eye
    depth = d @ forward
    k = 0.5 * screen.height / math.tan(0.5 * screen.fov)
    return (d @ right) / depth * k, (d @ up) / depth * k, depth


def inside(x: np.ndarray, y: np.ndarray, screen: Screen, slack: float = 1e-6) -> bool:
    m = screen.margin - slack
    return bool(np.all(x >= -0.5 * screen.width + m) and np.all(x <= screen.right_limit - m)
                and np.all(np.abs(y) <= 0.5 * screen.height - m))


@pytest.mark.parametrize("screen", SCREENS)
def test_frame_shows_everything_left_of_the_panel_and_is_the_nearest(screen: Screen) -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        pts = rng.normal(size=(12, 3)) * rng.uniform(0.1, 10) + rng.normal(size=3) * 5
        direction = rng.normal(size=3)
        direction[2] = abs(direction[2]) + 0.1
        direction /= np.linalg.norm(direction)
        eye, target = frame(pts, direction, screen)
        x, y, depth = to_px(pts, eye, target, screen)
        assert np.all(depth > 0)
        assert inside(x, y, screen)
        # The nearest such camera: some point touches a side of the free area, or the
        # nearest point is at the near distance.
        m = screen.margin
        touch = min(np.min(np.abs(x - (-0.5 * screen.width + m))),
                    np.min(np.abs(x - (screen.right_limit - m))),
                    np.min(np.abs(np.abs(y) - (0.5 * screen.height - m))))
        extent = np.max(np.linalg.norm(pts - pts.mean(axis=0), axis=1))
        assert touch < 1e-6 * screen.width or depth.min() == pytest.approx(0.1 * extent)
        # Looking along -direction.
        assert np.allclose((target - eye) / np.linalg.norm(target - eye), -direction)


def test_frame_keeps_its_distance_and_still_shows_everything() -> None:
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    direction = np.array([1.0, -1.0, 0.7]) / np.linalg.norm([1.0, -1.0, 0.7])
    screen = Screen(1280, 720)
    eye, target = frame(pts, direction, screen, min_distance=10.0)
    centre = pts.mean(axis=0)
    assert (centre - eye) @ (-direction) == pytest.approx(10.0)
    x, y, _ = to_px(pts, eye, target, screen)
    assert inside(x, y, screen)
    # Centred in the free part of the screen (the bounds do not bind at that distance; the
    # eye is centred between the frustum's bounds, which in perspective is near, not at,
    # the centre of the points' pixel box).
    free_left, free_right = -0.5 * screen.width + screen.margin, screen.right_limit - screen.margin
    free_centre = 0.5 * (free_left + free_right)
    assert abs(0.5 * (x.min() + x.max()) - free_centre) < 0.02 * (free_right - free_left)
    assert abs(0.5 * (y.min() + y.max())) < 0.02 * screen.height


def test_a_panel_wider_than_the_screen_is_refused() -> None:
    with pytest.raises(ValueError, match="no room"):
        frame(np.zeros((2, 3)), np.array([0.0, -1.0, 0.0]), Screen(600, 400, panel=700))


def opening(preset_id: str, screen: Screen = SCREENS[0], solve: bool = False) -> dict:
    """The opening camera as View.fit_to_results makes it (``solve``: from the points and the
    named body points alone)."""
    preset = PRESETS[preset_id]
    state = state_from_preset(preset)
    body = shared_body(preset.body) if preset.body is not None else None
    results = compute(state, body)
    sc = fit_scales(state, body.mesh if body is not None else None)
    a, w = results.analysis, results.wrench
    omega = a.omega if a is not None else (w.force if w is not None else None)
    omega_dot = a.omega_dot if a is not None else None
    fit_angular(sc, omega, omega_dot)
    axis = None
    if a is not None and a.screw_axis is not None:
        axis = (a.screw_axis.point, a.screw_axis.direction)
    if solve:
        omega = omega_dot = axis = None
    named = np.array([at for _, at in preset.marks]) if preset.marks else None
    direction = view_direction(state.points(), omega, omega_dot, named)
    content = camera_content(sc, state, omega, omega_dot, axis)
    eye, target = frame(content, direction, screen, min_distance=MIN_DISTANCE * sc.size)
    return dict(state=state, sc=sc, omega=omega, direction=direction, content=content,
                eye=eye, target=target, screen=screen)


def seen_angle(cam: dict, i: int, j: int, k: int) -> tuple[float, float]:
    """(true, as seen) angle at point i between the edges to j and k, degrees."""
    pts = cam["state"].points()
    x, y, _ = to_px(pts, cam["eye"], cam["target"], cam["screen"])
    e1, e2 = pts[j] - pts[i], pts[k] - pts[i]
    s1 = np.array([x[j] - x[i], y[j] - y[i]])
    s2 = np.array([x[k] - x[i], y[k] - y[i]])

    def angle(u: np.ndarray, v: np.ndarray) -> float:
        return math.degrees(math.acos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v),
                                              -1, 1)))

    return angle(e1, e2), angle(s1, s2)


@pytest.mark.parametrize("preset_id", ["example-8.2.1a", "example-8.2.1b", "example-8.2.1c",
                                       "example-8.2.2", "exercise-8.8"])
def test_cube_presets_show_the_face_of_the_three_points(preset_id: str) -> None:
    """The cube's P1P2 and P1P3 are 45° apart; the old camera showed them 10° apart."""
    cam = opening(preset_id)
    true, seen = seen_angle(cam, 0, 1, 2)
    assert true == pytest.approx(45.0)
    assert 36.0 <= seen <= 56.0, seen
    normal = plane_normal(cam["state"].points())
    assert normal is not None
    assert math.degrees(math.acos(abs(normal @ cam["direction"]))) <= 40.0


@pytest.mark.parametrize("preset_id", list(PRESETS))
@pytest.mark.parametrize("screen", SCREENS)
def test_every_preset_opens_showing_its_problem(preset_id: str, screen: Screen) -> None:
    cam = opening(preset_id, screen)
    # Everything that must be seen is on screen, left of the panel.
    x, y, depth = to_px(cam["content"], cam["eye"], cam["target"], screen)
    assert np.all(depth > 0) and inside(x, y, screen), preset_id
    # The points' plane at a good angle: within 40° of face-on.
    normal = plane_normal(cam["state"].points())
    if normal is not None:
        assert math.degrees(math.acos(min(1.0, abs(normal @ cam["direction"])))) <= 40.0
    # ω (and the screw axis along it) seen across, not end-on.
    omega = cam["omega"]
    if omega is not None and np.linalg.norm(omega) > 0:
        off = math.degrees(math.acos(abs(omega @ cam["direction"]) / np.linalg.norm(omega)))
        assert off >= 40.0, (preset_id, off)
    # Seen from above, never from under the floor.
    assert cam["direction"][2] > 0.2
    # The body fills a fair part of the free area (not a speck).
    box = to_px(cam["content"][:8], cam["eye"], cam["target"], screen)
    free_width = screen.right_limit + 0.5 * screen.width - 2 * screen.margin
    assert max(np.ptp(box[0]) / free_width, np.ptp(box[1]) / screen.height) > 0.2


@pytest.mark.parametrize("solve", [True, False], ids=["solve", "explore"])
@pytest.mark.parametrize("preset_id", [p for p in PRESETS if PRESETS[p].marks])
def test_no_two_named_points_open_on_top_of_each_other(preset_id: str, solve: bool) -> None:
    """Exercise 8.1 in Solve mode opened with P4 seen on P3: the tetrahedron looked flat and
    the two labels touched (found by a reviewer). Every two of the data points and the named
    body points are now seen apart by a fifth of their spread or more (P4 and P3 were 0.167
    of it apart), the size of a label (APART is where the camera starts to avoid a view)."""
    cam = opening(preset_id, solve=solve)
    pts = np.concatenate([cam["state"].points(), [at for _, at in PRESETS[preset_id].marks]])
    apart = seen_apart(pts, cam["direction"][None, :])[0]
    assert apart >= 0.2 and APART >= 0.2, (preset_id, apart)
