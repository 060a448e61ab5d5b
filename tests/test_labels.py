"""The screen-space label layout (scenes.labels): a pure function of anchors, sizes, a camera
and a viewport. Plus the layout the app really produces for every preset.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import pytest
import viser
from hypothesis import given, settings
from hypothesis import strategies as st

from scenes.labels import (
    RING,
    Box,
    FixedLabel,
    Headline,
    Label,
    Projection,
    Vec3,
    Viewport,
    carry_layout,
    label_size,
    layout_labels,
)

VIEWPORT = Viewport()
DEPTH = 10.0
# Looking along +y from 10 units away: world x is screen x, world z is screen y.
CAMERA = Projection.look_at(np.array([0.0, -DEPTH, 0.0]), np.zeros(3), VIEWPORT, near=1e-6)


def at(x: float, y: float) -> tuple[float, float, float]:
    """The world point seen at screen pixel (x, y) (from the centre, y up), depth 10."""
    return CAMERA.to_world(x, y, DEPTH)


def overlaps(a: Box, b: Box) -> bool:
    return min(a[2], b[2]) - max(a[0], b[0]) > 1e-9 and min(a[3], b[3]) - max(a[1], b[1]) > 1e-9


def screen_box(position: tuple[float, float, float], size: tuple[float, float]) -> Box:
    px = CAMERA.to_screen(position)
    assert px is not None
    w, h = size
    return px[0] - w / 2, px[1] - h / 2, px[0] + w / 2, px[1] + h / 2


NEXT_TO = float(np.hypot(5.0, 3.0))
"""How far a label's box is from its anchor on the first ring: 5 px aside, 3 px up or down."""
FARTHEST = NEXT_TO + 3 * 16.0
"""... and on the last ring (three steps of 16 px farther out)."""


def gap(anchor: tuple[float, float, float], box: Box) -> float:
    """Screen distance from an anchor to the nearest point of a box (0 inside)."""
    px = CAMERA.to_screen(anchor)
    assert px is not None
    dx = max(box[0] - px[0], 0.0, px[0] - box[2])
    dy = max(box[1] - px[1], 0.0, px[1] - box[3])
    return float(np.hypot(dx, dy))


# ----------------------------------------------------------------------------- projection


def test_projection_maps_the_target_to_the_screen_centre() -> None:
    x, y, depth = CAMERA.to_screen((0.0, 0.0, 0.0))  # type: ignore[misc]
    assert (x, y, depth) == pytest.approx((0.0, 0.0, DEPTH))
    # 75° vertical field of view: the top edge of an 860 px screen is tan(37.5°)·depth up.
    top = CAMERA.to_screen((0.0, 0.0, np.tan(np.radians(37.5)) * DEPTH))
    assert top is not None and top[1] == pytest.approx(430.0)


@settings(max_examples=200, derandomize=True)
@given(st.tuples(*[st.floats(-50, 50, allow_nan=False)] * 3))
def test_projection_round_trip(point: tuple[float, float, float]) -> None:
    px = CAMERA.to_screen(point)
    if point[1] <= -DEPTH + 1e-6:
        assert px is None  # behind (or at) the eye: no screen position
        return
    assert px is not None
    assert np.allclose(CAMERA.to_world(*px), point, atol=1e-9 * (1 + np.abs(point).max()))


def test_points_behind_the_camera_are_not_laid_out() -> None:
    behind = Label((0.0, -DEPTH - 1.0, 0.0), label_size("P1"))
    layout = layout_labels([behind, Label(at(0, 0), label_size("P2"))], CAMERA, VIEWPORT)
    assert layout.labels[0] is None and layout.boxes[0] is None
    assert layout.labels[1] is not None


# ----------------------------------------------------------------------------- layout


def test_a_lone_label_takes_its_preferred_side_next_to_its_anchor() -> None:
    # (Straight above or below, (0, ±1), a label's 3 px clearance is less than its own
    # anchor's 5 px keep-out square, so it goes to the next side; the app asks for the
    # diagonals only.)
    for first in [d for d in RING if d[0] != 0]:
        size = label_size("ω (fit)", 1.1)
        layout = layout_labels([Label(at(-100, 50), size, first)], CAMERA, VIEWPORT)
        box = layout.boxes[0]
        assert box is not None
        cx, cy = 0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])
        assert np.sign(round(cx + 100, 6)) == first[0] and np.sign(round(cy - 50, 6)) == first[1]
        assert gap(at(-100, 50), box) <= NEXT_TO + 1e-9  # beside the anchor
        # The world position is the box's centre, at the anchor's depth.
        assert layout.labels[0] is not None
        assert screen_box(layout.labels[0], size) == pytest.approx(box)
        assert CAMERA.to_screen(layout.labels[0])[2] == pytest.approx(DEPTH)  # type: ignore[index]


