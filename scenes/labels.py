"""Where the scene's labels go on screen, so that they do not cover one another (pure layout).

Scene labels are drawn by the browser at a world position; to keep them apart they are laid
out here in screen pixels, as seen by a :class:`Projection` (the camera a preset opens with,
then the client's live camera: :meth:`Projection.from_camera`), and mapped back to world
positions at their anchors' depth. Each movable label keeps to the thing it names: it takes
the first free spot of a ring around its anchor (its preferred side first, then farther out),
shifted into the viewport where the ring leaves it. A label whose anchor is not on screen
(behind the camera, off the edges or under the control panel) is not placed: the view hides
it. Fixed labels and the anchors themselves are obstacles; the headline goes under the
drawing, else above it.

Screen coordinates here: pixels from the centre of the viewport, x to the right, y up.
Drawing geometry only: nothing here knows what a label says or means.
"""

from __future__ import annotations

import functools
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
LINE_PX = 18.0
"""Height of a label's box at font_screen_scale 1 (px): a line of a 12 px em and padding."""
MARKER_PX = 5.0
"""Half the size of the keep-out square around every anchor (the point a label names)."""
RING = ((1, 1), (1, -1), (-1, 1), (-1, -1), (0, 1), (0, -1), (1, 0), (-1, 0))
"""Directions tried around an anchor (after the label's preferred one)."""
RING_STEPS = 5
STEP_PX = 16.0
"""A label moves out by this much per ring step when every nearer spot is taken."""
OFF_SCREEN_COST = 1e6
SHIFT_COST = 20.0
"""Cost of a px a spot is shifted to keep the label on screen (covered px² count 1 each)."""
TOUCH_PX = 1e-6
"""Boxes that meet within this much do not overlap: a label on the first ring touches its
anchor's keep-out square by construction, and rounding must not decide whether it may sit
there."""


EM_PX = 12.0
"""viser draws a screen-sized label with a 12 px em at font_screen_scale 1."""
PAD_PX = 6.0
"""Room around the text: viser's padding is a fifth of a line (≈ 3 px), plus a margin."""
_NARROW = frozenset("iljtfrI.,:;'′|!()[] ")
_WIDE = frozenset("mwMWω")


def _char_em(c: str) -> float:
    """A character's advance in em, rounded up over the sans-serif fonts viser asks for
    (Segoe UI, Roboto, Helvetica/Arial and their Linux stand-ins, DejaVu Sans)."""
    if 0x300 <= ord(c) < 0x370:
        return 0.0  # a combining mark (ṗ written p + U+0307)
    if c in _NARROW:
        return 0.34
    if c in _WIDE:
        return 0.9
    if c.isdigit():
        return 0.64
    if "₀" <= c <= "₉":
        return 0.42
    if c.isupper():
        return 0.74
    if c.isalpha():
        return 0.62
    return 1.0  # symbols (✖ ⚠ ✔ —, ·) and anything else: wide


@functools.lru_cache(maxsize=4096)
def label_size(text: str, scale: float = 1.0) -> tuple[float, float]:
    """Estimated (width, height) in pixels of a one-line label of ``text`` (the browser
    test measures the real text and checks the estimate leaves no overlap)."""
    width = sum(_char_em(c) for c in text) * EM_PX
    return (width + PAD_PX) * scale, LINE_PX * scale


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

    def shows(self, x: float, y: float) -> bool:
        """The screen point (x, y) is in the part of the viewport left of the panel."""
        return (-0.5 * self.width <= x <= self.right_limit
                and -0.5 * self.height <= y <= 0.5 * self.height)

    def bounds(self) -> Box:
        """Where a label's box may lie (inside the margins, left of the panel)."""
        half_w, half_h, m = 0.5 * self.width, 0.5 * self.height, self.margin
        return -half_w + m, -half_h + m, self.right_limit - m, half_h - m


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

    @classmethod
    def from_camera(cls, position: Sequence[float] | np.ndarray,
                    wxyz: Sequence[float] | np.ndarray, fov: float, viewport: Viewport,
                    near: float) -> Projection:
        """The camera a viser client reports: ``position``, orientation ``wxyz`` (camera to
        world, OpenCV axes: +z looks forward, +x is right, +y is down) and vertical ``fov``
        (radians), for a viewport of ``viewport.height`` px."""
        w, x, y, z = (float(v) for v in wxyz)
        norm = math.sqrt(w * w + x * x + y * y + z * z)
        if not norm > 0 or not math.isfinite(norm):
            raise ValueError(f"not a rotation: wxyz = {tuple(wxyz)}")
        w, x, y, z = w / norm, x / norm, y / norm, z / norm
        # Columns of the rotation matrix: the camera's x, y and z axes in the world.
        cam_x = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
        cam_y = np.array([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)])
        cam_z = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        return cls(np.asarray(position, float), cam_z, cam_x, -cam_y, 0.5 * viewport.height,
                   float(np.tan(0.5 * fov)), near)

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
    also: tuple[Vec3, ...] = ()
    """Other points of the same thing (a line's other spots), tried in order when
    ``anchor`` is not on screen."""
    marker: bool = True
    """The anchor is a drawn point that other labels must not cover (False: a spot on a
    line, such as the middle of a dashed pair line)."""


