"""The 3-D scene of one session: body, points, arrows, drag handles, ω, the ISA, the
minimum-speed set, and the live diagnosis of incompatible data.

The view does no kinematics: every result it draws comes from the
:class:`~kinematics.results.Analysis` (or the wrench analysis). What it computes is drawing
geometry only — arrow ends (point + scale·vector), a long line through a point along a
direction, dashes, camera placement and arrow scales fitted to the body.

Nodes are created once per preset (:meth:`View.build`) and then changed in place
(:meth:`View.update`): ``.points``, ``.position``, ``.visible``, ``.colors``, ``.text``.
Colours are Okabe–Ito (colour-blind safe) and never carry meaning alone: every verdict in the
scene also has a label.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import trimesh
    import viser

    from scenes.session import Results, State

# Okabe–Ito palette.
BLUE = (0, 114, 178)          # velocities, moments
ORANGE = (230, 159, 0)        # ω, the ISA, the force and its line of action
VERMILLION = (213, 94, 0)     # disagreement (incompatible pairs)
GREEN = (0, 158, 115)         # minimum-speed set / minimum moment
SKY = (86, 180, 233)          # accelerations, ω̇
PURPLE = (204, 121, 167)      # best rigid fit (least squares) style
YELLOW = (240, 228, 66)
GREY = (64, 64, 64)           # points
BODY = (150, 170, 190)

ARROW_BASE = {
    BLUE: (0, 92, 145),
    SKY: (60, 150, 205),
    ORANGE: (215, 140, 0),
    VERMILLION: (213, 94, 0),
    GREEN: (0, 128, 94),
    PURPLE: (185, 95, 148),
}
"""Arrows are lit in the browser and look paler than their base colour: these base colours
make them read as the palette colour (the warning colour stays at full strength)."""


def shade(color: tuple[int, int, int]) -> tuple[int, int, int]:
    return ARROW_BASE.get(color, color)


ARROW_FRACTION = 0.45
"""The longest input vector is drawn this fraction of the body size long."""


def dashes(a: np.ndarray, b: np.ndarray, count: int = 9, duty: float = 0.55) -> np.ndarray:
    """``count`` dashes from ``a`` to ``b`` as (count, 2, 3) segments (drawing geometry)."""
    t0 = np.arange(count) / count
    t1 = t0 + duty / count
    a = np.asarray(a, float)
    d = np.asarray(b, float) - a
    return np.stack([a + t0[:, None] * d, a + t1[:, None] * d], axis=1)


def _seg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([[a, b]], dtype=float)


@dataclass
class Scales:
    """Drawing scales fitted to one preset's body and data (fixed until the preset reloads,
    so that dragging an arrow tip maps back to the same velocity)."""

    size: float
    """Body size: bounding-box diagonal of the body and the points."""
    center: np.ndarray
    low: np.ndarray
    high: np.ndarray
    vector: float
    """Drawn length per unit velocity (or moment)."""
    acceleration: float
    angular: float
    """Drawn length per unit ω (and per unit force for a wrench)."""
    angular_acc: float


def fit_scales(state: State, mesh: trimesh.Trimesh | None) -> Scales:
    """Arrow scales and the scene box for ``state`` (drawing geometry only)."""
    pts = state.array("points")
    assert pts is not None
    cloud = pts if mesh is None else np.vstack([pts, np.asarray(mesh.vertices)])
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    size = float(np.linalg.norm(high - low)) or 1.0
    center = 0.5 * (low + high)
    radius = float(np.sqrt(np.mean(np.sum((pts - pts.mean(axis=0)) ** 2, axis=1)))) or size / 3

    def per_unit(kind: str, fallback: float) -> float:
        arr = state.array(kind)
        if arr is None:
            return fallback
        longest = float(np.max(np.linalg.norm(arr, axis=1)))
        return ARROW_FRACTION * size / longest if longest > 0 else fallback

    main = "moments" if state.wrench else "velocities"
    vector = per_unit(main, ARROW_FRACTION * size)
    acceleration = per_unit("accelerations", vector)
    return Scales(size, center, low, high, vector, acceleration, vector * radius,
                  acceleration * radius)


LABEL_FOV = np.radians(75.0)
"""viser's default vertical field of view (label layout only)."""
LABEL_VIEWPORT = (1280.0, 860.0)
"""The screen the labels are laid out for (a classroom laptop)."""
LABEL_PANEL_LEFT_PX = 240.0
"""Left edge of the floating control panel, from the screen centre (px)."""
LABEL_CHAR_PX = 7.0
LABEL_LINE_PX = 18.0
"""Approximate size of a label's character and line at font_screen_scale 1 (px)."""


def to_px_list(points: np.ndarray, to_px: Callable[[np.ndarray], Any]) -> list[Any]:
    return [p for p in (to_px(q) for q in points) if p is not None]