def test_crowded_labels_do_not_overlap_and_stay_near_their_anchors() -> None:
    """Twelve labels whose anchors lie within 8 px of one another, beside two fixed labels.

    (The ring offers 32 spots per label: with many more labels on one spot than fit, the
    layout only minimises the covered area.)"""
    rng = np.random.default_rng(3)
    labels = [Label(at(-200 + rng.uniform(-4, 4), rng.uniform(-4, 4)),
                    label_size(f"P{k + 1}", 1.1), RING[k % len(RING)]) for k in range(12)]
    fixed = [FixedLabel(at(-200, 110), label_size("✖ P1–P2 disagree")),
             FixedLabel(at(-300, -80), label_size("ISA"), "bottom-right")]
    layout = layout_labels(labels, CAMERA, VIEWPORT, fixed=fixed)
    boxes = [b for b in layout.boxes if b is not None]
    assert len(boxes) == len(labels)
    for i, a in enumerate(boxes):
        assert VIEWPORT.contains(a)
        for b in boxes[:i]:
            assert not overlaps(a, b), (a, b)
    fixed_boxes = [screen_box(fixed[0].position, fixed[0].size)]
    px = CAMERA.to_screen(fixed[1].position)
    assert px is not None
    w, h = fixed[1].size
    fixed_boxes.append((px[0] - w, px[1], px[0], px[1] + h))  # bottom-right at its position
    for a in boxes:
        for b in fixed_boxes:
            assert not overlaps(a, b), (a, b)
    for label, box in zip(labels, boxes):
        assert gap(label.anchor, box) <= FARTHEST + 1e-9  # at most the ring's last step out


def test_labels_at_the_screen_edges_stay_on_screen() -> None:
    half_w, half_h = VIEWPORT.width / 2, VIEWPORT.height / 2
    edge = VIEWPORT.margin + 1
    anchors = [(-half_w + edge, 0.0), (VIEWPORT.right_limit - edge, 0.0), (0.0, half_h - edge),
               (0.0, -half_h + edge), (-half_w + edge, half_h - edge),
               (VIEWPORT.right_limit - edge, -half_h + edge)]
    for x, y in anchors:
        for first in RING:
            label = Label(at(x, y), label_size("minimum speed", 0.9), first)
            box = layout_labels([label], CAMERA, VIEWPORT).boxes[0]
            assert box is not None and VIEWPORT.contains(box), (x, y, first, box)
            assert gap(label.anchor, box) <= FARTHEST + 1e-9


def test_earlier_labels_get_the_better_spots_and_the_layout_is_repeatable() -> None:
    a = Label(at(0, 0), label_size("P1"), (1, 1))
    b = Label(at(17, 27), label_size("P2"), (-1, -1))  # P2's preferred spot is P1's
    first = layout_labels([a, b], CAMERA, VIEWPORT)
    assert first == layout_labels([a, b], CAMERA, VIEWPORT)  # pure: same input, same output
    alone = layout_labels([a], CAMERA, VIEWPORT)
    assert first.boxes[0] == alone.boxes[0]  # P1 keeps its preferred spot
    assert first.boxes[1] is not None and first.boxes[0] is not None
    assert not overlaps(first.boxes[0], first.boxes[1])  # P2 went elsewhere
    assert first.boxes[1] != layout_labels([b], CAMERA, VIEWPORT).boxes[1 - 1]


def test_the_headline_goes_under_the_drawing_else_above_it() -> None:
    size = label_size("✖ not a rigid motion — best rigid fit shown", 1.1)
    drawing = tuple(at(x, y) for x in (-150, -50) for y in (-100, 100))
    headline = Headline(size, drawing, drawing, at(-100, 0))
    layout = layout_labels([], CAMERA, VIEWPORT, headline=headline)
    assert layout.headline is not None
    x0, y0, x1, y1 = screen_box(layout.headline, size)
    assert y1 <= -100 - 14 + 1e-6  # under the drawing, 14 px clear of it
    assert 0.5 * (x0 + x1) == pytest.approx(-100)  # centred on the drawing
    # A drawing that reaches the bottom of the screen: the headline goes above it.
    low = tuple(at(x, y) for x in (-150, -50) for y in (-420, 100))
    layout = layout_labels([], CAMERA, VIEWPORT, headline=Headline(size, low, low, at(-100, 0)))
    assert layout.headline is not None
    box = screen_box(layout.headline, size)
    assert box[1] >= 100 + 14 - 1e-6 and VIEWPORT.contains(box)


def test_the_headline_is_an_obstacle_for_the_labels() -> None:
    size = label_size("⚠ points collinear: ω not determined", 1.1)
    drawing = tuple(at(x, y) for x in (-150, -50) for y in (-20, 100))
    headline = Headline(size, drawing, drawing, at(-100, 0))
    near = Label(at(-100, -40), label_size("C"), (-1, -1))  # right where the headline goes
    layout = layout_labels([near], CAMERA, VIEWPORT, headline=headline)
    assert layout.headline is not None and layout.boxes[0] is not None
    assert not overlaps(screen_box(layout.headline, size), layout.boxes[0])


# ----------------------------------------------------------------------------- the app's scenes