@dataclass(frozen=True)
class FixedLabel:
    """A label that stays where it is (an obstacle for the others)."""

    position: Vec3
    size: tuple[float, float]
    align: Literal["center", "bottom-left", "bottom-right"] = "center"
    """Which point of the label sits at ``position``."""


@dataclass(frozen=True)
class FixedSegment:
    """A drawn line that labels keep clear of (an arrow's shaft or head, a drag handle's
    arrow): from ``start`` to ``end``, as wide as ``radius`` (world units, so its screen width
    follows its depth) and ``half_px`` (screen px) on each side."""

    start: Vec3
    end: Vec3
    radius: float = 0.0
    half_px: float = 0.0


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
    """World position of each :class:`Label`'s centre, in input order (None: none of its
    anchors is on screen; hide the label)."""
    headline: Vec3 | None = None
    """World position of the headline's centre (None: none asked for, or nothing to place)."""
    boxes: tuple[Box | None, ...] = field(default=())
    """Each label's screen box (for tests and for deciding whether anything moved)."""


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




_DIRS = np.array(RING, float)
_UNIT = _DIRS / np.hypot(_DIRS[:, 0], _DIRS[:, 1])[:, None]
_ORDERS = {first: [RING.index(first)] + [k for k in range(len(RING)) if RING[k] != first]
           for first in RING}
_STEPS = np.arange(RING_STEPS, dtype=float)
_UNIT_F = [(float(u[0]), float(u[1])) for u in _UNIT]
FAST_STEPS = 3
"""Ring steps tried one spot at a time before every spot is costed at once."""
_FAST_REACH = STEP_PX * (FAST_STEPS - 1) + 1.0
"""How much farther than the first ring those spots reach (px; one more for rounding)."""


Segment = tuple[float, float, float, float, float]
"""A line on screen that labels keep clear of: (x0, y0, x1, y1, half its width), px."""


def _clip(t0: float, t1: float, start: float, d: float, low: float, high: float
          ) -> tuple[float, float]:
    """The part [t0, t1] of the line ``start + t·d`` (one coordinate) between ``low`` and
    ``high``, as t (empty, t1 <= t0, when the line runs outside them; on a side is clear)."""
    if d == 0.0:
        return (t0, t1) if low < start < high else (1.0, 0.0)
    a, b = (low - start) / d, (high - start) / d
    if a > b:
        a, b = b, a
    return (a if a > t0 else t0), (b if b < t1 else t1)


def _inside_length(box: Box, seg: Segment) -> float:
    """Length (px) of the segment ``seg`` inside ``box`` widened by the segment's half width
    on every side (Liang–Barsky clipping): 0 when the line passes clear of the box."""
    x0, y0, x1, y1, hw = seg
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = _clip(0.0, 1.0, x0, dx, box[0] - hw, box[2] + hw)  # its left and right sides
    if t1 <= t0:
        return 0.0
    t0, t1 = _clip(t0, t1, y0, dy, box[1] - hw, box[3] + hw)  # ... its bottom and top
    return (t1 - t0) * math.hypot(dx, dy) if t1 > t0 else 0.0