CAMERA_DISTANCE = 1.6
"""The camera sits this many body sizes from what it looks at."""
CAMERA_SHIFT = 0.22
"""The camera looks this many body sizes to the right of the body's centre, so that the
body sits left of the floating control panel."""
DEFAULT_VIEW = np.array([1.25, -1.9, 1.0]) / np.linalg.norm([1.25, -1.9, 1.0])


def _candidate_views() -> np.ndarray:
    views = []
    for elevation in (25.0, 40.0, 55.0):
        for azimuth in range(0, 360, 30):
            el, az = np.radians(elevation), np.radians(azimuth)
            views.append((np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)))
    return np.array(views)


def view_direction(points: np.ndarray, omega: np.ndarray | None,
                   omega_dot: np.ndarray | None = None) -> np.ndarray:
    """A viewing direction (from the target to the eye, z up) that shows the data well.

    Layout only: it prefers views where ω (hence the ISA) is seen across rather than end-on,
    where the points' plane is seen face-on rather than edge-on, and the usual front-right view.
    """
    views = _candidate_views()
    score = 0.5 * (views @ DEFAULT_VIEW)
    # Oblique to the frame's axes, so that boxes look solid rather than flat.
    azimuth = np.arctan2(views[:, 1], views[:, 0])
    score += 0.45 * np.abs(np.sin(2 * azimuth))
    centered = np.asarray(points, float) - np.mean(points, axis=0)
    if len(centered) >= 3:
        _, sing, vt = np.linalg.svd(centered)
        if sing[1] > 1e-9 * max(sing[0], 1e-300):
            score += 0.8 * np.minimum(np.abs(views @ vt[2]), 0.55)  # within ~57° is enough
    for vec, weight in ((omega, 1.2), (omega_dot, 0.6)):
        if vec is None:
            continue
        w = np.asarray(vec, float)
        size = float(np.linalg.norm(w))
        if size > 0:
            across = np.linalg.norm(np.cross(views, w / size), axis=1)
            score += weight * np.minimum(across, 0.9)  # at least ~64° from the line of sight
    return views[int(np.argmax(score))]


def camera_pose(sc: Scales, direction: np.ndarray = DEFAULT_VIEW
                ) -> tuple[np.ndarray, np.ndarray]:
    """(eye, look_at) of the camera for a preset (z up); tests use it to find the handles."""
    direction = np.asarray(direction, float)
    right = np.cross(-direction, np.array([0.0, 0.0, 1.0]))
    right /= np.linalg.norm(right)
    target = sc.center + CAMERA_SHIFT * sc.size * right
    eye = target + CAMERA_DISTANCE * sc.size * direction
    return eye, target