def test_every_preset_lays_its_labels_out_apart_and_on_screen() -> None:
    """In each preset's opening scene (Explore: everything shown), every shown label is laid
    out (centred where the layout put it), on screen and covers no other label; every
    drawn data arrow has its name (ṗ1, p̈1, n1) and every mark its label."""
    from tests.test_session import PRESETS, make_session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        for pid in PRESETS:
            with make_session(server, pid) as s:
                if s.solving:  # an exercise opens in Solve mode: its full scene is Explore's
                    s.to_explore()
                    assert s.wait_idle()
                v = s.view
                assert v.projection is not None
                placed = []
                for h in v.labels:
                    if not h.visible or not h.text:
                        continue
                    assert h.anchor == "center-center", (pid, h.text)
                    px = v.projection.to_screen(h.position)
                    assert px is not None, (pid, h.text)
                    w, hh = v._size(h)
                    placed.append((h.text, (px[0] - w / 2, px[1] - hh / 2,
                                            px[0] + w / 2, px[1] + hh / 2)))
                texts = [t for t, _ in placed]
                assert len(placed) >= 5, pid
                for i, (text, box) in enumerate(placed):
                    assert v.viewport.contains(box), (pid, text, box)
                    for other, obox in placed[:i]:
                        assert not overlaps(box, obox), (pid, text, other)
                assert s.state is not None and v.scales is not None
                kind, symbol = ("moments", "n") if s.state.wrench else ("velocities", "ṗ")
                vecs = s.state.array(kind)
                assert vecs is not None
                drawn = {v.vector_labels[i].text for i in range(s.state.n)
                         if np.linalg.norm(v.scales.vector * vecs[i]) >= 1e-4 * v.scales.size}
                names = {t for t in texts if re.fullmatch(re.escape(symbol) + r"(\d+|\(.*\))", t)}
                assert drawn == names, (pid, texts)  # not "least moment": no arrow name
                preset = PRESETS[pid]
                for mark, _ in preset.marks:
                    assert mark in texts, (pid, mark, texts)
                accs = s.state.array("accelerations")
                drawn = set() if accs is None or not s.show_accelerations else {
                    v.acc_labels[i].text for i in range(s.state.n)
                    if np.linalg.norm(v.scales.acceleration * accs[i]) >= 1e-4 * v.scales.size}
                assert drawn == {t for t in texts if t.startswith("p̈")}, (pid, texts)
    finally:
        server.stop()


# ----------------------------------------------------------------------------- live camera


def test_a_reported_camera_projects_as_its_look_at_twin() -> None:
    """viser reports a camera as position + wxyz (OpenCV axes: z forward, y down): the
    projection built from it is the one built by looking at the same target."""
    eye, target = np.array([3.0, -4.0, 2.0]), np.array([0.2, 0.1, -0.3])
    twin = Projection.look_at(eye, target, VIEWPORT, near=1e-6)
    rotation = np.column_stack([twin.right, -twin.up, twin.forward])  # camera → world
    w = np.sqrt(max(0.0, 1 + np.trace(rotation))) / 2
    x = (rotation[2, 1] - rotation[1, 2]) / (4 * w)
    y = (rotation[0, 2] - rotation[2, 0]) / (4 * w)
    z = (rotation[1, 0] - rotation[0, 1]) / (4 * w)
    reported = Projection.from_camera(eye, (w, x, y, z), np.radians(75.0), VIEWPORT, 1e-6)
    for point in [(0.0, 0.0, 0.0), (1.0, 2.0, -1.0), (-2.0, 0.5, 0.7)]:
        assert reported.to_screen(point) == pytest.approx(twin.to_screen(point))
    with pytest.raises(ValueError, match="not a rotation"):
        Projection.from_camera(eye, (0.0, 0.0, 0.0, 0.0), 1.0, VIEWPORT, 1e-6)


def test_a_label_whose_anchor_is_off_screen_is_not_placed_unless_another_spot_is_on() -> None:
    half_w = VIEWPORT.width / 2
    off = at(-half_w - 50, 0)  # left of the screen
    under_panel = at(VIEWPORT.right_limit + 40, 0)  # under the control panel
    on = at(-100, 0)
    layout = layout_labels([Label(off, label_size("P1")), Label(under_panel, label_size("P2")),
                            Label(off, label_size("ISA"), also=(under_panel, on))],
                           CAMERA, VIEWPORT)
    assert layout.labels[0] is None and layout.labels[1] is None
    box = layout.boxes[2]
    assert box is not None and gap(on, box) <= NEXT_TO + 1e-9  # at its first shown spot


def test_a_label_at_the_edge_is_shifted_on_screen_and_keeps_clear_of_others() -> None:
    """Anchors just inside the corners: every ring spot of a long label is partly off
    screen, so the least shifted one is taken; it stays on screen and off its neighbour."""
    half_w, half_h = VIEWPORT.width / 2, VIEWPORT.height / 2
    corner = at(-half_w + 2, half_h - 2)
    labels = [Label(corner, label_size("line of action — best fit (least squares)", 1.2)),
              Label(at(-half_w + 30, half_h - 20), label_size("P1", 1.1))]
    layout = layout_labels(labels, CAMERA, VIEWPORT)
    boxes = [b for b in layout.boxes if b is not None]
    assert len(boxes) == 2
    for b in boxes:
        assert VIEWPORT.contains(b), b
    assert not overlaps(boxes[0], boxes[1])


def test_coincident_anchors_get_separate_spots() -> None:
    """A point on the axis (P₀′ on P1), ω's tip on the axis's arrow: labels of one spot
    take different sides, none covers another's anchor."""
    spot = at(-150, 20)
    labels = [Label(spot, label_size("P1", 1.1), (1, 1)), Label(spot, label_size("P₀′"), (1, 1)),
              Label(spot, label_size("C (centroid)", 0.9), (-1, -1)),
              Label(spot, label_size("ω", 1.1), (1, 1))]
    layout = layout_labels(labels, CAMERA, VIEWPORT)
    boxes = [b for b in layout.boxes if b is not None]
    assert len(boxes) == 4
    for i, a in enumerate(boxes):
        for b in boxes[:i]:
            assert not overlaps(a, b), (a, b)
        assert gap(spot, a) <= FARTHEST + 16 + 1e-9