class _Obstacles:
    """The boxes and lines placed so far: lists for the one-at-a-time test, and the same as
    arrays, made when asked for, for costing every spot at once."""

    def __init__(self) -> None:
        self.rows: list[Box] = []
        self.lines: list[Segment] = []
        self.line_bounds: list[Box] = []
        """Each line's bounding box, widened by its half width (a quick rejection)."""
        self._array: np.ndarray | None = None
        self._lines: np.ndarray | None = None

    def add(self, box: Box) -> None:
        self.rows.append(box)
        self._array = None

    def add_line(self, seg: Segment) -> None:
        x0, y0, x1, y1, hw = seg
        if x0 == x1 and y0 == y1:  # seen end on: a square
            self.add((x0 - hw, y0 - hw, x0 + hw, y0 + hw))
            return
        self.lines.append(seg)
        self.line_bounds.append((min(x0, x1) - hw, min(y0, y1) - hw, max(x0, x1) + hw,
                                 max(y0, y1) + hw))
        self._lines = None

    def near(self, region: Box) -> _Obstacles:
        """The obstacles that reach into ``region``: all that a box inside it can hit (a
        label tries its nearest spots against these few, not against every obstacle)."""
        x0, y0, x1, y1 = region
        sub = _Obstacles()
        sub.rows = [r for r in self.rows if r[2] > x0 and r[0] < x1 and r[3] > y0 and r[1] < y1]
        for seg, b in zip(self.lines, self.line_bounds):
            if b[2] >= x0 and b[0] <= x1 and b[3] >= y0 and b[1] <= y1:
                sub.lines.append(seg)
                sub.line_bounds.append(b)
        return sub

    def hits(self, box: Box) -> bool:
        """Whether ``box`` overlaps any obstacle (by more than TOUCH_PX each way; a line by
        more than TOUCH_PX of its length)."""
        x0, y0, x1, y1 = box
        for ox0, oy0, ox1, oy1 in self.rows:
            if ((x1 if x1 < ox1 else ox1) - (x0 if x0 > ox0 else ox0) > TOUCH_PX
                    and (y1 if y1 < oy1 else oy1) - (y0 if y0 > oy0 else oy0) > TOUCH_PX):
                return True
        for seg, (ox0, oy0, ox1, oy1) in zip(self.lines, self.line_bounds):
            if ((x1 if x1 < ox1 else ox1) >= (x0 if x0 > ox0 else ox0)  # bounds meet
                    and (y1 if y1 < oy1 else oy1) >= (y0 if y0 > oy0 else oy0)
                    and _inside_length(box, seg) > TOUCH_PX):
                return True
        return False

    def covered(self, cand: np.ndarray) -> np.ndarray:
        """Area of each candidate box (…, 4) covered by the obstacles (summed; a line's is
        its length inside the box times its width)."""
        total = np.zeros(cand.shape[:-1])
        c = cand[..., None, :]
        if self.rows:
            if self._array is None:
                self._array = np.array(self.rows, float)
            o = self._array
            w = np.minimum(c[..., 2], o[:, 2]) - np.maximum(c[..., 0], o[:, 0])
            h = np.minimum(c[..., 3], o[:, 3]) - np.maximum(c[..., 1], o[:, 1])
            total += np.where((w > TOUCH_PX) & (h > TOUCH_PX), w * h, 0.0).sum(axis=-1)
        if self.lines:
            if self._lines is None:
                self._lines = np.array(self.lines, float)
            x0, y0, x1, y1, hw = self._lines.T
            dx, dy = x1 - x0, y1 - y0
            t0 = np.zeros(cand.shape[:-1] + (len(x0),))
            t1 = np.ones_like(t0)
            for p, q in ((-dx, x0 - (c[..., 0] - hw)), (dx, c[..., 2] + hw - x0),
                         (-dy, y0 - (c[..., 1] - hw)), (dy, c[..., 3] + hw - y0)):
                with np.errstate(divide="ignore", invalid="ignore"):
                    r = q / p
                t0 = np.where(p < 0.0, np.maximum(t0, r), t0)
                t1 = np.where(p > 0.0, np.minimum(t1, r), t1)
                t1 = np.where((p == 0.0) & (q <= 0.0), -1.0, t1)
            inside = np.maximum(t1 - t0, 0.0) * np.hypot(dx, dy)
            total += np.where(inside > TOUCH_PX, inside * 2.0 * hw, 0.0).sum(axis=-1)
        return total


