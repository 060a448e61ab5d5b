"""The screen-space label layout (scenes.labels): a pure function of anchors, sizes, a camera
and a viewport. Plus the layout the app really produces for every preset.
"""

from __future__ import annotations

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
    Viewport,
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
    """In each preset's opening scene, every label the layout places (the movable ones and
    the headline) is on screen and covers no other label."""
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
                placed, others = [], []
                movable = [v.world_label, *v.point_labels, v.centroid_label, v.omega_label,
                           v.omega_dot_label, v.axis_point_label, v.axis_velocity_label,
                           v.min_label, v.fixed_label, v.verdict]
                fixed = [v.axis_label, *v.pair_labels.values()]
                for group, handles in ((placed, movable), (others, fixed)):
                    for h in handles:
                        if not h.visible:
                            continue
                        px = v.projection.to_screen(h.position)
                        assert px is not None, (pid, h.text)
                        w, hh = v._size(h)
                        x0 = {"center-center": px[0] - w / 2, "bottom-left": px[0],
                              "bottom-right": px[0] - w}[h.anchor]
                        y0 = px[1] - hh / 2 if h.anchor == "center-center" else px[1]
                        group.append((h.text, (x0, y0, x0 + w, y0 + hh)))
                assert len(placed) >= 5, pid
                for i, (text, box) in enumerate(placed):
                    assert VIEWPORT.contains(box), (pid, text, box)
                    for other, obox in placed[:i] + others:
                        assert not overlaps(box, obox), (pid, text, other)
    finally:
        server.stop()