def reference_place(px: tuple[float, float, float], label: Label, obstacles: list[Box]
                    ) -> Box:
    """The layout's rule written as plain loops (the first free, unshifted spot in ring
    order, else the least cost), to check the vectorised one against."""
    from scenes.labels import RING_STEPS, SHIFT_COST, STEP_PX

    w, h = label.size
    x0, y0, x1, y1 = VIEWPORT.bounds()
    order = [label.first] + [d for d in RING if d != label.first]
    best = None
    for step in range(RING_STEPS):
        for dx, dy in order:
            norm = np.hypot(dx, dy)
            cx = px[0] + dx * (w / 2 + 5) + dx / norm * STEP_PX * step
            cy = px[1] + dy * (h / 2 + 3) + dy / norm * STEP_PX * step
            box = [cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2]
            sx = max(x0 - box[0], 0) - max(box[2] - x1, 0)
            sy = max(y0 - box[1], 0) - max(box[3] - y1, 0)
            box = [box[0] + sx, box[1] + sy, box[2] + sx, box[3] + sy]
            covered = 0.0
            for o in obstacles:
                ow = min(box[2], o[2]) - max(box[0], o[0])
                oh = min(box[3], o[3]) - max(box[1], o[1])
                if ow > 1e-6 and oh > 1e-6:
                    covered += ow * oh
            cost = covered + step + SHIFT_COST * (abs(sx) + abs(sy))
            if cost <= step:
                return tuple(box)  # type: ignore[return-value]
            if best is None or cost < best[0]:
                best = (cost, tuple(box))
    assert best is not None
    return best[1]  # type: ignore[return-value]


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(-600, 200), st.floats(-400, 400), st.integers(0, 7),
                          st.integers(1, 12)), min_size=1, max_size=14),
       st.lists(st.tuples(st.floats(-600, 200), st.floats(-400, 400)), max_size=30))
def test_the_vectorised_layout_follows_the_rule(spec: list[tuple[float, float, int, int]],
                                                squares: list[tuple[float, float]]) -> None:
    """Each label takes the spot the rule, written out plainly, gives it: around its anchor,
    clear of the anchors' squares, of fixed squares (as the drag handles' arrows are) and of
    the labels placed before it."""
    from scenes.labels import MARKER_PX

    labels = [Label(at(x, y), label_size("P" * n), RING[k]) for x, y, k, n in spec]
    fixed = [FixedLabel(at(x, y), (10.0, 10.0)) for x, y in squares]
    layout = layout_labels(labels, CAMERA, VIEWPORT, fixed=fixed)
    obstacles: list[Box] = []
    for label in labels:
        px = CAMERA.to_screen(label.anchor)
        assert px is not None
        obstacles.append((px[0] - MARKER_PX, px[1] - MARKER_PX, px[0] + MARKER_PX,
                          px[1] + MARKER_PX))
    for x, y in squares:
        obstacles.append((x - 5.0, y - 5.0, x + 5.0, y + 5.0))
    for label, box in zip(labels, layout.boxes):
        px = CAMERA.to_screen(label.anchor)
        assert px is not None and box is not None
        expected = reference_place(px, label, obstacles)
        assert box == pytest.approx(expected, abs=1e-9)
        obstacles.append(box)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.tuples(*[st.floats(-100, 100)] * 4), st.floats(0.0, 12.0),
       st.tuples(st.floats(-100, 100), st.floats(-100, 100), st.floats(1, 80),
                 st.floats(1, 40)))
def test_a_line_obstacle_covers_what_its_band_covers(seg: tuple[float, float, float, float],
                                                     half: float,
                                                     spot: tuple[float, float, float, float]
                                                     ) -> None:
    """The length of a line inside a box widened by the line's half width, clipped exactly,
    is what points along the line say (the fraction of 4001 of them inside, times the
    length); the costing of every spot at once gives each spot that length times the width;
    the one-at-a-time test says the box is hit exactly when the length is not nil."""
    from scenes.labels import TOUCH_PX, _inside_length, _Obstacles

    x0, y0, x1, y1 = seg
    bx, by, w, h = spot
    box = (bx, by, bx + w, by + h)
    length = float(np.hypot(x1 - x0, y1 - y0))
    t = np.linspace(0.0, 1.0, 4001)
    xs, ys = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    inside = ((xs > box[0] - half) & (xs < box[2] + half)
              & (ys > box[1] - half) & (ys < box[3] + half))
    got = _inside_length(box, (x0, y0, x1, y1, half))
    assert got == pytest.approx(inside.mean() * length, abs=2 * length / 4000 + 1e-9)
    obstacles = _Obstacles()
    obstacles.add_line((x0, y0, x1, y1, half))
    boxes = [box, (box[0] + 150, box[1] - 60, box[2] + 150, box[3] - 60)]
    cover = obstacles.covered(np.array([boxes]))[0]
    for b_, c in zip(boxes, cover):
        if length > 0.0:
            inner = _inside_length(b_, (x0, y0, x1, y1, half))
            assert c == pytest.approx(inner * 2 * half if inner > TOUCH_PX else 0.0,
                                      rel=1e-9, abs=1e-9)
            assert obstacles.hits(b_) == (inner > TOUCH_PX)
        else:  # seen end on: a square as wide as the line
            assert obstacles.hits(b_) == (c > 0.0)


def camera_wxyz(projection: Projection) -> tuple[float, float, float, float]:
    """The orientation viser would report for ``projection`` (camera → world, OpenCV axes)."""
    from viser import transforms

    rotation = np.column_stack([projection.right, -projection.up, projection.forward])
    w, x, y, z = transforms.SO3.from_matrix(rotation).wxyz
    return float(w), float(x), float(y), float(z)