def _candidates(px: Vec3, label: Label) -> np.ndarray:
    """The ring's spots around ``px``, (steps, directions in the label's order, 4) boxes."""
    w, h = label.size
    order = _ORDERS.get(label.first)
    if order is None:
        raise ValueError(f"not a ring direction: {label.first}")
    dirs, unit = _DIRS[order], _UNIT[order]
    cx = px[0] + dirs[:, 0] * (w / 2 + 5) + unit[:, 0] * STEP_PX * _STEPS[:, None]
    cy = px[1] + dirs[:, 1] * (h / 2 + 3) + unit[:, 1] * STEP_PX * _STEPS[:, None]
    return np.stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2], axis=-1)


def _place(px: Vec3, label: Label, obstacles: _Obstacles, viewport: Viewport) -> Box:
    """The spot around ``px`` of least cost: covered area (px²) + ring step + the shift that
    keeps it on screen (px, times SHIFT_COST) + a large cost if it cannot fit at all; the
    first spot, in ring order, that costs no more than its step (free and unshifted) wins."""
    x0, y0, x1, y1 = viewport.bounds()
    w, h = label.size
    # Fast path, the usual case: one of the nearest spots is on screen and free, found in
    # ring order with plain floats (a numpy evaluation of every spot costs several times
    # more than trying a few).
    order = _ORDERS.get(label.first)
    if order is None:
        raise ValueError(f"not a ring direction: {label.first}")
    reach_x, reach_y = w + 5 + _FAST_REACH, h + 3 + _FAST_REACH  # what those spots span
    near = obstacles.near((px[0] - reach_x, px[1] - reach_y, px[0] + reach_x, px[1] + reach_y))
    for step in range(FAST_STEPS):
        for k in order:
            sx, sy = RING[k]
            ux, uy = _UNIT_F[k]
            bx = px[0] + sx * (w / 2 + 5) + ux * STEP_PX * step - w / 2
            by = px[1] + sy * (h / 2 + 3) + uy * STEP_PX * step - h / 2
            if x0 <= bx and bx + w <= x1 and y0 <= by and by + h <= y1:
                box = (bx, by, bx + w, by + h)
                if not near.hits(box):
                    return box
    cand = _candidates(px, label)
    # Shift each spot into the viewport (a label wider than the screen stays off it).
    dx = np.maximum(x0 - cand[..., 0], 0.0) - np.maximum(cand[..., 2] - x1, 0.0)
    dy = np.maximum(y0 - cand[..., 1], 0.0) - np.maximum(cand[..., 3] - y1, 0.0)
    shifted = cand + np.stack([dx, dy, dx, dy], axis=-1)
    low, high = shifted.min(axis=(0, 1)), shifted.max(axis=(0, 1))
    near = obstacles.near((float(low[0]), float(low[1]), float(high[2]), float(high[3])))
    cost = (near.covered(shifted) + _STEPS[:, None]
            + SHIFT_COST * (np.abs(dx) + np.abs(dy))
            + (OFF_SCREEN_COST if w > x1 - x0 or h > y1 - y0 else 0.0))
    flat = cost.ravel()
    free = np.flatnonzero(flat <= np.repeat(_STEPS, len(RING)))
    k = int(free[0]) if len(free) else int(np.argmin(flat))
    b = shifted.reshape(-1, 4)[k]
    return float(b[0]), float(b[1]), float(b[2]), float(b[3])


def _shown_spot(label: Label, projection: Projection, viewport: Viewport) -> int | None:
    """Which of the label's anchors (0: ``anchor``, then ``also``) is the first on screen."""
    for k, point in enumerate((label.anchor, *label.also)):
        px = projection.to_screen(point)
        if px is not None and viewport.shows(px[0], px[1]):
            return k
    return None


def _on_screen(label: Label, projection: Projection, viewport: Viewport) -> Vec3 | None:
    """The first of the label's anchors that is on screen, projected."""
    for point in (label.anchor, *label.also):
        px = projection.to_screen(point)
        if px is not None and viewport.shows(px[0], px[1]):
            return px
    return None


