"""The 3-D scene of one session: body, points, arrows, drag handles, ω, the ISA, the
minimum-speed set, and the live diagnosis of incompatible data.

The view does no kinematics: every result it draws comes from the
:class:`~kinematics.results.Analysis` (or the wrench analysis) in a :class:`~scenes.state.Frame`.
What it computes is drawing geometry only (:mod:`scenes.drawing`: arrow ends, long lines,
dashes, the camera; :mod:`scenes.labels`: where the labels go on screen).

Nodes are created once per preset (:meth:`View.build`) and then changed in place
(:meth:`View.update`): ``.points``, ``.position``, ``.visible``, ``.colors``, ``.text``.
Colours are Okabe–Ito (colour-blind safe) and never carry meaning alone: every verdict in the
scene also has a label. The student's drags go out through the ``on_gizmo`` callback.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np

from scenes.drawing import (
    BLUE,
    BODY,
    DEFAULT_VIEW,
    GREEN,
    GREY,
    ORANGE,
    PURPLE,
    SKY,
    VERMILLION,
    ArrowStyle,
    Color,
    Scales,
    arrow_style,
    camera_pose,
    dashes,
    feature_edges,
    fit_scales,
    nice_step,
    segment,
    shade,
    view_direction,
)
from scenes.labels import (
    FixedLabel,
    Headline,
    Label,
    Projection,
    Vec3,
    Viewport,
    label_size,
    layout_labels,
)

if TYPE_CHECKING:
    import trimesh
    import viser

    from kinematics import Analysis, WrenchAnalysis
    from scenes.state import Frame, Results, State

Anchor = Literal["top-left", "top-right", "center-center", "bottom-left", "bottom-center",
                 "bottom-right"]

VIEWPORT = Viewport()
"""The screen the labels are laid out for."""

GizmoCallback = Callable[[int, np.ndarray, str], None]
"""A drag-handle event: (point index, the handle's new position, phase "start" | "update" |
"end"), called from viser's thread pool for the student's drags only."""

H = TypeVar("H", bound="viser.SceneNodeHandle")


class View:
    """Scene nodes of one client; created per preset, updated in place per event."""

    def __init__(self, client: viser.ClientHandle, on_gizmo: GizmoCallback) -> None:
        self.client = client
        self.scene = client.scene
        self.on_gizmo = on_gizmo
        self.scales: Scales | None = None
        self.projection: Projection | None = None
        """The camera this preset opened with (labels are laid out as it sees them)."""
        self._nodes: list[viser.SceneNodeHandle] = []
        self._label_scale: dict[int, float] = {}
        self._generation = 0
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

    def _add(self, handle: H) -> H:
        self._nodes.append(handle)
        return handle

    def _label(self, name: str, text: str, *, anchor: Anchor = "bottom-left",
               scale: float = 1.0, visible: bool = True) -> viser.LabelHandle:
        handle = self._add(self.scene.add_label(
            name, text, font_screen_scale=scale, anchor=anchor, visible=visible))
        self._label_scale[id(handle)] = scale
        return handle

    def _sphere(self, name: str, radius: float, color: Color, *,
                visible: bool = True) -> viser.IcosphereHandle:
        return self._add(self.scene.add_icosphere(
            name, radius=radius, color=color, subdivisions=2, visible=visible,
            cast_shadow=False, receive_shadow=False))

    def _arrows(self, name: str, color: Color, style: ArrowStyle, *,
                visible: bool = True) -> viser.ArrowsHandle:
        zero = np.zeros((1, 2, 3))
        zero[0, 1, 2] = 1e-6
        return self._add(self.scene.add_arrows(name, zero, shade(color), visible=visible,
                                               **style))

    def _lines(self, name: str, points: np.ndarray, color: Color, thickness: float, *,
               visible: bool = True) -> viser.LineSegmentsHandle:
        return self._add(self.scene.add_line_segments(name, points, color, thickness=thickness,
                                                      visible=visible))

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
        arrow = arrow_style(L, 0.008, 0.022, 0.06)
        # Accelerations: thinner arrows, so that they differ from velocities by shape too.
        thin = arrow_style(L, 0.0045, 0.016, 0.05)

        # Ground grid just under everything; world frame sized to the body.
        self.grid.position = (0.0, 0.0, float(min(0.0, sc.low[2])) - 0.002 * L)
        grid_extent = float(np.ceil(2.5 * L))
        self.grid.width = self.grid.height = grid_extent
        self.grid.fade_distance = 12.0 * L
        self.grid.cell_size = self.grid.section_size = nice_step(L / 4)
        self.grid.section_size = 4 * self.grid.cell_size
        self.world.axes_length = 0.18 * L
        self.world.axes_radius = 0.004 * L
        self.world.origin_radius = 0.008 * L

        if mesh is not None:
            self._add(self.scene.add_mesh_simple(
                f"{root}/body", np.asarray(mesh.vertices, dtype=np.float32),
                np.asarray(mesh.faces, dtype=np.uint32), color=BODY, opacity=0.3,
                side="double", flat_shading=True, cast_shadow=False, receive_shadow=False))
            edges = feature_edges(mesh)
            if len(edges):
                self._lines(f"{root}/body_edges", edges, (110, 125, 140), 0.003 * L)
        r_pt = 0.018 * L
        self.point_nodes: list[viser.IcosphereHandle] = []
        self.point_labels: list[viser.LabelHandle] = []
        self.vec_arrows: list[viser.ArrowsHandle] = []
        self.acc_arrows: list[viser.ArrowsHandle] = []
        self.gizmos: list[viser.TransformControlsHandle] = []
        for i, lab in enumerate(state.labels):
            self.point_nodes.append(self._sphere(f"{root}/points/{i}", r_pt, GREY))
            self.point_labels.append(self._label(f"{root}/points_label/{i}", lab, scale=1.1))
            self.vec_arrows.append(self._arrows(f"{root}/vec/{i}", BLUE, arrow))
            self.acc_arrows.append(self._arrows(f"{root}/acc/{i}", SKY, thin, visible=False))
            gizmo = self._add(self.scene.add_transform_controls(
                f"{root}/gizmo/{i}", scale=0.16 * L, disable_rotations=True,
                depth_test=False, line_width=3.0, opacity=0.9))
            gizmo.on_update(self._gizmo_callback(i))
            self.gizmos.append(gizmo)
        self.centroid = self._sphere(f"{root}/centroid", 0.7 * r_pt, (0, 0, 0))
        self.centroid_label = self._label(f"{root}/centroid_label", "C", anchor="top-right",
                                          scale=1.0)

        # Pair lines for the live diagnosis of incompatible data.
        self.pairs: dict[tuple[int, int], tuple[viser.LineSegmentsHandle, viser.LabelHandle]]
        self.pairs = {}
        for i in range(state.n):
            for j in range(i + 1, state.n):
                line = self._lines(f"{root}/pair/{i}_{j}", dashes(np.zeros(3), np.ones(3)),
                                   VERMILLION, 0.02 * L, visible=False)
                label = self._label(f"{root}/pair_label/{i}_{j}",
                                    f"✖ {state.labels[i]}–{state.labels[j]} disagree",
                                    anchor="center-center", scale=1.0, visible=False)
                self.pairs[(i, j)] = (line, label)

        # ω (or f) at C, ω̇ at C.
        big = arrow_style(L, 0.013, 0.032, 0.08)
        self.omega_arrow = self._arrows(f"{root}/omega", ORANGE, big)
        self.omega_label = self._label(f"{root}/omega_label", "ω", scale=1.1)
        self.omega_dot_arrow = self._arrows(f"{root}/omega_dot", SKY, big, visible=False)
        self.omega_dot_label = self._label(f"{root}/omega_dot_label", "ω̇", visible=False)

        # The ISA (or the line of action): solid when exact, dashed when only a fit.
        unit = (np.zeros(3), np.ones(3))
        self.axis_solid = self._lines(f"{root}/axis_solid", segment(*unit), ORANGE, 0.006 * L,
                                      visible=False)
        self.axis_dashed = self._lines(f"{root}/axis_dashed", dashes(*unit, 40), PURPLE,
                                       0.006 * L, visible=False)
        self.axis_arrow = self._arrows(f"{root}/axis_arrow", ORANGE, arrow, visible=False)
        self.axis_label = self._label(f"{root}/axis_label", "ISA", visible=False)
        self.axis_point = self._sphere(f"{root}/axis_point", 0.8 * r_pt, ORANGE, visible=False)
        self.axis_point_label = self._label(f"{root}/axis_point_label", "P₀′",
                                            anchor="bottom-right", scale=0.85, visible=False)
        self.axis_velocity = self._arrows(f"{root}/axis_velocity", GREEN, arrow, visible=False)
        self.axis_velocity_label = self._label(f"{root}/axis_velocity_label", "pω",
                                               scale=0.85, visible=False)
        # Minimum-speed set: a thick segment, or a marker at the nearest body point.
        self.min_segment = self._lines(f"{root}/min_segment", segment(*unit), GREEN, 0.03 * L,
                                       visible=False)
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
        omega_dot = a.omega_dot if a is not None else None
        for attr, vec in (("angular", omega), ("angular_acc", omega_dot)):
            if vec is not None:
                length = float(np.linalg.norm(vec))
                if length > 1e-12 * max(1.0, sc.size):
                    setattr(sc, attr, target / length)
        self._set_camera(sc, view_direction(results.state.points(), omega, omega_dot))

    def _set_camera(self, sc: Scales, direction: np.ndarray = DEFAULT_VIEW) -> None:
        eye, target = camera_pose(sc, direction)
        self.projection = Projection.look_at(eye, target, VIEWPORT, near=1e-6 * sc.size)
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

    def _arrow(self, handle: viser.ArrowsHandle, start: np.ndarray, vec: np.ndarray | None,
               scale: float, visible: bool = True, color: Color | None = None) -> bool:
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

    def update(self, frame: Frame) -> None:
        """Move every node to show ``frame`` (in place); the held handle is left alone."""
        assert self.scales is not None
        sc = self.scales
        results = frame.results
        state = results.state
        a, w = results.analysis, results.wrench
        show_accelerations = frame.show_accelerations
        pts = state.points()
        L = sc.size
        off = np.array([0.025, 0.0, 0.025]) * L

        # Which pairs disagree (velocities; for a wrench, moments).
        comp = a.velocity if a is not None else (w.compatibility if w is not None else None)
        bad_pairs = {(pc.i, pc.j) for pc in comp.mismatched_pairs} if comp is not None else set()
        bad_points = {k for pair in bad_pairs for k in pair}
        acc_bad_pairs: set[tuple[int, int]] = set()
        if a is not None and a.acceleration is not None and show_accelerations:
            acc_bad_pairs = {(pc.i, pc.j) for pc in a.acceleration.mismatched_pairs}
        acc_bad_points = {k for pair in acc_bad_pairs for k in pair}

        main = "moments" if state.wrench else "velocities"
        vecs = state.array(main)
        accs = state.array("accelerations")
        kind = frame.drag_mode if frame.drag_mode in state.vectors else "points"
        for i in range(state.n):
            p = pts[i]
            self.point_nodes[i].position = p
            self.point_labels[i].position = p + off
            self._arrow(self.vec_arrows[i], p, None if vecs is None else vecs[i], sc.vector,
                        color=VERMILLION if i in bad_points else BLUE)
            self._arrow(self.acc_arrows[i], p, None if accs is None else accs[i],
                        sc.acceleration, visible=show_accelerations and accs is not None,
                        color=VERMILLION if i in acc_bad_points else SKY)
            gizmo = self.gizmos[i]
            if i != frame.dragging:
                gizmo.position = self.gizmo_position(kind, i, state)
            gizmo.visible = True

        for (i, j), (line, label) in self.pairs.items():
            bad = (i, j) in bad_pairs or (i, j) in acc_bad_pairs
            if bad:
                line.points = dashes(pts[i], pts[j]).astype(np.float32)
                label.position = 0.5 * (pts[i] + pts[j]) + np.array([0, 0, 0.04 * L])
                what = "disagree" if (i, j) in bad_pairs else "accelerations disagree"
                label.text = f"✖ {state.labels[i]}–{state.labels[j]} {what}"
            line.visible = bad
            label.visible = bad

        if a is not None:
            self._update_motion(a, show_accelerations)
        elif w is not None:
            self._update_wrench(w, pts)
        else:
            self._hide_results()
            self.verdict.text = "⚠ " + (results.error or "no result")
            self.verdict.visible = True

        fixed = state.fixed_point
        self.fixed_marker.visible = fixed is not None
        self.fixed_label.visible = fixed is not None
        if fixed is not None:
            self.fixed_marker.position = fixed
            self.fixed_label.position = fixed - off
        self._place_labels(results, pts)

    # ---- label layout (drawing geometry only) --------------------------------------------

    def _size(self, handle: viser.LabelHandle) -> tuple[float, float]:
        return label_size(str(handle.text or ""), self._label_scale.get(id(handle), 1.0))

    def _place_labels(self, results: Results, pts: np.ndarray) -> None:
        """Lay the shown labels out so that they do not cover one another, as seen from the
        camera this preset opened with (:func:`scenes.labels.layout_labels`), and the
        headline under the drawing. Layout only: it moves labels, never results."""
        if self.projection is None or self.scales is None:
            return
        sc = self.scales
        movable: list[tuple[viser.LabelHandle, Label]] = []

        def want(handle: viser.LabelHandle, where: Any, first: tuple[int, int]) -> None:
            if where is not None and bool(handle.visible):
                x, y, z = (float(v) for v in np.asarray(where, float))
                movable.append((handle, Label((x, y, z), self._size(handle), first)))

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
                want(label, _ends(arrow)[-1], (1, 1))
        if self.min_label.visible:
            where = (_ends(self.min_segment).mean(axis=0) if self.min_segment.visible
                     else np.asarray(self.min_marker.position, float))
            want(self.min_label, where, (1, -1))

        # Fixed labels: the pair diagnoses and the axis label.
        fixed = [FixedLabel(_vec3(label.position), self._size(label))
                 for _line, label in self.pairs.values() if label.visible]
        if self.axis_label.visible:
            fixed.append(FixedLabel(
                _vec3(self.axis_label.position), self._size(self.axis_label),
                "bottom-right" if self.axis_label.anchor == "bottom-right" else "bottom-left"))

        # The headline: under the drawing (points, body box, arrow tips), else above it.
        headline = None
        if self.verdict.visible:
            corners = [(float(x), float(y), float(z)) for x in (sc.low[0], sc.high[0])
                       for y in (sc.low[1], sc.high[1]) for z in (sc.low[2], sc.high[2])]
            content = corners + [_vec3(p) for p in pts]
            for arrow in self.vec_arrows:
                if arrow.visible:
                    content.extend(_vec3(p) for p in _ends(arrow))
            headline = Headline(self._size(self.verdict), tuple(content), tuple(corners),
                                _vec3(sc.center))

        # The inputs are frozen values: equal inputs give the same layout (it can be skipped).
        layout = layout_labels([label for _, label in movable], self.projection, VIEWPORT,
                               fixed=fixed, headline=headline)
        if layout.headline is not None:
            self.verdict.anchor = "center-center"
            self.verdict.position = layout.headline
        for (handle, _), position in zip(movable, layout.labels):
            if position is not None:
                handle.anchor = "center-center"
                handle.position = position

    # ---- results -------------------------------------------------------------------------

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
        assert self.scales is not None and self.projection is not None
        L = self.scales.size
        e = np.asarray(direction, float)
        q = point + float(np.dot(anchor - point, e)) * e  # foot of anchor on the line
        a, b = q - 1.6 * L * e, q + 1.6 * L * e
        if fit:
            self.axis_dashed.points = dashes(a, b, 40).astype(np.float32)
        else:
            self.axis_solid.points = segment(a, b).astype(np.float32)
        self.axis_solid.visible = not fit
        self.axis_dashed.visible = fit
        self._arrow(self.axis_arrow, q + 0.75 * L * e, e, 0.2 * L,
                    color=PURPLE if fit else ORANGE)
        # The label goes on the end of the line that is on the left of the screen, away
        # from the body and from the control panel on the right.
        side = -1.0 if float(np.dot(e, self.projection.right)) > 0 else 1.0
        self.axis_label.text = label
        self.axis_label.anchor = "bottom-right" if side < 0 else "bottom-left"
        self.axis_label.position = q + side * 0.95 * L * e
        self.axis_label.visible = True
        return q

    def _update_motion(self, a: Analysis, show_acc: bool) -> None:
        sc = self.scales
        assert sc is not None
        L = sc.size
        c = a.centroid
        self.centroid.position = c
        self.centroid_label.position = c - np.array([0.02, 0, 0.02]) * L
        fit = bool(a.omega_is_fit)
        color = PURPLE if fit else ORANGE
        shown = self._arrow(self.omega_arrow, c, a.omega, sc.angular, color=color)
        self.omega_label.visible = shown
        if shown and a.omega is not None:
            self.omega_label.text = "ω (fit)" if fit else "ω"
            self.omega_label.position = c + sc.angular * np.asarray(a.omega)
        shown = self._arrow(self.omega_dot_arrow, c, a.omega_dot, sc.angular_acc,
                            visible=show_acc)
        self.omega_dot_label.visible = shown
        if shown and a.omega_dot is not None:
            self.omega_dot_label.position = c + sc.angular_acc * np.asarray(a.omega_dot)

        axis = a.screw_axis
        if axis is None:
            for node in (self.axis_solid, self.axis_dashed, self.axis_arrow, self.axis_label,
                         self.axis_point, self.axis_point_label, self.axis_velocity,
                         self.axis_velocity_label):
                node.visible = False
        else:
            label = "ISA and ω: best rigid fit (least squares)" if fit else "ISA"
            q = self._axis(axis.point, axis.direction, fit, c, label)
            self.axis_point.position = axis.point
            self.axis_point.color = PURPLE if fit else ORANGE
            self.axis_point.visible = True
            self.axis_point_label.position = axis.point + np.array([-0.015, 0, 0.015]) * L
            self.axis_point_label.visible = True
            shown = self._arrow(self.axis_velocity, q, axis.axis_velocity, sc.vector)
            self.axis_velocity_label.visible = shown
            if shown:
                self.axis_velocity_label.position = (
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
                self.min_marker.position = pts[0]
                self.min_marker.visible = True
                where = pts[0]
            self.min_label.text = "min. speed"
            self.min_label.position = where + np.array([0.03, 0, -0.03]) * L
            self.min_label.visible = True

        # Headline: only when something needs saying (the panel carries the ✔ verdicts).
        if a.collinear:
            text = "⚠ points collinear: ω not determined"
        elif not a.velocity.compatible:
            text = "✖ not a rigid motion — best rigid fit shown"
        elif a.omega_zero:
            text = "✔ rigid — ω = 0 (translation or rest): no screw axis"
        else:
            text = ""
        if a.acceleration is not None and show_acc and not a.acceleration.compatible:
            text = " · ".join(t for t in (text, "✖ accelerations incompatible") if t)
        self._headline(text)

    def _headline(self, text: str) -> None:
        self.verdict.text = text
        self.verdict.visible = bool(text)

    def _update_wrench(self, w: WrenchAnalysis, pts: np.ndarray) -> None:
        sc = self.scales
        assert sc is not None
        L = sc.size
        c = pts.mean(axis=0)  # drawing anchor only
        self.centroid.position = c
        self.centroid_label.position = c - np.array([0.02, 0, 0.02]) * L
        self.omega_dot_arrow.visible = self.omega_dot_label.visible = False
        self.min_segment.visible = self.min_marker.visible = self.min_label.visible = False
        fit = not w.compatible
        if w.line_point is None or w.line_direction is None:
            self._hide_results()
            shown = self._arrow(self.omega_arrow, c, w.force, sc.angular)
            self.omega_label.visible = shown
            if shown and w.force is not None:
                self.omega_label.text = "f"
                self.omega_label.position = c + sc.angular * np.asarray(w.force)
        else:
            label = ("line of action — best fit (least squares)" if fit
                     else "line of action (least moment)")
            q = self._axis(w.line_point, w.line_direction, fit, c, label)
            shown = self._arrow(self.omega_arrow, q, w.force, sc.angular,
                                color=PURPLE if fit else ORANGE)
            self.omega_label.visible = shown
            if shown and w.force is not None:
                self.omega_label.text = "f" + (" — best fit" if fit else "")
                self.omega_label.position = q + sc.angular * np.asarray(w.force)
            self.axis_point.position = w.line_point
            self.axis_point.visible = True
            self.axis_point_label.text = "P₀′"
            self.axis_point_label.position = w.line_point + np.array([0.02, 0, -0.02]) * L
            self.axis_point_label.visible = True
            shown = self._arrow(self.axis_velocity, q, w.min_moment, sc.vector)
            self.axis_velocity_label.visible = shown
            if shown and w.min_moment is not None:
                self.axis_velocity_label.text = "n_min (least moment)"
                self.axis_velocity_label.position = (
                    q + sc.vector * np.asarray(w.min_moment) + np.array([0.02, 0, 0]) * L)
        if not w.compatibility.compatible:
            self._headline("✖ moments incompatible with one wrench — best fit shown")
        elif w.force is None:
            self._headline("⚠ points collinear: the force is not determined")
        else:
            self._headline("")


def _ends(handle: viser.ArrowsHandle | viser.LineSegmentsHandle) -> np.ndarray:
    """The end points of a node's segments, as rows of floats."""
    return np.asarray(handle.points, float).reshape(-1, 3)


def _vec3(p: Any) -> Vec3:
    x, y, z = (float(v) for v in np.asarray(p, float))
    return x, y, z
