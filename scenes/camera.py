"""The camera a preset opens with, computed from its data (pure geometry: no viser, no kinematics).

Two steps: :func:`view_direction` picks where the camera looks from (the points' plane seen
at a good angle, ω and the screw axis seen across rather than end-on, an oblique view of the
frame's axes), and :func:`frame` places the camera along that direction so that everything
that must be seen (:func:`camera_content`: the body's box, the points, the arrow tips, the
part of the axis near the body) fills the part of the screen left of the control panel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from scenes.drawing import Scales
    from scenes.state import State

FOV = math.radians(50.0)
"""The vertical field of view the opening camera is given (viser's default, 75°, makes a
body seen from 1.5 sizes away look badly distorted: a cube's 45° face angle seen as 68°)."""
PANEL_PX = 384.0
PANEL_PX_PRESENT = 640.0
"""Width of the floating control panel (normal, presentation mode), px."""
PRESENT_PANEL_MIN_PX = 420.0
PRESENT_PANEL_FRACTION = 0.38
"""Presentation mode on a narrow screen: the panel is at most this fraction of the width
(but not under :data:`PRESENT_PANEL_MIN_PX`): at 1280 px it took half the screen, and the
scene's labels, at a projector's size, piled up in the other half."""


PRESENT_NARROW_PX = 1400.0
"""Presentation mode narrows the panel only on a screen narrower than this (CSS px, as the
canvas reports it). viser lowers the canvas's pixel ratio when frames are slow (0.875, then
0.75 of the device's), and a 1920 px page then reports 1440–1680 px: it keeps its 640 px."""


def panel_px(width: float, present: bool) -> float:
    """The width of the panel on a screen ``width`` CSS px wide (the session sets it so)."""
    if not present:
        return PANEL_PX
    if width >= PRESENT_NARROW_PX:
        return PANEL_PX_PRESENT
    return min(PANEL_PX_PRESENT, max(PRESENT_PANEL_MIN_PX, PRESENT_PANEL_FRACTION * width))


PANEL_GAP_PX = 24.0
"""The panel floats this far from the screen's right edge (and a little room beside it)."""
UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Screen:
    """The browser's viewport and how much of it the control panel covers on the right."""

    width: float = 1280.0
    height: float = 860.0
    panel: float = PANEL_PX
    margin: float = 40.0
    """Room kept free at every edge of the drawing (px)."""
    fov: float = FOV

    @property
    def right_limit(self) -> float:
        """The left edge of the panel, from the screen's centre (px)."""
        return 0.5 * self.width - self.panel - PANEL_GAP_PX


HIDPI_CANVAS_PX = 2600.0
"""viser reports the canvas's size in device pixels, not in the page's CSS pixels in which the
panel and the labels are sized (a label's em is 12 CSS px). A canvas wider than this is taken
to be a screen of device pixel ratio 2 (a retina laptop's browser is about 2 900 device px
wide); a monitor that many CSS px wide (4K and up at 100 %) is then laid out as if half as
wide, which only leaves the labels and the panel more room."""


def css_size(width: float, height: float) -> tuple[float, float]:
    """The page's size in CSS px estimated from the canvas's ``width`` × ``height`` in device
    px as viser reports them (:data:`HIDPI_CANVAS_PX`)."""
    ratio = 2.0 if width > HIDPI_CANVAS_PX else 1.0
    return width / ratio, height / ratio


DPR_STEPS = (0.875, 0.75)
"""viser lowers the canvas's pixel ratio to the device's × 0.875, then × 0.75, when frames are
slow (``AdaptiveDprMonitor`` in its ``App.tsx``), and raises it back when they are fast: the
same page then reports a canvas of that fraction of its size."""


def at_full_ratio(width: float, height: float, widest: tuple[float, float]
                  ) -> tuple[float, float]:
    """The canvas ``width`` × ``height`` (device px) as it is at the device's pixel ratio:
    ``widest``, the largest canvas the page has reported, when this one is that canvas at one
    of viser's lowered ratios (:data:`DPR_STEPS`, to a pixel of rounding in each direction),
    else itself (a window made smaller). Labels are sized in CSS px: laid out on a canvas
    reported at 0.875 of its size they were taken to be 14 % larger than drawn, and pushed
    away from what they name (found by a reviewer in presentation mode)."""
    full_w, full_h = widest
    for step in DPR_STEPS:
        if abs(width - step * full_w) <= 2.0 and abs(height - step * full_h) <= 2.0:
            return full_w, full_h
    return width, height


def candidate_views() -> np.ndarray:
    """Unit directions (target → eye) looked at: elevations 15°–60°, every 15° of azimuth."""
    views = []
    for elevation in (15.0, 25.0, 35.0, 45.0, 60.0):
        for azimuth in range(0, 360, 15):
            el, az = math.radians(elevation), math.radians(azimuth)
            views.append((math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                          math.sin(el)))
    return np.array(views)


DEFAULT_VIEW = np.array([1.25, -1.9, 1.0]) / np.linalg.norm([1.25, -1.9, 1.0])
PLANE_FACING = math.cos(math.radians(30.0))
"""The points' plane is seen well enough within 30° of its normal (nearer gains nothing)."""
ACROSS = math.sin(math.radians(60.0))
"""ω is seen well enough at 60° or more from the line of sight."""


def plane_normal(points: np.ndarray) -> np.ndarray | None:
    """The unit normal of the points' best plane, or None (fewer than 3, or collinear)."""
    pts = np.asarray(points, float)
    if len(pts) < 3:
        return None
    centered = pts - pts.mean(axis=0)
    _, sing, vt = np.linalg.svd(centered)
    if sing[1] <= 1e-9 * max(float(sing[0]), 1e-300):
        return None
    return np.asarray(vt[2])


def angle_distortion(points: np.ndarray, views: np.ndarray) -> np.ndarray:
    """For each view direction, the mean error (degrees) of the angles at the points between
    the edges to the other points, as seen along that direction (parallel projection)."""
    n = min(len(points), 6)
    errors = []
    for i in range(n):
        for j in range(n):
            for k in range(j + 1, n):
                if i in (j, k):
                    continue
                e1, e2 = points[j] - points[i], points[k] - points[i]
                n1, n2 = float(np.linalg.norm(e1)), float(np.linalg.norm(e2))
                if n1 == 0 or n2 == 0:
                    continue
                true = math.acos(max(-1.0, min(1.0, float(e1 @ e2) / (n1 * n2))))
                s1 = e1 - np.outer(views @ e1, np.ones(3)) * views
                s2 = e2 - np.outer(views @ e2, np.ones(3)) * views
                norms = np.linalg.norm(s1, axis=1) * np.linalg.norm(s2, axis=1)
                cos = np.sum(s1 * s2, axis=1) / np.maximum(norms, 1e-300)
                seen = np.arccos(np.clip(cos, -1.0, 1.0))
                errors.append(np.abs(seen - true))
    if not errors:
        return np.zeros(len(views))
    return np.degrees(np.mean(errors, axis=0))


def view_direction(points: np.ndarray, omega: np.ndarray | None,
                   omega_dot: np.ndarray | None = None,
                   named: np.ndarray | None = None) -> np.ndarray:
    """The direction (from the target to the eye, z up) the preset is seen from.

    Scores every candidate: the points' plane facing the camera (within 30° of its normal is
    best) and the angles between the points seen near their true size, ω (hence the screw
    axis) and ω̇ across the line of sight, no two of the points and the ``named`` body
    points (P4, a midpoint) seen on top of each other (:func:`seen_apart`), oblique to the
    frame's axes (boxes look solid), a view from above, the usual front-right view as the
    tie-breaker.
    """
    views = candidate_views()
    score = 0.25 * (views @ DEFAULT_VIEW)
    azimuth = np.arctan2(views[:, 1], views[:, 0])
    score += 0.3 * np.abs(np.sin(2 * azimuth))
    normal = plane_normal(points)
    if normal is not None:
        score += 1.6 * np.minimum(np.abs(views @ normal), PLANE_FACING)
        score -= 1.0 * angle_distortion(np.asarray(points, float), views) / 30.0
    for vec, weight in ((omega, 1.2), (omega_dot, 0.5)):
        if vec is None:
            continue
        w = np.asarray(vec, float)
        size = float(np.linalg.norm(w))
        if size > 0 and math.isfinite(size):
            across = np.linalg.norm(np.cross(views, w / size), axis=1)
            score += weight * np.minimum(across, ACROSS)
    if named is not None and len(named):
        everything = np.concatenate([np.asarray(points, float).reshape(-1, 3),
                                     np.asarray(named, float).reshape(-1, 3)])
        score -= 1.0 * (1.0 - np.minimum(seen_apart(everything, views), APART) / APART)
    return np.asarray(views[int(np.argmax(score))])


APART = 0.25
"""Two named points are seen well apart when their distance across the line of sight is at
least this fraction of the points' spread (Exercise 8.1 in Solve mode opened with P4 seen on
P3, the tetrahedron flat)."""


def seen_apart(points: np.ndarray, views: np.ndarray) -> np.ndarray:
    """For each view direction, the smallest distance between two of ``points`` across the
    line of sight (parallel projection), as a fraction of the points' largest distance."""
    pts = np.asarray(points, float)
    i, j = np.triu_indices(len(pts), 1)
    d = pts[j] - pts[i]                                           # (pairs, 3)
    spread = float(np.sqrt(np.max(np.sum(d * d, axis=1)))) if len(d) else 0.0
    if spread == 0.0:
        return np.ones(len(views))
    along = views @ d.T                                           # (views, pairs)
    across = np.sqrt(np.maximum(np.sum(d * d, axis=1)[None, :] - along ** 2, 0.0))
    return np.asarray(across.min(axis=1) / spread)


def basis(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(right, up, forward) of a camera looking along −``direction``, z up."""
    forward = -np.asarray(direction, float)
    forward = forward / np.linalg.norm(forward)
    right = np.cross(forward, UP)
    right /= np.linalg.norm(right)
    return right, np.cross(right, forward), forward


MIN_DISTANCE = 1.5
"""The opening camera is at least this many body sizes from the centre of what it shows
(nearer, the 75° perspective distorts the body: its near corner looks twice as large)."""


def frame(content: np.ndarray, direction: np.ndarray, screen: Screen | None = None, *,
          min_distance: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(eye, look_at) of the nearest camera looking along −``direction`` that shows every
    point of ``content`` inside the free part of the screen (left of the panel, ``margin``
    from every edge), and is at least ``min_distance`` from their centre (in depth) and in
    front of every point; the content is centred in the free part along each axis as far as
    the bounds allow.

    The frustum's four sides are planes through the eye: a point is inside when it is on the
    inner side of each, which is linear in the eye's position. Writing the eye as
    x·right + y·up + z·forward, each pair of opposite sides bounds x (or y) by a band that
    narrows as z grows; the largest z at which both bands are non-empty is the nearest eye.
    """
    screen = Screen() if screen is None else screen
    pts = np.asarray(content, float).reshape(-1, 3)
    right, up, forward = basis(direction)
    pr, pu, pf = pts @ right, pts @ up, pts @ forward
    t = math.tan(0.5 * screen.fov) / (0.5 * screen.height)  # unit depth per px
    a_right = t * (screen.right_limit - screen.margin)
    a_left = t * (0.5 * screen.width - screen.margin)
    a_top = a_bottom = t * (0.5 * screen.height - screen.margin)
    if a_right <= -a_left + 1e-9:
        raise ValueError("the panel leaves no room for the drawing")

    def band(coord: np.ndarray, a_hi: float, a_lo: float) -> tuple[float, float]:
        # coord − c ≤ a_hi (f − z) and c − coord ≤ a_lo (f − z), for every point:
        # c ≥ max(coord − a_hi f) + a_hi z  and  c ≤ min(coord + a_lo f) − a_lo z.
        return float(np.max(coord - a_hi * pf)), float(np.min(coord + a_lo * pf))

    hi_x, lo_x = band(pr, a_right, a_left)
    hi_y, lo_y = band(pu, a_top, a_bottom)
    centre = pts.mean(axis=0)
    # Every point at least a tenth of the content's extent in front of the eye (the frustum
    # alone would allow its apex on a point that stands out towards the camera).
    near = 0.1 * float(np.max(np.linalg.norm(pts - centre, axis=1)))
    z = min((lo_x - hi_x) / (a_right + a_left), (lo_y - hi_y) / (a_top + a_bottom),
            float(centre @ forward) - min_distance, float(np.min(pf)) - near)
    x = 0.5 * ((hi_x + a_right * z) + (lo_x - a_left * z))
    y = 0.5 * ((hi_y + a_top * z) + (lo_y - a_bottom * z))
    eye = x * right + y * up + z * forward
    target = eye + max(float((centre - eye) @ forward), 1e-9) * forward
    return eye, target


def camera_content(sc: Scales, state: State, omega: np.ndarray | None,
                   omega_dot: np.ndarray | None,
                   axis: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """The points the opening camera must show: the body's box, the points, the tips of the
    arrows drawn from them (velocities or moments, accelerations), the ω and ω̇ arrows at
    the centroid, and the screw axis (point, unit direction) where it passes the body, with
    its direction arrow."""
    pts = state.points()
    out = [np.array([[x, y, z] for x in (sc.low[0], sc.high[0]) for y in (sc.low[1], sc.high[1])
                     for z in (sc.low[2], sc.high[2])], float), pts]
    main = "moments" if state.wrench else "velocities"
    for kind, scale in ((main, sc.vector), ("accelerations", sc.acceleration)):
        vec = state.array(kind)
        if vec is not None:
            tips = pts + scale * np.asarray(vec, float)
            out.append(tips[np.all(np.isfinite(tips), axis=1)])
    c = pts.mean(axis=0)
    for w, length in ((omega, sc.angular), (omega_dot, sc.angular_acc)):
        if w is not None and np.all(np.isfinite(w)):
            out.append((c + length * np.asarray(w, float))[None])
    if axis is not None:
        point, direction = (np.asarray(v, float) for v in axis)
        if np.all(np.isfinite(point)) and np.all(np.isfinite(direction)):
            q = point + float(np.dot(c - point, direction)) * direction
            reach = 0.95 * sc.size  # the direction arrow ends 0.95 sizes from the foot
            out.append(np.array([q - reach * direction, q + reach * direction]))
    return np.vstack(out)


def fit_angular(sc: Scales, omega: np.ndarray | None, omega_dot: np.ndarray | None) -> None:
    """Draw the ω and ω̇ arrows (or the force) 0.38 body sizes long for the preset's first
    values (fixed afterwards, so that they grow and shrink with the values)."""
    target = 0.38 * sc.size
    for attr, vec in (("angular", omega), ("angular_acc", omega_dot)):
        if vec is not None:
            length = float(np.linalg.norm(vec))
            if length > 1e-12 * max(1.0, sc.size):
                setattr(sc, attr, target / length)