def orbited(projection: Projection, target: np.ndarray, angle: float) -> Projection:
    """``projection`` turned by ``angle`` about the vertical through ``target``."""
    c, s = np.cos(angle), np.sin(angle)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    eye = target + turn @ (projection.eye - target)
    return Projection.look_at(eye, target, VIEWPORT, near=projection.near,
                              fov=2 * float(np.arctan(projection.tan_half_fov)))


def test_camera_moves_are_laid_out_at_most_ten_times_a_second_latest_wins() -> None:
    """Sixty camera reports in 0.6 s (a student orbiting): the session lays the labels out a
    few times, never more than once per 0.1 s, and last for the latest camera; afterwards
    every label sits, for that camera, where the layout put it, on screen and apart; the
    same camera again sends nothing."""
    import asyncio
    import time
    from types import SimpleNamespace

    from scenes.session import CAMERA_INTERVAL
    from tests.test_session import make_session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with make_session(server, "example-8.3.1") as s:
            v = s.view
            assert v.projection is not None and v.scales is not None
            opening = v.projection
            width, height = v.viewport.width, v.viewport.height
            target = np.asarray(v.scales.center, float)
            cameras = [orbited(opening, target, 0.01 * k) for k in range(1, 61)]

            async def orbit() -> None:
                for cam in cameras:
                    state = SimpleNamespace(position=cam.eye, wxyz=camera_wxyz(cam),
                                            fov=2 * np.arctan(cam.tan_half_fov),
                                            image_width=width, image_height=height)
                    await s._on_camera(SimpleNamespace(_state=state))
                    await asyncio.sleep(0.01)
                await asyncio.sleep(3 * CAMERA_INTERVAL)

            start = time.monotonic()
            asyncio.run(orbit())
            elapsed = time.monotonic() - start
            assert s.wait_idle()
            assert 2 <= s.camera_layouts <= elapsed / CAMERA_INTERVAL + 1, (
                s.camera_layouts, elapsed)
            last = cameras[-1]
            assert v.projection is not None
            assert np.allclose(v.projection.eye, last.eye) and np.allclose(
                v.projection.forward, last.forward)
            boxes = []
            for h in v.labels:
                if h.visible and h.text:
                    px = last.to_screen(h.position)
                    assert px is not None
                    w, hh = v._size(h)
                    boxes.append((h.text, (px[0] - w / 2, px[1] - hh / 2, px[0] + w / 2,
                                           px[1] + hh / 2)))
            assert len(boxes) >= 8
            for i, (text, box) in enumerate(boxes):
                assert v.viewport.contains(box), (text, box)
                for other, obox in boxes[:i]:
                    assert not overlaps(box, obox), (text, other)
            with s.lock:
                assert v.follow_camera(last.eye, camera_wxyz(last), 2 * np.arctan(
                    last.tan_half_fov), width, height) == 0
    finally:
        server.stop()


def test_a_viewport_reported_after_the_opening_camera_moves_only_the_labels() -> None:
    """The tab's first build used the default viewport (the browser had not reported its size
    yet); when it reports another size, the labels are laid out for it and the camera stays
    where the browser has it (the server does not move the camera again)."""
    from scenes.view import Viewport
    from tests.test_session import make_session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with make_session(server, "exercise-8.13") as s:
            v = s.view
            assert v.projection is not None and v.viewport.width == 1280.0
            eye, wxyz = v.projection.eye, camera_wxyz(v.projection)
            fov = 2 * np.arctan(v.projection.tan_half_fov)
            s.client.camera.image_width, s.client.camera.image_height = 1920, 1080
            assert s.wait_idle()
            with s.lock:  # as the session's worker calls it (a delivery may be rendering)
                assert v.follow_camera(eye, wxyz, fov, 1920, 1080) > 0
            assert v.viewport == Viewport(1920.0, 1080.0, right_limit=v.viewport.right_limit)
            assert np.allclose(v.projection.eye, eye)
    finally:
        server.stop()


def test_a_camera_the_server_replaced_reported_late_keeps_the_new_camera() -> None:
    """The browser reports its camera whenever its canvas is resized, also before it has
    applied a camera the server just sent (seen in headless chromium when viser lowers the
    canvas's pixel ratio). After a preset change, a report of the previous preset's camera
    keeps the layout on the new camera (at the reported size); the new camera reported clears
    that, and from then on any other camera (an orbit) is followed, the old one included."""
    from scenes.view import Viewport
    from tests.test_session import make_session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with make_session(server, "exercise-8.13") as s:
            v = s.view
            old = v.projection
            assert old is not None
            fov = 2 * np.arctan(old.tan_half_fov)
            s.load_preset("example-8.3.1")
            assert s.wait_idle()
            new = v.projection
            assert new is not None and not np.allclose(new.eye, old.eye)
            with s.lock:
                v.follow_camera(old.eye, camera_wxyz(old), fov, 1680, 945)
                assert v.projection is not None
                assert np.array_equal(v.projection.eye, new.eye)
                assert np.array_equal(v.projection.forward, new.forward)
                assert v.viewport == Viewport(1680.0, 945.0, right_limit=v.viewport.right_limit)
                assert v.projection.half_height_px == 0.5 * 945
                # The browser reports the new camera: no change; then it orbits back to the
                # old camera's pose, which is now the student's and is followed.
                assert v.follow_camera(new.eye, camera_wxyz(new), fov, 1680, 945) == 0
                assert v.follow_camera(old.eye, camera_wxyz(old), fov, 1680, 945) > 0
                assert np.allclose(v.projection.eye, old.eye)
                assert np.allclose(v.projection.forward, old.forward)
    finally:
        server.stop()


# ----------------------------------------------------------------------------- drag steps


