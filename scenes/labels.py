"""Where the scene's labels go on screen, so that they do not cover one another (pure layout).

Scene labels are drawn by the browser at a world position; to keep them apart they are laid
out here in screen pixels, as seen by a :class:`Projection` (the camera pose a preset opens
with), and mapped back to world positions at their anchors' depth. Each movable label keeps to
the thing it names: it takes the first free spot of a ring around its anchor (its preferred
side first, then farther out). Fixed labels and the anchors themselves are obstacles; the
headline goes under the drawing, else above it.

Screen coordinates here: pixels from the centre of the viewport, x to the right, y up.
Drawing geometry only: nothing here knows what a label says or means.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Vec3 = tuple[float, float, float]
Box = tuple[float, float, float, float]
"""x0, y0, x1, y1 in screen pixels (x0 < x1, y0 < y1)."""

FOV = float(np.radians(75.0))
"""viser's default vertical field of view."""
CHAR_PX = 7.0
LINE_PX = 18.0
"""Approximate size of a label's character and line at font_screen_scale 1 (px)."""
MARKER_PX = 5.0
"""Half the size of the keep-out square around every anchor (the point a label names)."""
RING = ((1, 1), (1, -1), (-1, 1), (-1, -1), (0, 1), (0, -1), (1, 0), (-1, 0))
"""Directions tried around an anchor (after the label's preferred one)."""
RING_STEPS = 4
STEP_PX = 16.0
"""A label moves out by this much per ring step when every nearer spot is taken."""
OFF_SCREEN_COST = 1e6
TOUCH_PX = 1e-6
"""Boxes that meet within this much do not overlap: a label on the first ring touches its
anchor's keep-out square by construction, and rounding must not decide whether it may sit
there."""


def label_size(text: str, scale: float = 1.0) -> tuple[float, float]:
    """Estimated (width, height) in pixels of a one-line label of ``text``."""
    return (len(text) * CHAR_PX + 10.0) * scale, LINE_PX * scale


@dataclass(frozen=True)
class Viewport:
    """The screen the labels are laid out for (a classroom laptop, the panel on the right)."""

    width: float = 1280.0
    height: float = 860.0
    right_limit: float = 240.0
    """Left edge of the floating control panel, from the screen centre (px): labels stay left."""
    margin: float = 8.0

    def contains(self, box: Box) -> bool:
        half_w, half_h, m = 0.5 * self.width, 0.5 * self.height, self.margin
        return (box[0] >= -half_w + m and box[2] <= self.right_limit - m
                and box[1] >= -half_h + m and box[3] <= half_h - m)