class View:
    """Scene nodes of one client; created per preset, updated in place per event."""

    def __init__(self, client: viser.ClientHandle,
                 on_gizmo: Callable[[int, np.ndarray, str], None]) -> None:
        self.client = client
        self.scene = client.scene
        self.on_gizmo = on_gizmo
        self.scales: Scales | None = None
        self._nodes: list[Any] = []
        self._label_scale: dict[int, float] = {}
        self._generation = 0
        self._screen_right = np.array([1.0, 0.0, 0.0])
        self._camera_frame: tuple[np.ndarray, ...] | None = None
        self.scene.set_up_direction("+z")
        # Softer light than viser's default: lit arrows keep their palette colours, and no
        # shadow pass (software WebGL on classroom machines).
        self.scene.configure_default_lights(enabled=True, cast_shadow=False)
        self.scene.configure_environment_map("warehouse", environment_intensity=0.55)
        self.world = self.scene.add_frame("/world", axes_length=0.3, axes_radius=0.008,
                                          origin_radius=0.012)
        self.world_label = self.scene.add_label("/world/label", "O", position=(0, 0, 0),
                                                font_screen_scale=0.9, anchor="top-right")
        self.grid = self.scene.add_grid("/grid", width=4.0, height=4.0, cell_size=0.25,
                                        section_size=1.0, plane="xy",
                                        cell_color=(215, 215, 215),
                                        section_color=(170, 170, 170), shadow_opacity=0.0)

    # ---- per preset ------------------------------------------------------------------------

    def _add(self, handle: Any) -> Any:
        self._nodes.append(handle)
        return handle

    def _label(self, name: str, text: str, *, anchor: str = "bottom-left",
               scale: float = 1.0, visible: bool = True) -> Any:
        handle = self._add(self.scene.add_label(
            name, text, font_screen_scale=scale, anchor=anchor,  # type: ignore[arg-type]
            visible=visible))
        self._label_scale[id(handle)] = scale
        return handle

    def _sphere(self, name: str, radius: float, color: tuple[int, int, int], *,
                visible: bool = True) -> Any:
        return self._add(self.scene.add_icosphere(
            name, radius=radius, color=color, subdivisions=2, visible=visible,
            cast_shadow=False, receive_shadow=False))

    def build(self, state: State, mesh: trimesh.Trimesh | None) -> None:
        """Create this preset's nodes (removing the previous preset's)."""
        for node in self._nodes:
            try:
                node.remove()
            except Exception:  # noqa: BLE001 - already gone (e.g. client left)
                pass
        self._nodes = []
        self._label_scale = {id(self.world_label): 0.9}
        # A fresh name for every build: the browser keeps the pose of a removed node's name
        # and would give it to a new node of the same name.
        self._generation += 1
        root = f"/preset{self._generation}"
        sc = self.scales = fit_scales(state, mesh)
        L = sc.size
        arrow = dict(shaft_radius=0.008 * L, head_radius=0.022 * L, head_length=0.06 * L)
        # Accelerations: thinner arrows, so that they differ from velocities by shape too.
        thin = dict(shaft_radius=0.0045 * L, head_radius=0.016 * L, head_length=0.05 * L)
        zero = np.zeros((1, 2, 3))
        zero[0, 1, 2] = 1e-6

        # Ground grid just under everything; world frame sized to the body.
        self.grid.position = (0.0, 0.0, float(min(0.0, sc.low[2])) - 0.002 * L)
        grid_extent = float(np.ceil(2.5 * L))
        self.grid.width = self.grid.height = grid_extent
        self.grid.fade_distance = 12.0 * L
        self.grid.cell_size = self.grid.section_size = _nice_step(L / 4)
        self.grid.section_size = 4 * self.grid.cell_size
        self.world.axes_length = 0.18 * L
        self.world.axes_radius = 0.004 * L
        self.world.origin_radius = 0.008 * L

        if mesh is not None:
            self.body = self._add(self.scene.add_mesh_simple(
                f"{root}/body", np.asarray(mesh.vertices, dtype=np.float32),
                np.asarray(mesh.faces, dtype=np.uint32), color=BODY, opacity=0.3,
                side="double", flat_shading=True, cast_shadow=False, receive_shadow=False))
            edges = _feature_edges(mesh)
            if len(edges):
                self._add(self.scene.add_line_segments(
                    f"{root}/body_edges", edges, (110, 125, 140), thickness=0.003 * L))
        r_pt = 0.018 * L
        self.point_nodes, self.point_labels = [], []
        self.vec_arrows, self.acc_arrows, self.gizmos = [], [], []
        for i, lab in enumerate(state.labels):
            self.point_nodes.append(self._sphere(f"{root}/points/{i}", r_pt, GREY))
            self.point_labels.append(self._label(f"{root}/points_label/{i}", lab, scale=1.1))
            self.vec_arrows.append(self._add(self.scene.add_arrows(
                f"{root}/vec/{i}", zero, shade(BLUE), **arrow)))
            self.acc_arrows.append(self._add(self.scene.add_arrows(
                f"{root}/acc/{i}", zero, shade(SKY), visible=False, **thin)))
            gizmo = self._add(self.scene.add_transform_controls(
                f"{root}/gizmo/{i}", scale=0.16 * L, disable_rotations=True,
                depth_test=False, line_width=3.0, opacity=0.9))
            gizmo.on_update(self._gizmo_callback(i))
            self.gizmos.append(gizmo)
        self.centroid = self._sphere(f"{root}/centroid", 0.7 * r_pt, (0, 0, 0))
        self.centroid_label = self._label(f"{root}/centroid_label", "C", anchor="top-right",
                                          scale=1.0)

        # Pair lines for the live diagnosis of incompatible data.
        self.pairs: dict[tuple[int, int], tuple[Any, Any]] = {}
        for i in range(state.n):
            for j in range(i + 1, state.n):
                line = self._add(self.scene.add_line_segments(
                    f"{root}/pair/{i}_{j}", dashes(np.zeros(3), np.ones(3)), VERMILLION,
                    thickness=0.02 * L, visible=False))
                label = self._label(f"{root}/pair_label/{i}_{j}",
                                    f"✖ {state.labels[i]}–{state.labels[j]} disagree",
                                    anchor="center-center", scale=1.0, visible=False)
                self.pairs[(i, j)] = (line, label)

        # ω (or f) at C, ω̇ at C.
        big = dict(shaft_radius=0.013 * L, head_radius=0.032 * L, head_length=0.08 * L)
        self.omega_arrow = self._add(self.scene.add_arrows(
            f"{root}/omega", zero, shade(ORANGE), **big))
        self.omega_label = self._label(f"{root}/omega_label", "ω", scale=1.1)
        self.omega_dot_arrow = self._add(self.scene.add_arrows(
            f"{root}/omega_dot", zero, shade(SKY), visible=False, **big))
        self.omega_dot_label = self._label(f"{root}/omega_dot_label", "ω̇", visible=False)

        # The ISA (or the line of action): solid when exact, dashed when only a fit.
        self.axis_solid = self._add(self.scene.add_line_segments(
            f"{root}/axis_solid", _seg(np.zeros(3), np.ones(3)), ORANGE,
            thickness=0.006 * L, visible=False))
        self.axis_dashed = self._add(self.scene.add_line_segments(
            f"{root}/axis_dashed", dashes(np.zeros(3), np.ones(3), 40), PURPLE,
            thickness=0.006 * L, visible=False))
        self.axis_arrow = self._add(self.scene.add_arrows(
            f"{root}/axis_arrow", zero, shade(ORANGE), visible=False, **arrow))
        self.axis_label = self._label(f"{root}/axis_label", "ISA", visible=False)
        self.axis_point = self._sphere(f"{root}/axis_point", 0.8 * r_pt, ORANGE, visible=False)
        self.axis_point_label = self._label(f"{root}/axis_point_label", "P₀′",
                                            anchor="bottom-right", scale=0.85, visible=False)
        self.axis_velocity = self._add(self.scene.add_arrows(
            f"{root}/axis_velocity", zero, shade(GREEN), visible=False, **arrow))
        self.axis_velocity_label = self._label(f"{root}/axis_velocity_label", "pω",
                                               scale=0.85, visible=False)
        # Minimum-speed set: a thick segment, or a marker at the nearest body point.
        self.min_segment = self._add(self.scene.add_line_segments(
            f"{root}/min_segment", _seg(np.zeros(3), np.ones(3)), GREEN,
            thickness=0.03 * L, visible=False))
        self.min_marker = self._sphere(f"{root}/min_marker", 1.5 * r_pt, GREEN, visible=False)
        self.min_label = self._label(f"{root}/min_label", "minimum speed", anchor="top-left",
                                     scale=0.9, visible=False)
        # Fixed point of a spherical motion.
        self.fixed_marker = self._add(self.scene.add_box(
            f"{root}/fixed", color=(0, 0, 0), dimensions=(1.4 * r_pt,) * 3, visible=False,
            cast_shadow=False, receive_shadow=False))
        self.fixed_label = self._label(f"{root}/fixed_label", "fixed point", anchor="top-left",
                                       scale=0.85, visible=False)
        # Headline verdict over the body.
        self.verdict = self._label(f"{root}/verdict", "", anchor="bottom-center", scale=1.1)
        self.verdict.position = (float(sc.center[0]), float(sc.center[1]),
                                 float(sc.high[2]) + 0.12 * L)


    def fit_to_results(self, results: Results) -> None:
        """Fit the ω / ω̇ (or force) arrow scales and the camera to a preset's first results.

        Done once per preset: during drags the scales stay fixed, so arrows grow and shrink
        with the values.
        """
        sc = self.scales
        assert sc is not None
        target = 0.38 * sc.size
        a, w = results.analysis, results.wrench
        omega = a.omega if a is not None else (w.force if w is not None else None)
        for attr, vec in (("angular", omega),
                          ("angular_acc", a.omega_dot if a is not None else None)):
            if vec is not None:
                length = float(np.linalg.norm(vec))
                if length > 1e-12 * max(1.0, sc.size):
                    setattr(sc, attr, target / length)
        points = results.state.array("points")
        self._set_camera(sc, view_direction(points, omega,
                                            a.omega_dot if a is not None else None))

    def _set_camera(self, sc: Scales, direction: np.ndarray = DEFAULT_VIEW) -> None:
        eye, target = camera_pose(sc, direction)
        right = np.cross(target - eye, np.array([0.0, 0.0, 1.0]))
        self._screen_right = right / np.linalg.norm(right)
        forward = (target - eye) / np.linalg.norm(target - eye)
        self._camera_frame = (np.asarray(eye, float), forward, self._screen_right,
                              np.cross(self._screen_right, forward))
        try:
            cam = self.client.camera
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = tuple(eye)
            cam.look_at = tuple(target)
        except (AssertionError, AttributeError, ValueError):
            pass  # no camera yet (unit tests without a browser)

    def _gizmo_callback(self, index: int) -> Callable[[Any], None]:
        generation = self._generation

        def callback(event: Any) -> None:
            if event.client is None:
                return  # the server moved it
            if generation != self._generation:
                return  # a late event from the previous preset's handle
            self.on_gizmo(index, np.array(event.target.position, dtype=float), event.phase)

        return callback

    # ---- drag handles <-> data -----------------------------------------------------------

    def gizmo_position(self, kind: str, index: int, state: State) -> np.ndarray:
        """Where the handle of point ``index`` sits when dragging ``kind``."""
        assert self.scales is not None
        p = state.vectors["points"][index].values
        if kind == "points":
            return p
        scale = self.scales.acceleration if kind == "accelerations" else self.scales.vector
        return p + scale * state.vectors[kind][index].values

    def value_from_gizmo(self, kind: str, index: int, position: np.ndarray,
                         state: State) -> np.ndarray:
        """Inverse of :meth:`gizmo_position`: the vector a handle at ``position`` means."""
        assert self.scales is not None
        if kind == "points":
            return np.asarray(position, float).copy()
        p = state.vectors["points"][index].values
        scale = self.scales.acceleration if kind == "accelerations" else self.scales.vector
        return (np.asarray(position, float) - p) / scale

    # ---- per event -----------------------------------------------------------------------

    def _arrow(self, handle: Any, start: np.ndarray, vec: np.ndarray | None, scale: float,
               visible: bool = True, color: tuple[int, int, int] | None = None) -> bool:
        """Point ``handle`` (one arrow) from ``start`` along scale·vec; hide it if too short."""
        assert self.scales is not None
        if vec is None or not visible:
            handle.visible = False
            return False
        end = np.asarray(start, float) + scale * np.asarray(vec, float)
        if not np.all(np.isfinite(end)) or np.linalg.norm(end - start) < 1e-4 * self.scales.size:
            handle.visible = False
            return False
        handle.points = np.array([[start, end]], dtype=np.float32)
        if color is not None:
            handle.colors = np.array(shade(color), dtype=np.uint8)
        handle.visible = True
        return True

    def update(self, results: Results, drag_mode: str, show_accelerations: bool, *,
               skip_gizmo: int | None = None) -> None:
        """Move every node to show ``results`` (in place)."""
        assert self.scales is not None
        sc = self.scales
        state = results.state
        a = results.analysis
        w = results.wrench
        pts = state.array("points")
        assert pts is not None
        L = sc.size
        off = np.array([0.025, 0.0, 0.025]) * L

        # Which pairs disagree (velocities; for a wrench, moments).
        comp = None
        if a is not None:
            comp = a.velocity
        elif w is not None:
            comp = w.compatibility
        bad_pairs = {(pc.i, pc.j) for pc in comp.mismatched_pairs} if comp is not None else set()
        bad_points = {k for pair in bad_pairs for k in pair}
        acc_bad_pairs: set[tuple[int, int]] = set()
        if a is not None and a.acceleration is not None and show_accelerations:
            acc_bad_pairs = {(pc.i, pc.j) for pc in a.acceleration.mismatched_pairs}
        acc_bad_points = {k for pair in acc_bad_pairs for k in pair}

        main = "moments" if state.wrench else "velocities"
        vecs = state.array(main)
        accs = state.array("accelerations")
        for i in range(state.n):
            p = pts[i]
            self.point_nodes[i].position = tuple(p)
            self.point_labels[i].position = tuple(p + off)
            self._arrow(self.vec_arrows[i], p, None if vecs is None else vecs[i], sc.vector,
                        color=VERMILLION if i in bad_points else BLUE)
            self._arrow(self.acc_arrows[i], p, None if accs is None else accs[i],
                        sc.acceleration, visible=show_accelerations and accs is not None,
                        color=VERMILLION if i in acc_bad_points else SKY)
            gizmo = self.gizmos[i]
            kind = drag_mode if drag_mode in state.vectors else "points"
            if i != skip_gizmo:
                gizmo.position = tuple(self.gizmo_position(kind, i, state))
            gizmo.visible = True

        for (i, j), (line, label) in self.pairs.items():
            bad = (i, j) in bad_pairs or (i, j) in acc_bad_pairs
            if bad:
                line.points = dashes(pts[i], pts[j]).astype(np.float32)
                label.position = tuple(0.5 * (pts[i] + pts[j]) + np.array([0, 0, 0.04 * L]))
                what = "disagree" if (i, j) in bad_pairs else "accelerations disagree"
                label.text = f"✖ {state.labels[i]}–{state.labels[j]} {what}"
            line.visible = bad
            label.visible = bad

        if a is not None:
            self._update_motion(a, state, show_accelerations, comp)
        elif w is not None:
            self._update_wrench(w, state, comp)
        else:
            self._hide_results()
            self.verdict.text = "⚠ " + (results.error or "no result")
            self.verdict.visible = True

        fixed = state.fixed_point
        self.fixed_marker.visible = fixed is not None
        self.fixed_label.visible = fixed is not None
        if fixed is not None:
            self.fixed_marker.position = tuple(fixed)
            self.fixed_label.position = tuple(fixed - off)
        self._declutter(results, pts)

    # ---- label layout (drawing geometry only) --------------------------------------------

    def _declutter(self, results: Results, pts: np.ndarray) -> None:
        """Place the scene's labels so that they do not cover one another (as seen from the
        camera pose this preset opened with), and the headline below the drawing.

        Each label keeps to the thing it names: it goes at the first free spot of a ring
        around its anchor. Layout only: it moves labels, never results.
        """
        if self._camera_frame is None or self.scales is None:
            return
        eye, fwd, right, up = self._camera_frame
        sc = self.scales
        half_h = 0.5 * LABEL_VIEWPORT[1]
        tan_half = float(np.tan(0.5 * LABEL_FOV))

        def to_px(p: np.ndarray) -> tuple[float, float, float] | None:
            d = np.asarray(p, float) - eye
            depth = float(d @ fwd)
            if not np.isfinite(depth) or depth <= 1e-6 * sc.size:
                return None
            k = half_h / (depth * tan_half)
            return float(d @ right) * k, float(d @ up) * k, depth

        def from_px(x: float, y: float, depth: float) -> tuple[float, float, float]:
            k = half_h / (depth * tan_half)
            return tuple(float(v) for v in eye + depth * fwd + (x / k) * right + (y / k) * up)

        def size_px(handle: Any) -> tuple[float, float]:
            scale = self._label_scale.get(id(handle), 1.0)
            text = str(getattr(handle, "text", "") or "")
            return (len(text) * LABEL_CHAR_PX + 10.0) * scale, LABEL_LINE_PX * scale

        boxes: list[tuple[float, float, float, float]] = []  # x0, y0, x1, y1

        def overlap(b: tuple[float, float, float, float]) -> float:
            total = 0.0
            for o in boxes:
                w = min(b[2], o[2]) - max(b[0], o[0])
                h = min(b[3], o[3]) - max(b[1], o[1])
                if w > 0 and h > 0:
                    total += w * h
            return total

        left_edge, right_edge = -0.5 * LABEL_VIEWPORT[0] + 8, LABEL_PANEL_LEFT_PX - 8

        def off_screen(b: tuple[float, float, float, float]) -> bool:
            return b[0] < left_edge or b[2] > right_edge or b[1] < -half_h + 8 or b[3] > half_h - 8

        # Anchors of what the movable labels name (those that are shown).
        movable: list[tuple[Any, np.ndarray, tuple[int, int]]] = []

        def want(handle: Any, where: Any, first: tuple[int, int]) -> None:
            if where is not None and bool(handle.visible):
                movable.append((handle, np.asarray(where, float), first))

        a, w = results.analysis, results.wrench
        for i, label in enumerate(self.point_labels):
            want(label, pts[i], (1, 1))
        want(self.world_label, np.zeros(3), (-1, -1))
        want(self.centroid_label, self.centroid.position, (-1, -1))
        if self.fixed_label.visible and results.state.fixed_point is not None:
            want(self.fixed_label, results.state.fixed_point, (1, -1))
        point = None
        if a is not None and a.screw_axis is not None:
            point = a.screw_axis.point
        elif w is not None and w.line_point is not None:
            point = w.line_point
        want(self.axis_point_label, point, (-1, 1))
        for arrow, label in ((self.omega_arrow, self.omega_label),
                             (self.omega_dot_arrow, self.omega_dot_label),
                             (self.axis_velocity, self.axis_velocity_label)):
            if arrow.visible:
                want(label, np.asarray(arrow.points, float).reshape(-1, 3)[-1], (1, 1))
        if self.min_label.visible:
            if self.min_segment.visible:
                seg = np.asarray(self.min_segment.points, float).reshape(-1, 3)
                where = seg.mean(axis=0)
            else:
                where = np.asarray(self.min_marker.position, float)
            want(self.min_label, where, (1, -1))

        # Markers are obstacles too: a label must not hide a point it does not name.
        for _, where, _ in movable:
            px = to_px(where)
            if px is not None:
                boxes.append((px[0] - 5, px[1] - 5, px[0] + 5, px[1] + 5))
        # Fixed labels: the pair diagnoses and the axis label.
        for _line, label in self.pairs.values():
            if label.visible:
                px = to_px(np.asarray(label.position, float))
                if px is not None:
                    bw, bh = size_px(label)
                    boxes.append((px[0] - bw / 2, px[1] - bh / 2, px[0] + bw / 2, px[1] + bh / 2))
        if self.axis_label.visible:
            px = to_px(np.asarray(self.axis_label.position, float))
            if px is not None:
                bw, bh = size_px(self.axis_label)
                x0 = px[0] - bw if self.axis_label.anchor == "bottom-right" else px[0]
                boxes.append((x0, px[1], x0 + bw, px[1] + bh))

        # The headline: under the drawing (points, body box, arrow tips), else above it.
        if self.verdict.visible:
            corners = np.array([[x, y, z] for x in (sc.low[0], sc.high[0])
                                for y in (sc.low[1], sc.high[1])
                                for z in (sc.low[2], sc.high[2])])
            content = [corners, pts]
            for arrow in self.vec_arrows:
                if arrow.visible:
                    content.append(np.asarray(arrow.points, float).reshape(-1, 3))
            projected = [to_px(p) for p in np.vstack(content)]
            projected = [p for p in projected if p is not None]
            centre = to_px(sc.center)
            if projected and centre is not None:
                ys = [p[1] for p in projected]
                bw, bh = size_px(self.verdict)
                x = float(np.mean([p[0] for p in to_px_list(corners, to_px)]))
                x = min(max(x, left_edge + bw / 2), right_edge - bw / 2)
                y = min(ys) - 14 - bh / 2
                if y - bh / 2 < -half_h + 8:
                    y = max(ys) + 14 + bh / 2
                    if y + bh / 2 > half_h - 8:
                        y = -half_h + 12 + bh / 2
                self.verdict.anchor = "center-center"
                self.verdict.position = from_px(x, y, centre[2])
                boxes.append((x - bw / 2, y - bh / 2, x + bw / 2, y + bh / 2))

        ring = [(1, 1), (1, -1), (-1, 1), (-1, -1), (0, 1), (0, -1), (1, 0), (-1, 0)]
        for handle, where, first in movable:
            px = to_px(where)
            if px is None:
                continue
            bw, bh = size_px(handle)
            order = [first] + [d for d in ring if d != first]
            best: tuple[float, tuple[float, float, float, float]] | None = None
            for step in range(4):
                for dx, dy in order:
                    norm = float(np.hypot(dx, dy))
                    cx = px[0] + dx * (bw / 2 + 5) + dx / norm * 16 * step
                    cy = px[1] + dy * (bh / 2 + 3) + dy / norm * 16 * step
                    box = (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2)
                    cost = overlap(box) + (1e6 if off_screen(box) else 0.0) + step
                    if best is None or cost < best[0]:
                        best = (cost, box)
                    if cost <= step:
                        break
                if best is not None and best[0] <= step:
                    break
            assert best is not None
            box = best[1]
            boxes.append(box)
            handle.anchor = "center-center"
            handle.position = from_px(0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]), px[2])

    def _hide_results(self) -> None:
        for node in (self.omega_arrow, self.omega_label, self.omega_dot_arrow,
                     self.omega_dot_label, self.axis_solid, self.axis_dashed, self.axis_arrow,
                     self.axis_label, self.axis_point, self.axis_point_label,
                     self.axis_velocity, self.axis_velocity_label, self.min_segment,
                     self.min_marker, self.min_label):
            node.visible = False

    def _axis(self, point: np.ndarray, direction: np.ndarray, fit: bool, anchor: np.ndarray,
              label: str) -> np.ndarray:
        """Draw the long line through ``point`` along ``direction``; return the drawn spot
        nearest ``anchor`` (where the direction arrow goes)."""
        assert self.scales is not None
        L = self.scales.size
        e = np.asarray(direction, float)
        q = point + float(np.dot(anchor - point, e)) * e  # foot of anchor on the line
        a, b = q - 1.6 * L * e, q + 1.6 * L * e
        if fit:
            self.axis_dashed.points = dashes(a, b, 40).astype(np.float32)
        else:
            self.axis_solid.points = _seg(a, b).astype(np.float32)
        self.axis_solid.visible = not fit
        self.axis_dashed.visible = fit
        self._arrow(self.axis_arrow, q + 0.75 * L * e, e, 0.2 * L,
                    color=PURPLE if fit else ORANGE)
        # The label goes on the end of the line that is on the left of the screen, away
        # from the body and from the control panel on the right.
        side = -1.0 if float(np.dot(e, self._screen_right)) > 0 else 1.0
        self.axis_label.text = label
        self.axis_label.anchor = "bottom-right" if side < 0 else "bottom-left"
        self.axis_label.position = tuple(q + side * 0.95 * L * e)
        self.axis_label.visible = True
        return q

    def _update_motion(self, a: Any, state: State, show_acc: bool, comp: Any) -> None:
        sc = self.scales
        assert sc is not None
        L = sc.size
        c = a.centroid
        self.centroid.position = tuple(c)
        self.centroid_label.position = tuple(c - np.array([0.02, 0, 0.02]) * L)
        fit = bool(a.omega_is_fit)
        color = PURPLE if fit else ORANGE
        shown = self._arrow(self.omega_arrow, c, a.omega, sc.angular, color=color)
        self.omega_label.visible = shown
        if shown:
            self.omega_label.text = "ω (fit)" if fit else "ω"
            self.omega_label.position = tuple(c + sc.angular * np.asarray(a.omega))
        shown = self._arrow(self.omega_dot_arrow, c, a.omega_dot, sc.angular_acc,
                            visible=show_acc)
        self.omega_dot_label.visible = shown
        if shown:
            self.omega_dot_label.position = tuple(c + sc.angular_acc * np.asarray(a.omega_dot))

        axis = a.screw_axis
        if axis is None:
            for node in (self.axis_solid, self.axis_dashed, self.axis_arrow, self.axis_label,
                         self.axis_point, self.axis_point_label, self.axis_velocity,
                         self.axis_velocity_label):
                node.visible = False
        else:
            label = "ISA and ω: best rigid fit (least squares)" if fit else "ISA"
            q = self._axis(axis.point, axis.direction, fit, c, label)
            self.axis_point.position = tuple(axis.point)
            self.axis_point.color = PURPLE if fit else ORANGE
            self.axis_point.visible = True
            self.axis_point_label.position = tuple(axis.point + np.array([-0.015, 0, 0.015]) * L)
            self.axis_point_label.visible = True
            shown = self._arrow(self.axis_velocity, q, axis.axis_velocity, sc.vector)
            self.axis_velocity_label.visible = shown
            if shown:
                self.axis_velocity_label.position = tuple(
                    q + sc.vector * np.asarray(axis.axis_velocity) + np.array([0.02, 0, 0]) * L)

        ms = a.min_speed_set
        self.min_segment.visible = self.min_marker.visible = self.min_label.visible = False
        if ms is not None and axis is not None:
            pts = np.asarray(ms.points, float)
            if ms.kind in ("segment_on_axis", "segment_near_axis") and len(pts) == 2:
                segs = np.asarray(ms.segments, float)
                if segs.ndim != 3 or len(segs) == 0:
                    segs = pts[None]
                self.min_segment.points = segs.astype(np.float32)
                self.min_segment.visible = True
                where = pts.mean(axis=0)
            else:
                self.min_marker.position = tuple(pts[0])
                self.min_marker.visible = True
                where = pts[0]
            self.min_label.text = "min. speed"
            self.min_label.position = tuple(where + np.array([0.03, 0, -0.03]) * L)
            self.min_label.visible = True

        # Headline: only when something needs saying (the panel carries the ✔ verdicts).
        if a.collinear:
            self.verdict.text = "⚠ points collinear: ω not determined"
        elif not comp.compatible:
            self.verdict.text = "✖ not a rigid motion — best rigid fit shown"
        elif a.omega_zero:
            self.verdict.text = "✔ rigid — ω = 0 (translation or rest): no screw axis"
        else:
            self.verdict.text = ""
        if a.acceleration is not None and show_acc and not a.acceleration.compatible:
            self.verdict.text = " · ".join(
                t for t in (self.verdict.text, "✖ accelerations incompatible") if t)
        self.verdict.visible = bool(self.verdict.text)

    def _update_wrench(self, w: Any, state: State, comp: Any) -> None:
        sc = self.scales
        assert sc is not None
        L = sc.size
        pts = state.array("points")
        c = pts.mean(axis=0)  # drawing anchor only
        self.centroid.position = tuple(c)
        self.centroid_label.position = tuple(c - np.array([0.02, 0, 0.02]) * L)
        self.omega_dot_arrow.visible = self.omega_dot_label.visible = False
        self.min_segment.visible = self.min_marker.visible = self.min_label.visible = False
        fit = not w.compatible
        if w.line_point is None or w.line_direction is None:
            self._hide_results()
            shown = self._arrow(self.omega_arrow, c, w.force, sc.angular)
            self.omega_label.visible = shown
            if shown:
                self.omega_label.text = "f"
                self.omega_label.position = tuple(c + sc.angular * np.asarray(w.force))
        else:
            label = ("line of action — best fit (least squares)" if fit
                     else "line of action (least moment)")
            q = self._axis(w.line_point, w.line_direction, fit, c, label)
            shown = self._arrow(self.omega_arrow, q, w.force, sc.angular,
                                color=PURPLE if fit else ORANGE)
            self.omega_label.visible = shown
            if shown:
                self.omega_label.text = "f" + (" — best fit" if fit else "")
                self.omega_label.position = tuple(q + sc.angular * np.asarray(w.force))
            self.axis_point.position = tuple(w.line_point)
            self.axis_point.visible = True
            self.axis_point_label.text = "P₀′"
            self.axis_point_label.position = tuple(w.line_point + np.array([0.02, 0, -0.02]) * L)
            self.axis_point_label.visible = True
            shown = self._arrow(self.axis_velocity, q, w.min_moment, sc.vector)
            self.axis_velocity_label.visible = shown
            if shown:
                self.axis_velocity_label.text = "n_min (least moment)"
                self.axis_velocity_label.position = tuple(
                    q + sc.vector * np.asarray(w.min_moment) + np.array([0.02, 0, 0]) * L)
        if comp is not None and not comp.compatible:
            self.verdict.text = "✖ moments incompatible with one wrench — best fit shown"
        elif w.force is None:
            self.verdict.text = "⚠ points collinear: the force is not determined"
        else:
            self.verdict.text = ""
        self.verdict.visible = bool(self.verdict.text)


def _nice_step(x: float) -> float:
    """1, 2 or 5 times a power of ten, near ``x`` (grid spacing)."""
    if x <= 0:
        return 1.0
    exp = np.floor(np.log10(x))
    base = x / 10**exp
    nice = 1.0 if base < 1.5 else 2.0 if base < 3.5 else 5.0
    return float(nice * 10**exp)


def _feature_edges(mesh: trimesh.Trimesh, angle_deg: float = 20.0) -> np.ndarray:
    """Edges of the body where faces meet at an angle (the cube's edges, not its diagonals)."""
    try:
        adjacency = mesh.face_adjacency
        angles = mesh.face_adjacency_angles
        sharp = mesh.face_adjacency_edges[angles > np.radians(angle_deg)]
    except Exception:  # noqa: BLE001 - odd meshes: no edges drawn
        return np.zeros((0, 2, 3))
    if len(adjacency) == 0:
        return np.zeros((0, 2, 3))
    if len(sharp) > 600:  # a smooth ball: no feature edges worth drawing
        return np.zeros((0, 2, 3))
    return np.asarray(mesh.vertices)[sharp].astype(np.float32)