def test_a_carried_layout_moves_each_label_with_its_anchor() -> None:
    size = label_size("ṗ1", 0.9)
    before = [Label(at(-100, 50), size), Label(at(60, -40), size, (-1, -1))]
    layout = layout_labels(before, CAMERA, VIEWPORT)
    after = [Label(at(-90, 62), size), before[1]]
    carried = carry_layout(layout, before, after, CAMERA, VIEWPORT)
    assert carried is not None
    b0, c0 = layout.boxes[0], carried.boxes[0]
    assert b0 is not None and c0 is not None
    assert c0 == pytest.approx((b0[0] + 10, b0[1] + 12, b0[2] + 10, b0[3] + 12))
    assert carried.boxes[1] == layout.boxes[1] and carried.labels[1] == layout.labels[1]
    # The world position is still the box's centre (same depth: the anchor moved sideways).
    assert carried.labels[0] is not None
    assert screen_box(carried.labels[0], size) == pytest.approx(c0)


def test_a_layout_is_not_carried_for_other_labels_or_an_anchor_leaving_the_screen() -> None:
    size = label_size("ṗ1", 0.9)
    before = [Label(at(-100, 50), size)]
    layout = layout_labels(before, CAMERA, VIEWPORT)
    assert carry_layout(layout, before, [Label(at(-100, 50), label_size("ṗ12", 0.9))],
                        CAMERA, VIEWPORT) is None  # another size: laid out anew
    assert carry_layout(layout, before, before * 2, CAMERA, VIEWPORT) is None
    assert carry_layout(layout, before, [Label(at(-2000, 50), size)], CAMERA,
                        VIEWPORT) is None  # its anchor left the screen
    assert carry_layout(layout, before, [Label(at(-100, 50), size, (-1, 1))], CAMERA,
                        VIEWPORT) is None  # another preferred side