@dataclass(frozen=True)
class Projection:
    """A pinhole camera: world point ↔ screen pixel (from the centre, y up) and depth."""

    eye: np.ndarray
    forward: np.ndarray
    right: np.ndarray
    up: np.ndarray
    half_height_px: float
    """Half the viewport's height (px)."""
    tan_half_fov: float
    """tan(vertical field of view / 2): the screen's half height at unit depth."""
    near: float
    """Points nearer than this depth (or behind the camera) have no screen position."""
    _frame: tuple[Vec3, Vec3, Vec3, Vec3] = field(init=False, repr=False, compare=False)

    @classmethod
    def look_at(cls, eye: np.ndarray, target: np.ndarray, viewport: Viewport,
                near: float, fov: float = FOV) -> Projection:
        """The camera at ``eye`` looking at ``target``, z up (as the app sets viser's camera)."""
        eye = np.asarray(eye, float)
        view = np.asarray(target, float) - eye
        forward = view / np.linalg.norm(view)
        right = np.cross(view, np.array([0.0, 0.0, 1.0]))
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        return cls(eye, forward, right, up, 0.5 * viewport.height, float(np.tan(0.5 * fov)), near)

    def __post_init__(self) -> None:
        # The frame as plain floats: a layout projects a few dozen points per update, and
        # float arithmetic on 3-tuples is several times faster than numpy on 3-vectors.
        frame = tuple((float(v[0]), float(v[1]), float(v[2]))
                      for v in (self.eye, self.forward, self.right, self.up))
        object.__setattr__(self, "_frame", frame)

    def _px_per_unit(self, depth: float) -> float:
        return self.half_height_px / (depth * self.tan_half_fov)

    def to_screen(self, point: Sequence[float] | np.ndarray) -> Vec3 | None:
        """(x, y, depth) of a world point, or None if it is not in front of the camera."""
        (ex, ey, ez), (fx, fy, fz), (rx, ry, rz), (ux, uy, uz) = self._frame
        dx, dy, dz = float(point[0]) - ex, float(point[1]) - ey, float(point[2]) - ez
        depth = dx * fx + dy * fy + dz * fz
        if not math.isfinite(depth) or depth <= self.near:
            return None
        k = self._px_per_unit(depth)
        return (dx * rx + dy * ry + dz * rz) * k, (dx * ux + dy * uy + dz * uz) * k, depth

    def to_world(self, x: float, y: float, depth: float) -> Vec3:
        """The world point at screen pixel (x, y) and ``depth``."""
        (ex, ey, ez), (fx, fy, fz), (rx, ry, rz), (ux, uy, uz) = self._frame
        k = self._px_per_unit(depth)
        a, b = x / k, y / k
        return (ex + depth * fx + a * rx + b * ux, ey + depth * fy + a * ry + b * uy,
                ez + depth * fz + a * rz + b * uz)


@dataclass(frozen=True)
class Label:
    """A label that may move: it names the thing at ``anchor`` and stays next to it."""

    anchor: Vec3
    size: tuple[float, float]
    first: tuple[int, int] = (1, 1)
    """The side tried first, as (dx, dy) signs: (1, 1) is up and to the right."""


@dataclass(frozen=True)
class FixedLabel:
    """A label that stays where it is (an obstacle for the others)."""

    position: Vec3
    size: tuple[float, float]
    align: Literal["center", "bottom-left", "bottom-right"] = "center"
    """Which point of the label sits at ``position``."""


@dataclass(frozen=True)
class Headline:
    """The scene's one-line verdict: under the drawing, else above it, never on it."""

    size: tuple[float, float]
    content: tuple[Vec3, ...]
    """What it must not cover (the body's box, the points, the arrow tips)."""
    centre_of: tuple[Vec3, ...]
    """Points whose mean screen x it is centred on (the body's box)."""
    depth_at: Vec3
    """World point whose depth it is drawn at (the body's centre)."""


@dataclass(frozen=True)
class Layout:
    labels: tuple[Vec3 | None, ...]
    """World position of each :class:`Label`'s centre, in input order (None: its anchor is
    not in front of the camera; leave the label where it was)."""
    headline: Vec3 | None = None
    """World position of the headline's centre (None: none asked for, or nothing to place)."""
    boxes: tuple[Box | None, ...] = field(default=())
    """Each label's screen box (for tests and for deciding whether anything moved)."""


def _overlap(box: Box, others: Sequence[Box]) -> float:
    """Area of ``box`` covered by ``others`` (summed; plain comparisons: this is the inner
    loop of the layout)."""
    x0, y0, x1, y1 = box
    total = 0.0
    for ox0, oy0, ox1, oy1 in others:
        w = (x1 if x1 < ox1 else ox1) - (x0 if x0 > ox0 else ox0)
        if w > TOUCH_PX:
            h = (y1 if y1 < oy1 else oy1) - (y0 if y0 > oy0 else oy0)
            if h > TOUCH_PX:
                total += w * h
    return total


def _centred(x: float, y: float, size: tuple[float, float]) -> Box:
    w, h = size
    return x - w / 2, y - h / 2, x + w / 2, y + h / 2