def layout_labels(labels: Sequence[Label], projection: Projection, viewport: Viewport, *,
                  fixed: Sequence[FixedLabel] = (), lines: Sequence[FixedSegment] = (),
                  headline: Headline | None = None) -> Layout:
    """Screen-space layout of ``labels`` around their anchors (pure: same input, same output).

    Obstacles, in this order: a small square at every anchor that is a marker (a label must
    not hide a point it does not name), the ``fixed`` labels, the ``lines`` (arrows: a label
    on one reads as its name), the headline; then each label
    in turn, in input order, takes the first spot of its ring that is on screen and free of
    everything placed before it (or, if there is none, the spot that is least covered and
    least shifted). A label none of whose anchors is on screen gets no position.
    """
    anchors = [_on_screen(label, projection, viewport) for label in labels]
    obstacles = _Obstacles()
    for label, px in zip(labels, anchors):
        if px is not None and label.marker:
            obstacles.add((px[0] - MARKER_PX, px[1] - MARKER_PX,
                           px[0] + MARKER_PX, px[1] + MARKER_PX))
    for still in fixed:
        fpx = projection.to_screen(still.position)
        if fpx is not None:
            obstacles.add(_fixed_box(fpx, still))
    for line in lines:
        a, b = projection.to_screen(line.start), projection.to_screen(line.end)
        if a is not None and b is not None:  # (a line reaching behind the camera is left out)
            hw = line.half_px + line.radius * projection._px_per_unit(0.5 * (a[2] + b[2]))
            obstacles.add_line((a[0], a[1], b[0], b[1], hw))
    headline_at = None
    if headline is not None:
        placed = _place_headline(headline, projection, viewport)
        if placed is not None:
            headline_at, box = placed
            obstacles.add(box)
    positions: list[Vec3 | None] = []
    label_boxes: list[Box | None] = []
    for label, px in zip(labels, anchors):
        if px is None:
            positions.append(None)
            label_boxes.append(None)
            continue
        box = _place(px, label, obstacles, viewport)
        obstacles.add(box)
        label_boxes.append(box)
        positions.append(projection.to_world(0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]),
                                             px[2]))
    return Layout(tuple(positions), headline_at, tuple(label_boxes))


def carry_layout(layout: Layout, before: Sequence[Label], after: Sequence[Label],
                 projection: Projection, viewport: Viewport) -> Layout | None:
    """``layout`` (of the labels ``before``) with each label moved along with what it names:
    its box by its anchor's move on screen, its world position by the anchor's move in the
    world. For the steps of a drag between two full layouts (a label stays next to its
    moving arrow tip; a full layout comes at most a few tenths of a second later). None when
    it cannot be carried: other labels or sizes, or an anchor that left the screen.
    ``layout`` is one made for ``projection`` and ``viewport``: a label whose anchors did not
    move keeps its spot as it is."""
    if len(before) != len(after) or len(layout.boxes) != len(after):
        return None
    positions: list[Vec3 | None] = []
    boxes: list[Box | None] = []
    for old, new, where, box in zip(before, after, layout.labels, layout.boxes):
        if old == new:          # what it names did not move: it stays where it is
            positions.append(where)
            boxes.append(box)
            continue
        if old.size != new.size or old.first != new.first or len(old.also) != len(new.also):
            return None
        if where is None or box is None:
            if _on_screen(new, projection, viewport) is not None:
                return None  # it comes on screen: it needs a spot
            positions.append(None)
            boxes.append(None)
            continue
        k = _shown_spot(old, projection, viewport)
        if k is None or _shown_spot(new, projection, viewport) != k:
            return None  # it is named at another of its spots now: lay it out anew
        old_at, new_at = (old.anchor, *old.also)[k], (new.anchor, *new.also)[k]
        a, b = projection.to_screen(old_at), projection.to_screen(new_at)
        assert a is not None and b is not None
        dx, dy = b[0] - a[0], b[1] - a[1]
        moved = (box[0] + dx, box[1] + dy, box[2] + dx, box[3] + dy)
        if not viewport.contains(moved):
            return None
        boxes.append(moved)
        positions.append((where[0] + (new_at[0] - old_at[0]), where[1] + (new_at[1] - old_at[1]),
                          where[2] + (new_at[2] - old_at[2])))
    return Layout(tuple(positions), layout.headline, tuple(boxes))