def count_layouts(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """The view's full label layouts from now on: one entry per call (the list is live)."""
    import functools

    import scenes.view as view_module

    calls: list[int] = []
    real = view_module.layout_labels

    @functools.wraps(real)
    def counting(*args: object, **kwargs: object) -> object:
        calls.append(1)
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(view_module, "layout_labels", counting)
    return calls


def test_a_drag_lays_labels_out_a_few_times_a_second_and_the_release_in_full(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Drag steps between full layouts carry the labels (the dragged arrow's name keeps its
    offset from the moving tip); the release is laid out in full, exactly as a fresh layout
    of the final data would be."""
    from tests.test_session import fire_gizmo, make_session

    calls = count_layouts(monkeypatch)
    real = layout_labels
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with make_session(server, "example-8.3.1") as s:
            v = s.view
            tip = v.gizmo_position("velocities", 0, s.state)
            name = v.vector_labels[0]
            fire_gizmo(s, 0, tip, "start")
            calls.clear()
            offsets = []
            for k in range(1, 9):
                fire_gizmo(s, 0, tip + 0.002 * k * np.array([0.0, 0.3, 1.0]))
                assert name.position is not None
                offsets.append(np.subtract(name.position, v._vector_tips[name]))
            assert 1 <= len(calls) < 8  # the steps within 0.25 s of a layout were carried
            carried = [k for k in range(1, 8) if np.allclose(offsets[k], offsets[k - 1])]
            assert carried, offsets  # the name moved with its tip
            fire_gizmo(s, 0, tip + 0.002 * 9 * np.array([0.0, 0.3, 1.0]), "end")
            assert v._layout is not None and v._layout_input is not None
            _, labels, headline, handles, arrows = v._layout_input
            fresh = real(labels, v.projection, v.viewport, headline=headline,
                         lines=v._handle_obstacles(handles) + arrows)
            assert v._layout.boxes == fresh.boxes and v._layout.labels == fresh.labels
    finally:
        server.stop()


def test_a_label_named_at_another_of_its_spots_is_carried_by_that_spot() -> None:
    """The axis label: its first spot off screen, it sits at the next one; a drag step moves
    it with that spot; when the first spot comes back on screen it is laid out anew."""
    size = label_size("ISA (axis)", 1.0)
    before = [Label(at(0, 2000), size, also=(at(-50, 100),), marker=False)]
    layout = layout_labels(before, CAMERA, VIEWPORT)
    assert layout.boxes[0] is not None
    after = [Label(at(0, 2100), size, also=(at(-44, 96),), marker=False)]
    carried = carry_layout(layout, before, after, CAMERA, VIEWPORT)
    assert carried is not None and carried.boxes[0] is not None
    b0 = layout.boxes[0]
    assert carried.boxes[0] == pytest.approx((b0[0] + 6, b0[1] - 4, b0[2] + 6, b0[3] - 4))
    back = [Label(at(0, 100), size, also=(at(-44, 96),), marker=False)]
    assert carry_layout(layout, before, back, CAMERA, VIEWPORT) is None


@contextmanager
def opening_camera(preset_id: str) -> Iterator[tuple[Any, Vec3, Any, float]]:
    """A session on ``preset_id`` and its opening camera (eye, wxyz, fov), as a browser would
    report it back."""
    from tests.test_session import make_session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with make_session(server, preset_id) as s:
            p = s.view.projection
            assert p is not None
            yield s, p.eye, camera_wxyz(p), float(2 * np.arctan(p.tan_half_fov))
    finally:
        server.stop()


def test_a_retina_canvas_is_laid_out_in_css_pixels() -> None:
    """viser reports the canvas in device pixels; labels and the panel are sized in CSS px.
    A canvas of 2940 × 1912 device px (a retina laptop's browser) is laid out as the
    1470 × 956 CSS px it shows; a 1920 × 1080 canvas as itself."""
    from scenes.camera import css_size
    from scenes.view import Viewport

    assert css_size(2940, 1912) == (1470, 956) and css_size(1920, 1080) == (1920, 1080)
    with opening_camera("exercise-8.13") as (s, eye, wxyz, fov):
        v = s.view
        with s.lock:
            assert v.follow_camera(eye, wxyz, fov, 2940, 1912) > 0
            assert v.viewport == Viewport(1470.0, 956.0, right_limit=v.viewport.right_limit)
            assert v.projection is not None and v.projection.half_height_px == 478.0
        s.client.camera.image_width, s.client.camera.image_height = 2940, 1912
        assert v.screen().width == 1470.0 and v.screen().height == 956.0


def test_a_canvas_at_a_lowered_pixel_ratio_is_laid_out_as_the_full_canvas() -> None:
    """viser draws a slow page at 0.875 or 0.75 of the device's pixel ratio, and reports the
    smaller canvas: the labels (sized in CSS px) are laid out on the page's own size, not on
    one 14 % smaller; a window made smaller is itself."""
    from scenes.camera import at_full_ratio
    from scenes.view import Viewport

    assert at_full_ratio(1680, 945, (1920, 1080)) == (1920, 1080)
    assert at_full_ratio(1440, 810, (1920, 1080)) == (1920, 1080)
    assert at_full_ratio(1279, 720, (1462, 823)) == (1462, 823)  # rounded to whole px
    assert at_full_ratio(1280, 720, (1920, 1080)) == (1280, 720)
    assert at_full_ratio(1680, 1000, (1920, 1080)) == (1680, 1000)
    with opening_camera("exercise-8.1") as (s, eye, wxyz, fov):
        v = s.view
        with s.lock:
            v.follow_camera(eye, wxyz, fov, 1920, 1080)
            full = v.viewport
            assert (full.width, full.height) == (1920.0, 1080.0)
            assert v.follow_camera(eye, wxyz, fov, 1680, 945) == 0  # nothing moves
            assert v.projection is not None
            assert v.viewport == full and v.projection.half_height_px == 540.0
            v.follow_camera(eye, wxyz, fov, 1280, 720)
            assert v.viewport == Viewport(1280.0, 720.0, right_limit=v.viewport.right_limit)


def shown_label_boxes(v: Any) -> list[tuple[str, Box]]:
    """(text, screen box) of every label the view shows, centred where the layout put it."""
    assert v.projection is not None
    placed = []
    for h in v.labels:
        if not h.visible or not h.text:
            continue
        px = v.projection.to_screen(h.position)
        assert px is not None, h.text
        w, hh = v._size(h)
        placed.append((h.text, (px[0] - w / 2, px[1] - hh / 2, px[0] + w / 2, px[1] + hh / 2)))
    return placed


def _squares_along(start: Vec3, end: Vec3, side: float, projection: Projection,
                   count: int = 24) -> list[Box]:
    """Screen squares of ``side`` px centred at ``count`` points from ``start`` to ``end``
    (inside a band of half-width ``side``/√2 about the line, whichever way it runs)."""
    out = []
    for t in np.linspace(0.0, 1.0, count):
        px = projection.to_screen(tuple(np.add(start, t * np.subtract(end, start))))
        if px is not None:
            out.append((px[0] - side / 2, px[1] - side / 2, px[0] + side / 2, px[1] + side / 2))
    return out


@pytest.mark.parametrize(("present", "width", "height"), [(False, 1280, 720), (True, 1920, 1080)],
                         ids=["normal-1280x720", "presentation-1920x1080"])
def test_labels_keep_clear_of_the_drag_handles_and_the_arrows(present: bool, width: int,
                                                               height: int) -> None:
    """viser's drag handle is three axis arrows (+x, +y, +z) at the arrow's tip: large on a
    projector, and a label under one cannot be read; a label on an arrow reads as that
    arrow's name, and one on its own arrowhead hides where it points. In every preset's
    opening scene (Explore, handles shown; a laptop's 1280 × 720, a projector's 1920 × 1080 in
    presentation mode), no label covers a handle's arrows (from 0.15 of
    their length: the handle sits on the tip its label names) nor any arrow's shaft or head
    (squares as wide as they are drawn, along them); with the handles hidden, their arrows
    are no obstacle."""
    from scenes.drawing import gizmo_scale
    from scenes.view import HANDLE_OBSTACLE_FROM, HANDLE_OBSTACLE_PX, PRESENT_THICKNESS
    from tests.test_session import PRESETS, make_session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    found = []
    try:
        for pid in PRESETS:
            with make_session(server, pid) as s:
                if s.solving:
                    s.to_explore()
                    assert s.wait_idle()
                if present:
                    s.set_presentation(True)
                    assert s.wait_idle()
                v = s.view
                p = v.projection
                assert p is not None and v.scales is not None
                with s.lock:  # the browser reports its canvas
                    v.follow_camera(p.eye, camera_wxyz(p), float(2 * np.arctan(p.tan_half_fov)),
                                    width, height)
                p = v.projection
                assert p is not None and (v.viewport.width, v.viewport.height) == (width, height)
                assert v.present == present
                handles = v._layout_input[3]
                assert len(handles) == len(v.gizmos) >= 3, pid
                for at_, gizmo in zip(handles, v.gizmos):
                    assert at_ == pytest.approx(tuple(gizmo.position.tolist()), rel=1e-12)
                reach = gizmo_scale(v.scales.size, present)
                side = HANDLE_OBSTACLE_PX * (PRESENT_THICKNESS if present else 1.0) / 2 ** 0.5
                squares = []
                for x, y, z in handles:
                    for e in np.eye(3):
                        squares += _squares_along(
                            tuple(np.add((x, y, z), HANDLE_OBSTACLE_FROM * reach * e)),
                            tuple(np.add((x, y, z), reach * e)), side, p)
                for batch, style in v._arrow_batches:
                    for start, end in batch.segments():
                        length = float(np.linalg.norm(end - start))
                        neck = end - min(style["head_length"] / length, 1.0) * (end - start)
                        for a_, b_, r in ((start, neck, style["shaft_radius"]),
                                          (neck, end, style["head_radius"])):
                            mid = p.to_screen(tuple(0.5 * (a_ + b_)))
                            assert mid is not None
                            squares += _squares_along(tuple(a_), tuple(b_),
                                                      2 ** 0.5 * r * p._px_per_unit(mid[2]),
                                                      p)
                for text, box in shown_label_boxes(v):
                    across = max((min(min(box[2], sq[2]) - max(box[0], sq[0]),
                                      min(box[3], sq[3]) - max(box[1], sq[1]))
                                  for sq in squares if overlaps(box, sq)), default=0.0)
                    if across > 0.0:
                        found.append((pid, text, across))
                s.set_show_handles(False)
                assert s.wait_idle()
                assert v._layout_input[3] == () and v._handle_obstacles(()) == ()
    finally:
        server.stop()
    if not present:
        assert not found, "\n".join(map(str, found))
    else:
        # Labels twice the size: a label whose every spot is taken goes where it covers least
        # (example-8.2.1a's "✖ P1–P2 disagree", on the edge of P1's handle): one in all.
        assert len(found) <= 1, found


def _leader_checks(v: Any) -> int:
    """Every label the layout set apart (farther than LEADER_PX from its anchor) has a leader
    line, a child of its label's node, from 4 px off the anchor to the nearest point of the
    label's box (within LEADER_MOVED_PX: an end that moved less is not sent again); no other
    label has one shown. Returns the number of leaders shown."""
    from scenes.view import LEADER_MOVED_PX, LEADER_PX

    p = v.projection
    nodes, labels, _, _, _ = v._layout_input
    shown = 0
    for node, label, box in zip(nodes, labels, v._layout.boxes):
        leader = v._leader_of.get(node)
        if box is None or not node.shown:
            assert leader is None or not leader.shown, node.text
            continue
        anchor = p.to_screen(label.anchor)
        if anchor is None or not v.viewport.shows(anchor[0], anchor[1]):
            continue  # named at another of its spots
        nx, ny = min(max(anchor[0], box[0]), box[2]), min(max(anchor[1], box[1]), box[3])
        far = float(np.hypot(nx - anchor[0], ny - anchor[1]))
        if far <= LEADER_PX:
            assert leader is None or not leader.shown, node.text
            continue
        assert leader is not None and leader.shown, node.text
        assert leader.name == f"{node.name}/leader"
        start, end = np.add(leader.get("points").reshape(2, 3), node.position)
        s_px, e_px = p.to_screen(start), p.to_screen(end)
        assert s_px is not None and e_px is not None
        off = LEADER_MOVED_PX + 0.05  # (an end may lag by that much, unsent; perspective)
        assert np.hypot(s_px[0] - anchor[0], s_px[1] - anchor[1]) == pytest.approx(4.0, abs=off)
        assert (e_px[0], e_px[1]) == pytest.approx((nx, ny), abs=off), node.text
        shown += 1
    return shown


def drawn_leaders(v: Any) -> set[str]:
    return {leader.name for leader in v._leader_of.values() if leader.shown}


def test_a_label_set_apart_has_a_leader_line_that_moves_with_it(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A label the layout had to set apart from what it names gets a thin line from next to
    its anchor to its box (which point it names stays clear), drawn as a child of the
    label's node; the drag steps that carry labels along with their anchors send no leader
    line (each moves with its label), and the full layout at the release draws each leader
    to its label's new box."""
    from tests.test_session import fire_gizmo, make_session

    calls = count_layouts(monkeypatch)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    sent: list[Any] = []
    ws = server._websock_server
    inner = ws.queue_message

    def recording(message: Any) -> None:
        sent.append(message)
        inner(message)

    ws.queue_message = recording
    try:
        with make_session(server, "example-8.3.1") as s:
            v = s.view
            assert _leader_checks(v) >= 1  # the opening scene sets some labels apart
            tip = v.gizmo_position("velocities", 0, s.state)
            fire_gizmo(s, 0, tip, "start")
            carried_steps = 0
            for k in range(1, 13):
                del sent[:], calls[:]
                fire_gizmo(s, 0, tip + 0.002 * k * np.array([0.0, 0.3, 1.0]))
                names = [str(getattr(m, "name", "")) for m in sent]
                moved = [n for n in names if f"{n}/leader" in drawn_leaders(v)]
                leaders = [n for n in names if n.endswith("/leader")]
                if not calls:  # a carried step: labels moved (some with leaders), no leader
                    carried_steps += bool(moved)
                    assert not leaders, (moved, leaders)
            assert carried_steps >= 3
            fire_gizmo(s, 0, tip + 0.03 * np.array([0.0, 0.3, 1.0]), "end")
            assert calls  # the release is laid out in full
            assert _leader_checks(v) >= 1
    finally:
        server.stop()