def _fixed_box(px: Vec3, label: FixedLabel) -> Box:
    w, h = label.size
    if label.align == "center":
        return _centred(px[0], px[1], label.size)
    x0 = px[0] - w if label.align == "bottom-right" else px[0]
    return x0, px[1], x0 + w, px[1] + h


def _place_headline(headline: Headline, projection: Projection, viewport: Viewport
                    ) -> tuple[Vec3, Box] | None:
    projected = [p for p in map(projection.to_screen, headline.content) if p is not None]
    xs = [p[0] for p in map(projection.to_screen, headline.centre_of) if p is not None]
    centre = projection.to_screen(headline.depth_at)
    if not projected or not xs or centre is None:
        return None
    half_h, m = 0.5 * viewport.height, viewport.margin
    w, h = headline.size
    ys = [p[1] for p in projected]
    x = sum(xs) / len(xs)
    x = min(max(x, -0.5 * viewport.width + m + w / 2), viewport.right_limit - m - w / 2)
    y = min(ys) - 14 - h / 2  # under the drawing
    if y - h / 2 < -half_h + m:
        y = max(ys) + 14 + h / 2  # no room: above it
        if y + h / 2 > half_h - m:
            y = -half_h + 12 + h / 2  # no room either: at the bottom of the screen
    return projection.to_world(x, y, centre[2]), _centred(x, y, headline.size)


def _place(px: Vec3, label: Label, obstacles: Sequence[Box], viewport: Viewport) -> Box:
    """The spot around ``px`` of least cost: covered area (px²) + ring step + a large cost
    off screen; the search stops at the first step that has a spot costing no more than
    the step itself (free, or almost)."""
    w, h = label.size
    order = [label.first] + [d for d in RING if d != label.first]
    best: tuple[float, Box] | None = None
    for step in range(RING_STEPS):
        for dx, dy in order:
            norm = math.hypot(dx, dy)
            cx = px[0] + dx * (w / 2 + 5) + dx / norm * STEP_PX * step
            cy = px[1] + dy * (h / 2 + 3) + dy / norm * STEP_PX * step
            box = _centred(cx, cy, label.size)
            cost = (_overlap(box, obstacles) + step
                    + (0.0 if viewport.contains(box) else OFF_SCREEN_COST))
            if best is None or cost < best[0]:
                best = (cost, box)
            if cost <= step:
                break
        if best is not None and best[0] <= step:
            break
    assert best is not None
    return best[1]


def layout_labels(labels: Sequence[Label], projection: Projection, viewport: Viewport, *,
                  fixed: Sequence[FixedLabel] = (), headline: Headline | None = None) -> Layout:
    """Screen-space layout of ``labels`` around their anchors (pure: same input, same output).

    Obstacles, in this order: a small square at every anchor (a label must not hide a point
    it does not name), the ``fixed`` labels, the headline; then each label in turn, in input
    order, takes the first spot of its ring that is on screen and free of everything placed
    before it (or, if there is none, the spot that is least covered).
    """
    anchors = [projection.to_screen(label.anchor) for label in labels]
    boxes: list[Box] = []
    for px in anchors:
        if px is not None:
            boxes.append((px[0] - MARKER_PX, px[1] - MARKER_PX,
                          px[0] + MARKER_PX, px[1] + MARKER_PX))
    for still in fixed:
        px = projection.to_screen(still.position)
        if px is not None:
            boxes.append(_fixed_box(px, still))
    headline_at = None
    if headline is not None:
        placed = _place_headline(headline, projection, viewport)
        if placed is not None:
            headline_at, box = placed
            boxes.append(box)
    positions: list[Vec3 | None] = []
    label_boxes: list[Box | None] = []
    for label, px in zip(labels, anchors):
        if px is None:
            positions.append(None)
            label_boxes.append(None)
            continue
        box = _place(px, label, boxes, viewport)
        boxes.append(box)
        label_boxes.append(box)
        positions.append(projection.to_world(0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]),
                                             px[2]))
    return Layout(tuple(positions), headline_at, tuple(label_boxes))
