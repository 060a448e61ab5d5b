"""The 3-D scene of one session: body, points, arrows, drag handles, ω, the ISA, the
minimum-speed set, and the live diagnosis of incompatible data.

The view does no kinematics: every result it draws comes from the
:class:`~kinematics.results.Analysis` (or the wrench analysis) in a :class:`~scenes.state.Frame`.
What it computes is drawing geometry only (:mod:`scenes.drawing`: arrow ends, long lines,
dashes, the camera; :mod:`scenes.labels`: where the labels go on screen).

Nodes are declared once per preset (:meth:`View.build`) as :class:`~scenes.nodes.Node`\\ s:
an update (:meth:`View.update`) says what each one shows, and only what differs from what
the browser already has is sent, in few messages (the arrows of one style are one node). A
node is created in the browser the first time it is shown. Colours are Okabe–Ito
(colour-blind safe) and never carry meaning alone: every verdict in the scene also has a
label. The student's drags go out through the ``on_gizmo`` callback.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from collections.abc import Callable, Sequence
from functools import partial
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from scenes import fastprops
from scenes.camera import (
    MIN_DISTANCE,
    Screen,
    at_full_ratio,
    camera_content,
    css_size,
    fit_angular,
    frame,
    panel_px,
    view_direction,
)
from scenes.drawing import (
    AMBIENT_INTENSITY,
    BLACK,
    BLUE,
    BODY,
    GIZMO_LINE,
    GIZMO_LINE_PRESENT,
    GREEN,
    GREY,
    ORANGE,
    PRESENT_THICKNESS,
    PURPLE,
    SKY,
    VERMILLION,
    ArrowStyle,
    Color,
    Scales,
    arrow_style,
    beside,
    dashes,
    feature_edges,
    fit_scales,
    gizmo_scale,
    label_scale,
    nice_step,
    rotation_from_x,
    segment,
    shade,
)
from scenes.labels import (
    Box,
    FixedSegment,
    Headline,
    Label,
    Layout,
    Projection,
    Viewport,
    carry_layout,
    label_size,
    layout_labels,
)
from scenes.nodes import ArrowBatch, Maker, Node, Vec3, vec3

if TYPE_CHECKING:
    import trimesh
    import viser

    from kinematics import Analysis, WrenchAnalysis
    from scenes.state import Frame, Results, State

Anchor = Literal["top-left", "top-right", "center-center", "bottom-left", "bottom-center",
                 "bottom-right"]

VIEWPORT = Viewport()
"""The screen the labels are laid out for."""

BodyClick = Callable[[np.ndarray, np.ndarray], None]
"""A click on the body: (the ray's origin, its direction), in world coordinates."""

GizmoCallback = Callable[[int, np.ndarray, str], None]
"""A drag-handle event: (point index, the handle's new position, phase "start" | "update" |
"end"), called on viser's event loop for the student's drags only: it must return at once."""

BODY_EDGE = (110, 125, 140)
DIAMOND = (0.9238795, 0.2705981, 0.2705981, 0.0)
"""A cube turned 45° about (1, 1, 0): seen as a diamond (the marks of named body points)."""
_UNKNOWN: Any = object()
"""A leader not worked out yet (None is a worked-out "no leader")."""
MOVED_PX = 0.5
"""A label whose new spot is within this much of where the browser draws it is not sent."""
MARK = (150, 150, 150)
"""The marks' grey: lighter than the data points' (their diamond shape and label say what
they are)."""
LEADER_PX = 9.0
"""A label whose box is farther than this from its anchor gets a leader line to it."""
LEADER = (120, 120, 120)
LEADER_MOVED_PX = 0.25
"""A leader line whose ends moved less than this on screen, relative to its label, is not
sent again."""
HANDLE_OBSTACLE_PX = 10.0
"""The width of the band along a drag handle's arrows that labels keep clear of (CSS px;
presentation mode: times ``PRESENT_THICKNESS``, as the handles' lines)."""
HANDLE_OBSTACLE_FROM = 0.15
"""Where along a handle's arrow (a fraction of its length) that band starts: the handle sits
on the tip its label names, and the label's nearest spots touch it."""
DRAG_LAYOUT_INTERVAL = 0.25
"""While a handle is held, the labels are laid out anew at most this often (s); the drag
steps in between carry each label along with what it names (:func:`carry_layout`). The
release is always laid out in full."""


def vector_name(symbol: str, point_label: str) -> str:
    """The name of a point's vector, as the panel's fields name it: ``ṗ1`` for P1's velocity
    (full-size digits: a subscript is too small to read from the back of a room); a point
    named otherwise ("C0 (contact)") gives ``ṗ(C0)``."""
    m = re.fullmatch(r"[A-Za-z]+(\d+)", point_label.strip())
    if m:
        return symbol + m.group(1)
    word = point_label.split()[0] if point_label.split() else "?"
    return f"{symbol}({word})"


def _same_camera(a: Projection, b: Projection) -> bool:
    """The two cameras are the same to the float (a camera message that changed nothing)."""
    return (a.tan_half_fov == b.tan_half_fov and a.half_height_px == b.half_height_px
            and all(np.array_equal(u, v) for u, v in ((a.eye, b.eye), (a.forward, b.forward),
                                                       (a.right, b.right), (a.up, b.up))))


def _same_pose(a: Projection, b: Projection, size: float) -> bool:
    """The two cameras are at the same place and look the same way, to the browser's single
    precision (``size``: the scene's length scale)."""
    tol = 1e-5 * (size + float(np.abs(b.eye).max()))
    return bool(np.allclose(a.eye, b.eye, rtol=0.0, atol=tol) and np.allclose(
        a.forward, b.forward, rtol=0.0, atol=1e-5) and np.allclose(a.up, b.up, rtol=0.0,
                                                                    atol=1e-5))


STALE_CAMERAS = 4
"""How many cameras the server replaced, without the browser having reported the newest one
yet, are remembered as stale (:meth:`View.follow_camera`)."""


def _same_size(a: Headline | None, b: Headline | None) -> bool:
    return a.size == b.size if a is not None and b is not None else a is b


class View:
    """Scene nodes of one client; declared per preset, updated by difference per event."""

    def __init__(self, client: viser.ClientHandle, on_gizmo: GizmoCallback) -> None:
        self.client = client
        self.scene = client.scene
        self._add_label = client.scene.add_label
        self._label_styles: dict[float, dict[str, Any]] = {}
        """One style dict per label size, shared by the labels' :class:`Maker`s."""
        self.on_gizmo = on_gizmo
        self.scales: Scales | None = None
        self.projection: Projection | None = None
        """The camera the labels are laid out for: the one this preset opened with, then the
        client's live camera (:meth:`follow_camera`)."""
        self._layout_projection: Projection | None = None
        self._stale: list[Projection] = []
        """Cameras the server replaced (:meth:`_set_camera`) that the browser may still report:
        it reports its camera whenever its canvas is resized (viser lowers the canvas's pixel
        ratio when frames are slow), also before it has applied a camera just sent. Cleared
        when the browser reports the camera the server set, or one of its own."""
        self._leader_of: dict[Node, Node] = {}
        """Each label's leader line (:meth:`_leader_node`), once it has needed one."""
        self._leader_style: dict[str, Any] = {}
        self._leader_memo: tuple[Projection, Viewport, dict[tuple[Label, Box], Any]] | None = None
        """The last update's leader lines by (label, box), for the camera and viewport they
        were drawn for (a drag step leaves most labels where they were)."""
        self._layout_input: tuple[Any, ...] | None = None
        """The last update's label layout input: (labelled nodes, labels, headline, the drag
        handles' positions)."""
        self._nodes: list[Node | ArrowBatch] = []
        self._elements: frozenset[str] | None = None
        """Solve mode: the scene elements switched on; None: all (Explore)."""
        self._static: list[Any] = []
        self._generation = 0
        self._layout_key: Any = None
        self._obstacles_key: Any = None
        self._obstacles: tuple[FixedSegment, ...] = ()
        """The last drag handles' arrows (:meth:`_handle_obstacles`), for ``_obstacles_key``."""
        self._arrow_batches: list[tuple[ArrowBatch, ArrowStyle]] = []
        """Every arrow batch with the dimensions it draws with (the labels keep clear of
        the arrows)."""
        self._layout: Layout | None = None
        self._layout_time = -math.inf
        """When the last full layout was made (time.monotonic)."""
        self._carry = False
        """This update is a drag step: the layout may be carried (:data:`DRAG_LAYOUT_INTERVAL`)."""
        self.viewport = VIEWPORT
        """The screen the labels are laid out for (the client's, at the preset's load)."""
        self.present = False
        """Presentation mode (a projector): larger labels, thicker arrows, lines and handles
        (takes effect at the next :meth:`build`)."""
        self._widest_canvas: tuple[float, float] | None = None
        """The largest canvas (device px) this tab reported (:meth:`_screen_of`)."""
        self.show_handles = True
        """The drag handles are shown (applied at the next :meth:`update`)."""
        self.handles_suspended = False
        """The drag handles are hidden whatever :attr:`show_handles` says (the motion is
        playing: the data are not to be dragged)."""
        self._handles_sent: bool | None = None
        self._gizmo_offset: list[np.ndarray] = []
        self._body_mesh: Any = None
        self._body_click: BodyClick | None = None
        self.labels: list[Node] = []
        """Every scene label of the preset (and the world frame's), for the tests."""
        self.scene.set_up_direction("+z")
        # Flat light (one ambient light, no directional lights, no environment map, hence no
        # shadow pass either): a mesh shows one colour whatever its orientation, the colour
        # the legend names (scenes.drawing.rendered, MESH_BASE).
        self.scene.configure_default_lights(enabled=False, cast_shadow=False)
        self.scene.configure_environment_map(None)
        self.scene.add_light_ambient("/ambient", intensity=AMBIENT_INTENSITY)
        self.world = self.scene.add_frame("/world", axes_length=0.3, axes_radius=0.008,
                                          origin_radius=0.012)
        self._world_label_generation = 0
        self.world_label = self._world_label()
        self.grid = self.scene.add_grid("/grid", width=4.0, height=4.0, cell_size=0.25,
                                        section_size=1.0, plane="xy",
                                        cell_color=(215, 215, 215),
                                        section_color=(170, 170, 170), shadow_opacity=0.0)

    # ---- node declarations -------------------------------------------------------------

    def _keep(self, node: Node) -> Node:
        self._nodes.append(node)
        return node

    def _world_label(self) -> Node:
        self._world_label_generation += 1
        node = self._label(f"/world/label{self._world_label_generation}", "O",
                           anchor="top-right", scale=0.9, keep=False)
        node.show(position=(0.0, 0.0, 0.0))
        return node

    def _label(self, name: str, text: str, *, anchor: Anchor = "bottom-left",
               scale: float = 1.0, keep: bool = True) -> Node:
        scale = label_scale(scale, self.present)
        style = self._label_styles.get(scale)
        if style is None:
            style = self._label_styles[scale] = {"font_screen_scale": scale}
        node = Node(Maker(self._add_label, name, style), scale=scale, assign=fastprops.assign)
        node.set(text=text, anchor=anchor)
        self.labels.append(node)
        return self._keep(node) if keep else node

    def _sphere(self, name: str, radius: float, color: Color) -> Node:
        node = Node(partial(self.scene.add_icosphere, name, radius=radius, subdivisions=2,
                            cast_shadow=False, receive_shadow=False), assign=fastprops.assign)
        node.set(color=shade(color))
        return self._keep(node)

    def _lines(self, name: str, color: Color, thickness: float) -> Node:
        node = Node(partial(self.scene.add_line_segments, name, thickness=thickness),
                    assign=fastprops.assign)
        node.set(colors=color)
        return self._keep(node)

    def _arrows(self, name: str, style: ArrowStyle) -> ArrowBatch:
        batch = ArrowBatch(partial(self.scene.add_arrows, name, **style), fastprops.assign)
        self._nodes.append(batch)
        self._arrow_batches.append((batch, style))
        return batch

    # ---- per preset ------------------------------------------------------------------------

    def clear(self) -> None:
        """Remove every node of the current preset from the browser."""
        self._drop_leaders()
        for node in self._nodes:
            node.remove()
        for handle in self._static:
            try:
                handle.remove()
            except Exception:  # noqa: BLE001 - already gone (e.g. client left)
                pass
        self._nodes, self._static, self._arrow_batches = [], [], []
        self.labels = []
        self._layout_key = self._layout = None
        self._layout_input = None

    def build(self, state: State, mesh: trimesh.Trimesh | None,
              drag_mode: str = "velocities", *, handles: bool = True,
              marks: Sequence[tuple[str, Sequence[float]]] = ()) -> None:
        """Declare this preset's nodes (removing the previous preset's); nothing but the body
        and the drag handles (placed for ``drag_mode``; none without ``handles``: Solve mode,
        where the data are fixed and a handle at an arrow tip would give the arrow away) is
        sent before the first :meth:`update`. ``marks``: other points of the body the preset's
        questions name (label, position), drawn as small diamonds with their labels."""
        self.clear()
        # A fresh name for every build: the browser keeps the pose of a removed node's name
        # and would give it to a new node of the same name. Top-level names (no "/" inside)
        # cost no ancestor frames; only the handles keep ".../gizmo/<i>" (what load tests
        # look for).
        self._generation += 1
        root = f"/p{self._generation}"
        sc = self.scales = fit_scales(state, mesh)
        L = sc.size
        t = PRESENT_THICKNESS if self.present else 1.0
        if self.world_label.scale != label_scale(0.9, self.present):
            self._remove(self.world_label)
            self.world_label = self._world_label()
        if self.world_label not in self.labels:
            self.labels.append(self.world_label)

        # Ground grid just under everything; world frame sized to the body.
        self.grid.position = (0.0, 0.0, float(min(0.0, sc.low[2])) - 0.002 * L)
        grid_extent = float(np.ceil(2.5 * L))
        self.grid.width = self.grid.height = grid_extent
        self.grid.fade_distance = 12.0 * L
        self.grid.cell_size = nice_step(L / 4)
        self.grid.section_size = 4 * self.grid.cell_size
        self.world.axes_length = 0.18 * L
        self.world.axes_radius = 0.004 * L
        self.world.origin_radius = 0.008 * L

        self._body_mesh = None
        if mesh is not None:
            self._body_mesh = self.scene.add_mesh_simple(
                f"{root}_body", np.asarray(mesh.vertices, dtype=np.float32),
                np.asarray(mesh.faces, dtype=np.uint32), color=shade(BODY), opacity=0.3,
                side="double", flat_shading=True, cast_shadow=False, receive_shadow=False)
            self._static.append(self._body_mesh)
            edges = feature_edges(mesh)
            if len(edges):
                self._static.append(self.scene.add_line_segments(
                    f"{root}_body_edges", edges, BODY_EDGE, thickness=0.003 * t * L))
        r_pt = 0.018 * L
        # One node per arrow style: the point vectors with the ISA's arrows; the
        # accelerations (thinner, so that they differ from velocities by shape too); ω, ω̇.
        self.arrows = self._arrows(f"{root}_arrows",
                                   arrow_style(L, 0.008 * t, 0.022 * t, 0.06 * t))
        self.acc_arrows = self._arrows(f"{root}_acc",
                                       arrow_style(L, 0.0045 * t, 0.016 * t, 0.05 * t))
        self.big_arrows = self._arrows(f"{root}_omega",
                                       arrow_style(L, 0.013 * t, 0.032 * t, 0.08 * t))
        self._root, self._with_handles, self._serial = root, handles, 0
        self.point_nodes: list[Node] = []
        self.point_labels: list[Node] = []
        # The arrows' names (ṗ1, p̈1; n1 for a moment), at their tips (one per point).
        self.vector_labels: list[Node] = []
        self.acc_labels: list[Node] = []
        self._vector_symbol = "n" if state.wrench else "ṗ"
        # Points of the body the questions name (P4, the midpoint M, the ball's centre):
        # small grey diamonds (octahedra), unlike the data points' spheres and C's dot.
        self.marks: list[tuple[Node, Node, Vec3]] = []
        for k, (text, at) in enumerate(marks):
            where = vec3(at)
            marker = self._keep(Node(partial(
                self.scene.add_box, f"{root}_mark{k}", color=MARK,
                dimensions=(1.6 * r_pt,) * 3, wxyz=DIAMOND, cast_shadow=False,
                receive_shadow=False), assign=fastprops.assign))
            marker.show(position=where)
            label = self._label(f"{root}_mark_label{k}", text, scale=0.95)
            label.show(position=where)
            self.marks.append((marker, label, where))
        self.gizmos: list[viser.TransformControlsHandle] = []
        self._gizmo_sent: list[Vec3 | None] = []
        self._gizmo_offset = []
        self._handles_sent = self.show_handles and not self.handles_suspended
        for i in range(state.n):
            self._add_point(i, state, drag_mode, f"{root}_point{i}", f"{root}/gizmo/{i}")
        self.centroid = self._sphere(f"{root}_centroid", 0.7 * r_pt, (0, 0, 0))
        self.centroid_label = self._label(f"{root}_centroid_label", "C (centroid)",
                                          anchor="top-right", scale=0.9)

        # The live diagnosis of incompatible data: dashed lines between the disagreeing
        # points (one node for all of them) and a label on each. Thinner than an arrow's
        # shaft and set beside the segment (toward the centroid): a velocity along the
        # segment (ṗ1 along P1P2 in Example 8.2.1 (b)) stays in sight.
        self.pair_lines = self._lines(f"{root}_pairs", VERMILLION, 0.008 * t * L)
        self._pair_gap = 0.025 * t * L
        self.pair_labels = {
            (i, j): self._label(f"{root}_pair_label{i}_{j}", "", anchor="center-center")
            for i in range(state.n) for j in range(i + 1, state.n)}
        if self._body_mesh is not None and self._body_click is not None:
            self._body_mesh.on_click(self._on_body_click)

        self.omega_label = self._label(f"{root}_omega_label", "ω", scale=1.1)
        self.omega_dot_label = self._label(f"{root}_omega_dot_label", "ω̇")
        # The ISA (or the line of action): solid when exact, dashed when only a fit.
        # Drawn once along x in their own frame, pointed and placed by their pose.
        along_x = (np.array([-1.6 * L, 0.0, 0.0]), np.array([1.6 * L, 0.0, 0.0]))
        self.axis_solid = self._lines(f"{root}_axis_solid", ORANGE, 0.006 * t * L)
        self.axis_solid.set(points=segment(*along_x).astype(np.float32))
        self.axis_dashed = self._lines(f"{root}_axis_dashed", PURPLE, 0.006 * t * L)
        self.axis_dashed.set(points=dashes(*along_x, 40).astype(np.float32))
        self.axis_label = self._label(f"{root}_axis_label", "ISA")
        # A cube, not a sphere: it stays visible beside a data point or C it coincides with.
        self.axis_point = self._keep(Node(partial(
            self.scene.add_box, f"{root}_axis_point", dimensions=(1.5 * r_pt,) * 3,
            cast_shadow=False, receive_shadow=False), assign=fastprops.assign))
        self.axis_point_label = self._label(f"{root}_axis_point_label", "P₀′",
                                            anchor="bottom-right", scale=0.85)
        self.axis_velocity_label = self._label(f"{root}_axis_velocity_label", "pω",
                                               scale=0.85)
        # Leader lines from labels set apart from what they name: one per label, made when
        # first needed, a child of its label (it moves with the label: nothing to send
        # while a drag carries the label along with what it names).
        self._leader_style = {"thickness": 0.003 * t * L}  # (shared by the leaders' makers)
        # Minimum-speed set: a thick segment, or a marker at the nearest body point.
        self.min_segment = self._lines(f"{root}_min_segment", GREEN, 0.03 * t * L)
        self.min_marker = self._sphere(f"{root}_min_marker", 1.5 * r_pt, GREEN)
        self.min_label = self._label(f"{root}_min_label", "min. speed", anchor="top-left",
                                     scale=0.9)
        # Fixed point of a spherical motion.
        self.fixed_marker = self._keep(Node(partial(
            self.scene.add_box, f"{root}_fixed", color=shade(BLACK),
            dimensions=(1.4 * r_pt,) * 3, cast_shadow=False, receive_shadow=False),
            assign=fastprops.assign))
        self.fixed_label = self._label(f"{root}_fixed_label", "fixed point",
                                       anchor="top-left", scale=0.85)
        # Headline verdict over the body.
        self.verdict = self._label(f"{root}_verdict", "", anchor="bottom-center", scale=1.1)
        self.verdict.set(position=(float(sc.center[0]), float(sc.center[1]),
                                   float(sc.high[2]) + 0.12 * L))

    def _add_point(self, i: int, state: State, drag_mode: str, name: str,
                   gizmo_name: str) -> None:
        """Point ``i``'s sphere, label and (unless Solve mode) drag handle."""
        assert self.scales is not None
        L = self.scales.size
        self.point_nodes.append(self._sphere(name, 0.018 * L, GREY))
        self.point_labels.append(self._label(f"{name}_label", state.labels[i], scale=1.1))
        self.vector_labels.append(self._label(
            f"{name}_vector_label", vector_name(self._vector_symbol, state.labels[i])))
        self.acc_labels.append(self._label(f"{name}_acc_label",
                                           vector_name("p̈", state.labels[i])))
        self._gizmo_offset.append(np.zeros(3))
        if not self._with_handles:  # Solve mode: the data are fixed
            return
        kind = drag_mode if drag_mode in state.vectors else "points"
        self._gizmo_offset[i] = self._handle_offset(kind, i, state)
        where = vec3(self.gizmo_position(kind, i, state))
        # Translation only: three axis arrows, no plane squares, no rings; sized to the
        # figure (a fraction of the body, as the arrows are).
        gizmo = self.scene.add_transform_controls(
            gizmo_name, scale=gizmo_scale(L, self.present),
            disable_rotations=True, disable_sliders=True, depth_test=False,
            line_width=GIZMO_LINE_PRESENT if self.present else GIZMO_LINE,
            opacity=0.9, position=where, visible=bool(self._handles_sent))
        fastprops.unsynced(gizmo)  # the tab's own scene: no other client to echo the drag to
        gizmo.on_update(self._gizmo_callback(i))
        self._static.append(gizmo)
        self.gizmos.append(gizmo)
        self._gizmo_sent.append(where)

    def resize(self, state: State, drag_mode: str) -> None:
        """The data gained or lost points (the later ones move up when one is removed): the
        nodes of the points kept stay (their labels and places follow at the next update),
        those of points gone are removed, new points get new ones (fresh names: the browser
        keeps a removed node's pose for its name)."""
        n_old, n = len(self.point_nodes), state.n
        for i in range(n, n_old):
            for node in (self.point_nodes[i], self.point_labels[i], self.vector_labels[i],
                         self.acc_labels[i]):
                self._remove(node)
                self._nodes.remove(node)
                if node in self.labels:
                    self.labels.remove(node)
            if i < len(self.gizmos):
                self._forget(self.gizmos[i])
        del self.point_nodes[n:], self.point_labels[n:], self._gizmo_offset[n:]
        del self.vector_labels[n:], self.acc_labels[n:]
        del self.gizmos[n:], self._gizmo_sent[n:]
        for key in [k for k in self.pair_labels if k[1] >= n]:
            node = self.pair_labels.pop(key)
            self._remove(node)
            self._nodes.remove(node)
            self.labels.remove(node)
        for i in range(n_old, n):
            self._serial += 1
            tag = f"{self._root}r{self._serial}"
            self._add_point(i, state, drag_mode, f"{tag}_point{i}", f"{tag}/gizmo/{i}")
            for j in range(i):
                self.pair_labels[(j, i)] = self._label(f"{tag}_pair_label{j}_{i}", "",
                                                       anchor="center-center")
        for i, label in enumerate(self.point_labels):
            label.set(text=state.labels[i])
            self.vector_labels[i].set(text=vector_name(self._vector_symbol, state.labels[i]))
            self.acc_labels[i].set(text=vector_name("p̈", state.labels[i]))
        self._layout_key = None

    def _forget(self, handle: Any) -> None:
        try:
            handle.remove()
        except Exception:  # noqa: BLE001 - already gone (the client left)
            pass
        if handle in self._static:
            self._static.remove(handle)

    def set_body_click(self, callback: BodyClick | None) -> None:
        """Report clicks on the body (``callback(ray origin, ray direction)``, on viser's
        event loop), or stop (None); kept for the bodies of later presets."""
        if (callback is None) == (self._body_click is None):
            self._body_click = callback
            return
        self._body_click = callback
        if self._body_mesh is None:
            return
        if callback is None:
            self._body_mesh.remove_click_callback()
        else:
            self._body_mesh.on_click(self._on_body_click)

    async def _on_body_click(self, event: Any) -> None:
        callback = self._body_click
        if callback is not None and getattr(event, "client", None) is not None:
            callback(np.asarray(event.ray_origin, float), np.asarray(event.ray_direction, float))

    def fit_to_results(self, results: Results, solve: bool = False) -> None:
        """Fit the ω / ω̇ (or force) arrow scales and the camera to a preset's first results.

        Done once per preset: during drags the scales stay fixed, so arrows grow and shrink
        with the values. The camera (:mod:`scenes.camera`) shows the points' plane at a good
        angle and frames the body, the arrows and the axis near the body, left of the panel.
        ``solve``: the camera looks from where the points alone say (a view along ω, or one
        framing the axis, would hint at them).
        """
        sc = self.scales
        assert sc is not None
        a, w = results.analysis, results.wrench
        omega = a.omega if a is not None else (w.force if w is not None else None)
        omega_dot = a.omega_dot if a is not None else None
        fit_angular(sc, omega, omega_dot)
        state = results.state
        axis = None
        if a is not None and a.screw_axis is not None:
            axis = (a.screw_axis.point, a.screw_axis.direction)
        elif w is not None and w.line_point is not None and w.line_direction is not None:
            axis = (w.line_point, w.line_direction)
        if solve:
            omega = omega_dot = axis = None
        content = camera_content(sc, state, omega, omega_dot, axis)
        named = np.array([where for _, _, where in self.marks]) if self.marks else None
        self._set_camera(sc, content, view_direction(state.points(), omega, omega_dot, named))

    def screen(self) -> Screen:
        """The browser's viewport as the client last reported it, in CSS px
        (:func:`scenes.camera.css_size`): the labels and the opening camera are fitted to
        it."""
        width, height = 1280.0, 860.0
        try:
            cam = self.client.camera
            if cam.image_width > 0 and cam.image_height > 0:
                return self._screen_of(float(cam.image_width), float(cam.image_height))
        except (AssertionError, AttributeError, ValueError, TypeError):
            pass
        return Screen(width, height, panel_px(width, self.present))

    def _screen_of(self, width: float, height: float) -> Screen:
        """The screen of a canvas of ``width`` × ``height`` device px as viser reports it
        (at a lowered pixel ratio: as the full canvas, :func:`scenes.camera.at_full_ratio`)."""
        widest = self._widest_canvas
        if widest is None or width > widest[0]:
            self._widest_canvas = widest = (width, height)
        css_width, css_height = css_size(*at_full_ratio(width, height, widest))
        return Screen(css_width, css_height, panel_px(css_width, self.present))

    def _set_camera(self, sc: Scales, content: np.ndarray, direction: np.ndarray) -> None:
        screen = self.screen()
        eye, target = frame(content, direction, screen, min_distance=MIN_DISTANCE * sc.size)
        self.viewport = Viewport(screen.width, screen.height, right_limit=screen.right_limit)
        if self.projection is not None:
            self._stale = [self.projection, *self._stale][:STALE_CAMERAS]
        self.projection = Projection.look_at(eye, target, self.viewport, near=1e-6 * sc.size,
                                             fov=screen.fov)
        try:
            cam = self.client.camera
            cam.fov = screen.fov
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = tuple(eye)
            cam.look_at = tuple(target)
        except (AssertionError, AttributeError, ValueError):
            pass  # no camera yet (unit tests without a browser)

    def _gizmo_callback(self, index: int) -> Callable[[Any], Any]:
        generation = self._generation

        async def callback(event: Any) -> None:
            # async: viser runs it on its event loop, where it only hands the pose over
            # (the session's worker does the rest), instead of queueing it in a thread pool.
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
        offset = self._gizmo_offset[index] if index < len(self._gizmo_offset) else 0.0
        return p + scale * state.vectors[kind][index].values + offset

    def _handle_offset(self, kind: str, index: int, state: State) -> np.ndarray:
        """Where a handle sits from its arrow's tip: nowhere else, except for a vector too
        short to see, whose handle would sit on the point and its label; it goes below and
        to the left of the point instead (the labels prefer above and to the right). Fixed
        while the handle is held, so that the drag maps back to one vector."""
        assert self.scales is not None
        if kind == "points" or kind not in state.vectors:
            return np.zeros(3)
        scale = self.scales.acceleration if kind == "accelerations" else self.scales.vector
        # Too short to see: the threshold below which _arrow draws nothing (a vector that is
        # drawn keeps its handle at its tip, where a student looks for it).
        x, y, z = state.vectors[kind][index].values.tolist()
        if abs(scale) * math.hypot(x, y, z) >= 1e-4 * self.scales.size:
            return np.zeros(3)
        if self.projection is not None:
            away = -(self.projection.right + 0.6 * self.projection.up)
        else:
            away = np.array([-1.0, 0.0, -0.6])
        return 0.12 * self.scales.size * away / np.linalg.norm(away)

    def value_from_gizmo(self, kind: str, index: int, position: np.ndarray,
                         state: State) -> np.ndarray:
        """Inverse of :meth:`gizmo_position`: the vector a handle at ``position`` means."""
        assert self.scales is not None
        if kind == "points":
            return np.asarray(position, float).copy()
        p = state.vectors["points"][index].values
        scale = self.scales.acceleration if kind == "accelerations" else self.scales.vector
        offset = self._gizmo_offset[index] if index < len(self._gizmo_offset) else 0.0
        return (np.asarray(position, float) - offset - p) / scale

    # ---- per event -----------------------------------------------------------------------

    def _arrow(self, batch: ArrowBatch, start: np.ndarray, vec: np.ndarray | None,
               scale: float, color: Color, visible: bool = True) -> np.ndarray | None:
        """Add the arrow from ``start`` along scale·vec to ``batch``; returns its tip, or None
        (nothing drawn) if it is hidden or too short to see."""
        assert self.scales is not None
        if vec is None or not visible:
            return None
        start = np.asarray(start, float)
        end = start + scale * np.asarray(vec, float)
        dx, dy, dz = (end - start).tolist()
        length = math.hypot(dx, dy, dz)
        if not math.isfinite(length) or length < 1e-4 * self.scales.size:
            return None
        batch.add(start, end, shade(color))
        return end

    def update(self, frame: Frame) -> int:
        """Show ``frame``: say what every node shows, lay the labels out, send what differs
        from what the browser has (the held handle is left alone). Returns the number of
        property changes sent."""
        assert self.scales is not None
        sc = self.scales
        results = frame.results
        state = results.state
        a, w = results.analysis, results.wrench
        show_accelerations = frame.show_accelerations
        solve = frame.solve
        self._elements = None if solve is None else solve.elements
        self._carry = frame.dragging is not None
        pts = state.points()
        L = sc.size
        off = np.array([0.025, 0.0, 0.025]) * L
        for batch in (self.arrows, self.acc_arrows, self.big_arrows):
            batch.clear()

        # Which pairs disagree (velocities; for a wrench, moments).
        comp = a.velocity if a is not None else (w.compatibility if w is not None else None)
        bad_pairs = {(pc.i, pc.j) for pc in comp.mismatched_pairs} if comp is not None else set()
        if not self._on("pair_checks"):
            bad_pairs = set()  # Solve mode: the verdict would answer a part
        bad_points = {k for pair in bad_pairs for k in pair}
        acc_bad_pairs: set[tuple[int, int]] = set()
        if (a is not None and a.acceleration is not None and show_accelerations
                and self._on("pair_checks")):
            acc_bad_pairs = {(pc.i, pc.j) for pc in a.acceleration.mismatched_pairs}
        acc_bad_points = {k for pair in acc_bad_pairs for k in pair}

        main = "moments" if state.wrench else "velocities"
        self._vector_tips: dict[Node, np.ndarray] = {}
        vecs = state.array(main)
        accs = state.array("accelerations")
        for i in range(state.n):
            p = pts[i]
            self.point_nodes[i].show(position=vec3(p))
            self.point_labels[i].show(position=vec3(p + off))
            given = solve is None or solve.shows(main, i)
            tip = self._arrow(self.arrows, p, None if vecs is None or not given else vecs[i],
                              sc.vector, VERMILLION if i in bad_points else BLUE)
            self._name_tip(self.vector_labels[i], tip)
            acc_given = solve is None or solve.shows("accelerations", i)
            tip = self._arrow(self.acc_arrows, p, None if accs is None else accs[i],
                              sc.acceleration, VERMILLION if i in acc_bad_points else SKY,
                              visible=show_accelerations and accs is not None and acc_given)
            self._name_tip(self.acc_labels[i], tip)
        self._vector_ends = self.arrows.ends()  # before the ISA's arrows join the batch

        dash_sets = []
        centre: np.ndarray | None = None  # the dashes are set toward it
        for (i, j), label in self.pair_labels.items():
            if (i, j) in bad_pairs or (i, j) in acc_bad_pairs:
                if centre is None:
                    centre = pts.mean(axis=0)
                dash_sets.append(dashes(*beside(pts[i], pts[j], centre, self._pair_gap)))
                what = "disagree" if (i, j) in bad_pairs else "accelerations disagree"
                label.show(text=f"✖ {state.labels[i]}–{state.labels[j]} {what}",
                           position=vec3(0.5 * (pts[i] + pts[j]) + np.array([0, 0, 0.04 * L])))
            else:
                label.hide()
        if dash_sets:
            self.pair_lines.show(points=np.concatenate(dash_sets).astype(np.float32))
        else:
            self.pair_lines.hide()

        self._hide_results()
        if solve is not None and not solve.elements:
            self.centroid.hide()
            self.centroid_label.hide()
        elif a is not None:
            self._update_motion(a, show_accelerations)
        elif w is not None:
            self._update_wrench(w, pts)
        elif solve is None:
            self.verdict.show(text="⚠ " + (results.error or "no result"))

        fixed = state.fixed_point
        if fixed is not None:
            self.fixed_marker.show(position=vec3(fixed))
            self.fixed_label.show(position=vec3(fixed - off))
        else:
            self.fixed_marker.hide()
            self.fixed_label.hide()
        kind = frame.drag_mode if frame.drag_mode in state.vectors else "points"
        handles = self.show_handles and not self.handles_suspended
        wheres: list[Vec3] = []
        for i in range(len(self.gizmos)):
            if i != frame.dragging:  # the held one keeps its offset: the drag maps back
                self._gizmo_offset[i] = self._handle_offset(kind, i, state)
            wheres.append(vec3(self.gizmo_position(kind, i, state)))
        self._place_labels(results, pts, tuple(wheres) if handles else ())

        changes = (sum(node.commit() for node in self._nodes) + self.world_label.commit()
                   + sum(leader.commit() for leader in self._leader_of.values()))
        if handles != self._handles_sent:
            for gizmo in self.gizmos:
                gizmo.visible = handles
            self._handles_sent = handles
            changes += len(self.gizmos)
        for i, (gizmo, where) in enumerate(zip(self.gizmos, wheres)):
            if i == frame.dragging:
                self._gizmo_sent[i] = None  # the browser moves it: re-place it afterwards
                continue
            if where != self._gizmo_sent[i]:
                gizmo.position = where
                self._gizmo_sent[i] = where
                changes += 1
        return changes

    # ---- label layout (drawing geometry only) --------------------------------------------

    def _size(self, node: Node) -> tuple[float, float]:
        return label_size(node.text, node.scale)

    def _place_labels(self, results: Results, pts: np.ndarray,
                      handles: tuple[Vec3, ...] = ()) -> None:
        """Lay the shown labels out so that they do not cover one another and stay on screen,
        as the camera sees them (:func:`scenes.labels.layout_labels`), nor the drag handles
        shown at ``handles``, and the headline under the drawing. Layout only: it moves
        labels, never results. Its inputs are frozen values: when they equal the last ones,
        the last layout is reused."""
        if self.projection is None or self.scales is None:
            return
        sc = self.scales
        movable: list[tuple[Node, Label]] = []

        def want(node: Node, where: Any, first: tuple[int, int], *,
                 also: tuple[Vec3, ...] = (), marker: bool = True) -> None:
            if where is not None and node.shown:
                movable.append((node, Label(vec3(where), self._size(node), first, also,
                                            marker)))

        a, w = results.analysis, results.wrench
        # In order of importance: earlier labels get the better spots.
        for i, label in enumerate(self.point_labels):
            want(label, pts[i], (1, 1))
        for _, label, where in self.marks:
            want(label, where, (1, 1))
        want(self.centroid_label, self.centroid.position, (-1, -1))
        for label, tip in self._tips.items():
            want(label, tip, (1, 1))
        point = None
        if a is not None and a.screw_axis is not None:
            point = a.screw_axis.point
        elif w is not None and w.line_point is not None:
            point = w.line_point
        want(self.axis_point_label, point, (-1, 1))
        if self.fixed_label.shown and results.state.fixed_point is not None:
            want(self.fixed_label, results.state.fixed_point, (1, -1))
        if self.min_label.shown:
            want(self.min_label, self._min_at, (1, -1))
        for label, tip in self._vector_tips.items():
            want(label, tip, (1, -1))
        if self.axis_label.shown and self._axis_spots:
            first = (-1, 1) if self.axis_label.anchor == "bottom-right" else (1, 1)
            want(self.axis_label, self._axis_spots[0], first, also=self._axis_spots[1:],
                 marker=False)
        for (i, j), label in self.pair_labels.items():
            want(label, 0.5 * (pts[i] + pts[j]), (1, 1), marker=False)
        want(self.world_label, (0.0, 0.0, 0.0), (-1, -1))

        # The headline: under the drawing (points, body box, arrow tips), else above it.
        headline = None
        if self.verdict.shown:
            corners = tuple((float(x), float(y), float(z)) for x in (sc.low[0], sc.high[0])
                            for y in (sc.low[1], sc.high[1]) for z in (sc.low[2], sc.high[2]))
            content = corners + tuple(vec3(p) for p in pts) + tuple(
                vec3(p) for p in self._vector_ends)
            headline = Headline(self._size(self.verdict), content, corners, vec3(sc.center))

        nodes = tuple(node for node, _ in movable)
        labels = tuple(label for _, label in movable)
        self._layout_input = (nodes, labels, headline, handles, self._arrow_lines())
        self._apply_layout()

    def _arrow_lines(self) -> tuple[FixedSegment, ...]:
        """Every arrow drawn, as its shaft and its head (as wide as they are drawn), for the
        labels to keep clear of: a label on another thing's arrow reads as that arrow's
        name, and one on its own arrowhead hides where the arrow points."""
        lines = []
        for batch, style in self._arrow_batches:
            head, shaft, head_r = style["head_length"], style["shaft_radius"], style["head_radius"]
            for start, end in batch.segments():
                sx, sy, sz = start.tolist()
                ex, ey, ez = end.tolist()
                length = math.hypot(ex - sx, ey - sy, ez - sz)
                if length <= 0.0:
                    continue
                f = max(0.0, 1.0 - head / length)  # where the head begins
                neck = (sx + f * (ex - sx), sy + f * (ey - sy), sz + f * (ez - sz))
                if f > 0.0:
                    lines.append(FixedSegment((sx, sy, sz), neck, shaft))
                lines.append(FixedSegment(neck, (ex, ey, ez), head_r))
        return tuple(lines)

    def _handle_obstacles(self, handles: tuple[Vec3, ...]) -> tuple[FixedSegment, ...]:
        """The three axis arrows of each drag handle at ``handles`` (viser's translation
        gizmo: an arrow along +x, +y and +z, ``gizmo_scale`` long), as bands for the label
        layout to keep clear of: on a projector the handles are large, and a label under
        one cannot be read."""
        if not handles or self.scales is None:
            return ()
        key = (handles, self.scales.size, self.present)
        if key == self._obstacles_key:  # a camera move: the same arrows
            return self._obstacles
        reach = gizmo_scale(self.scales.size, self.present)
        half = 0.5 * HANDLE_OBSTACLE_PX * (PRESENT_THICKNESS if self.present else 1.0)
        near, out = HANDLE_OBSTACLE_FROM * reach, []
        for x, y, z in handles:
            out += [FixedSegment((x + near, y, z), (x + reach, y, z), half_px=half),
                    FixedSegment((x, y + near, z), (x, y + reach, z), half_px=half),
                    FixedSegment((x, y, z + near), (x, y, z + reach), half_px=half)]
        self._obstacles_key, self._obstacles = key, tuple(out)
        return self._obstacles

    def _apply_layout(self) -> None:
        """Lay out the last update's labels for the current camera and say where each goes
        (hidden when what it names is off screen); a label whose new spot is within
        ``MOVED_PX`` of where it is drawn now keeps its position (nothing to send)."""
        if self._layout_input is None or self.projection is None:
            return
        nodes, labels, headline, handles, arrows = self._layout_input
        key = (labels, headline, self.viewport, handles, arrows)
        fresh = False  # laid out anew (else carried along, or the last layout as it is)
        if (key != self._layout_key or self._layout is None
                or self._layout_projection is not self.projection):
            carried = None
            now = time.monotonic()
            if (self._carry and self._layout is not None
                    and self._layout_projection is self.projection
                    and now - self._layout_time < DRAG_LAYOUT_INTERVAL
                    and self._layout_key is not None and self._layout_key[2] == key[2]
                    and _same_size(self._layout_key[1], headline)):
                carried = carry_layout(self._layout, self._layout_key[0], labels,
                                       self.projection, self.viewport)
            if carried is None:
                carried = layout_labels(labels, self.projection, self.viewport,
                                        lines=self._handle_obstacles(handles) + arrows,
                                        headline=headline)
                self._layout_time = now
                fresh = True
            self._layout = carried
            self._layout_key = key
            self._layout_projection = self.projection
        layout = self._layout
        if headline is not None:
            if layout.headline is not None:
                self.verdict.show(anchor="center-center", position=layout.headline)
            else:
                self.verdict.hide()
        memo = self._leader_memo
        if memo is None or memo[0] is not self.projection or memo[1] != self.viewport:
            memo = (self.projection, self.viewport, {})
        known: dict[tuple[Label, Box], Any] = memo[2]
        kept: dict[tuple[Label, Box], Any] = {}
        placed: set[Node] = set()
        for node, label, position, box in zip(nodes, labels, layout.labels, layout.boxes):
            if position is None or box is None:
                node.hide()
                continue
            node.show(anchor="center-center")
            now = node.drawn("position")  # where the browser draws it (not the anchor's
            if now is not None and now != position:  # spot an update has just set)
                seen = self.projection.to_screen(now)
                cx, cy = 0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])
                if seen is not None and abs(seen[0] - cx) <= MOVED_PX and abs(
                        seen[1] - cy) <= MOVED_PX:
                    position = now
            node.set(position=position)
            if not fresh:  # its leader, a child of its node, moved with it: kept as it is
                placed.add(node)
                continue
            spot = (label, box)  # the same label in the same box: the same leader, if any
            seg = known.get(spot, _UNKNOWN)  # one hash of a Label: its fields, each time
            if seg is _UNKNOWN:
                seg = self._leader(label, box)
            kept[spot] = seg
            if seg is not None:
                self._show_leader(node, seg, position)
                placed.add(node)
        if fresh:
            self._leader_memo = (memo[0], memo[1], kept)  # this update's labels only
        for node, leader in self._leader_of.items():
            if node not in placed:
                leader.hide()

    def _leader_node(self, label: Node) -> Node | None:
        """The leader line of ``label`` (made the first time it needs one): a child of the
        label's node, so that it moves with the label."""
        leader = self._leader_of.get(label)
        if leader is None and label.name is not None:
            leader = Node(Maker(self.scene.add_line_segments, f"{label.name}/leader",
                                self._leader_style), assign=fastprops.assign)
            leader.set(colors=LEADER)
            self._leader_of[label] = leader
        return leader

    def _show_leader(self, label: Node, seg: tuple[Vec3, Vec3, float], at: Vec3) -> None:
        """Show ``label``'s leader from ``seg[0]`` to ``seg[1]`` (world points), the label
        drawn at ``at``: as points relative to the label, unchanged (nothing sent) while they
        are within ``seg[2]`` (``LEADER_MOVED_PX`` on screen) of the ones drawn. (Between
        full layouts, a drag carries labels along with what they name, and their leaders,
        children of their nodes, with them: they are not worked out again.)"""
        leader = self._leader_node(label)
        if leader is None:
            return
        (sx, sy, sz), (ex, ey, ez), tol = seg
        ax, ay, az = at
        rel = (sx - ax, sy - ay, sz - az, ex - ax, ey - ay, ez - az)
        drawn = leader.get("points")
        if drawn is not None and max(abs(a - b) for a, b in zip(drawn.ravel().tolist(),
                                                                 rel)) <= tol:
            leader.show()
        else:
            leader.show(points=np.array(rel, dtype=np.float32).reshape(1, 2, 3))

    def _remove(self, node: Node) -> None:
        """Remove ``node`` from the browser, its leader line first (a node takes its
        children with it: the leader's handle would be left removed under it)."""
        leader = self._leader_of.pop(node, None)
        if leader is not None:
            leader.remove()
        node.remove()

    def _drop_leaders(self) -> None:
        """Remove every leader line from the browser (before their labels: removing a label
        removes its children with it)."""
        for leader in self._leader_of.values():
            leader.remove()
        self._leader_of = {}
        self._leader_memo = None

    def _leader(self, label: Label, box: Box) -> tuple[Vec3, Vec3, float] | None:
        """The leader line from ``label``'s first anchor on screen to its box (world points,
        and how far in the world its ends may move unsent), or None (no anchor on screen, or
        the box within ``LEADER_PX`` of it)."""
        assert self.projection is not None
        for point in (label.anchor, *label.also):
            px = self.projection.to_screen(point)
            if px is not None and self.viewport.shows(px[0], px[1]):
                break
        else:
            return None
        nx = min(max(px[0], box[0]), box[2])
        ny = min(max(px[1], box[1]), box[3])
        d = math.hypot(nx - px[0], ny - px[1])
        if d <= LEADER_PX:
            return None
        start = 4.0 / d  # from 4 px off the anchor (its marker stays clear)
        sx, sy = px[0] + start * (nx - px[0]), px[1] + start * (ny - px[1])
        # The world length of LEADER_MOVED_PX at the anchor's depth (what ends may move by).
        unit = math.dist(self.projection.to_world(0.0, 0.0, px[2]),
                         self.projection.to_world(LEADER_MOVED_PX, 0.0, px[2]))
        return (self.projection.to_world(sx, sy, px[2]), self.projection.to_world(nx, ny, px[2]),
                unit)

    def follow_camera(self, position: Sequence[float], wxyz: Sequence[float], fov: float,
                      width: float, height: float) -> int:
        """The client's camera moved (orbit, zoom, pan) or its viewport was resized: lay the
        labels out again as it sees them and send the labels that moved. Returns the number
        of property changes sent (0 when the camera is the one already laid out for)."""
        if self.scales is None or self._layout_input is None:
            return 0
        if not (width > 0 and height > 0 and fov > 0):
            return 0
        screen = self._screen_of(float(width), float(height))
        viewport = Viewport(screen.width, screen.height, right_limit=screen.right_limit)
        try:
            projection = Projection.from_camera(position, wxyz, fov, viewport,
                                                near=1e-6 * self.scales.size)
        except ValueError:
            return 0
        size = self.scales.size
        if self.projection is not None and _same_pose(projection, self.projection, size):
            self._stale = []  # the browser has the camera laid out for
        elif any(_same_pose(projection, old, size) for old in self._stale):
            # A camera the server has replaced, reported late: keep the new one (at the
            # reported viewport size).
            assert self.projection is not None
            projection = dataclasses.replace(self.projection,
                                             half_height_px=0.5 * viewport.height)
        else:
            self._stale = []  # the student's own camera (an orbit, a zoom)
        if (self.projection is not None and viewport == self.viewport
                and _same_camera(projection, self.projection)):
            return 0
        # The camera is never moved from here (an opening camera refitted when the browser
        # reported its viewport is suspected of the browser-vs-computed camera offsets seen
        # in CI's pixel tests, and is off): the labels follow the camera the browser has.
        self.projection, self.viewport = projection, viewport
        self._apply_layout()
        nodes, _, headline, _, _ = self._layout_input
        changes = sum(node.commit() for node in nodes)
        changes += sum(leader.commit() for leader in self._leader_of.values())
        if headline is not None:
            changes += self.verdict.commit()
        return changes

    # ---- results -------------------------------------------------------------------------

    def _name_tip(self, label: Node, tip: np.ndarray | None) -> None:
        """A data arrow's name at its tip (hidden with the arrow)."""
        if tip is None:
            label.hide()
        else:
            label.show(position=vec3(tip))
            self._vector_tips[label] = tip

    def _hide_results(self) -> None:
        """Start from nothing of the results shown (what is shown is then said anew; only
        the differences are sent)."""
        for node in (self.omega_label, self.omega_dot_label, self.axis_solid, self.axis_dashed,
                     self.axis_label, self.axis_point, self.axis_point_label,
                     self.axis_velocity_label, self.min_segment, self.min_marker,
                     self.min_label, self.verdict):
            node.hide()
        self._tips: dict[Node, np.ndarray] = {}
        self._min_at: np.ndarray | None = None
        self._axis_spots: tuple[Vec3, ...] = ()

    def _labelled_arrow(self, batch: ArrowBatch, label: Node, start: np.ndarray,
                        vec: np.ndarray | None, scale: float, color: Color,
                        visible: bool = True, **label_props: Any) -> None:
        tip = self._arrow(batch, start, vec, scale, color, visible)
        if tip is not None:
            label.show(position=vec3(tip), **label_props)
            self._tips[label] = tip

    def _axis(self, point: np.ndarray, direction: np.ndarray, fit: bool, anchor: np.ndarray,
              label: str) -> np.ndarray:
        """Draw the long line through ``point`` along ``direction``; return the drawn spot
        nearest ``anchor`` (where the direction arrow goes)."""
        assert self.scales is not None and self.projection is not None
        L = self.scales.size
        e = np.asarray(direction, float)
        q = point + float(np.dot(anchor - point, e)) * e  # foot of anchor on the line
        # The line from q − 1.6 L e to q + 1.6 L e: moved by its pose (a few numbers), its
        # 40 dashes are not sent again.
        (self.axis_dashed if fit else self.axis_solid).show(position=vec3(q),
                                                            wxyz=rotation_from_x(e))
        self._arrow(self.arrows, q + 0.75 * L * e, e, 0.2 * L, PURPLE if fit else ORANGE)
        # The label goes on the end of the line that is on the left of the screen, away
        # from the body and from the control panel on the right.
        side = -1.0 if float(np.dot(e, self.projection.right)) > 0 else 1.0
        self.axis_label.show(text=label, anchor="bottom-right" if side < 0 else "bottom-left",
                             position=vec3(q + side * 0.95 * L * e))
        # Where the layout may put it: that end of the line, else spots nearer the body, or
        # the other end (after an orbit or a zoom the first may be off screen).
        self._axis_spots = tuple(vec3(q + f * L * e) for f in (
            side * 0.95, side * 0.6, -side * 0.95, -side * 0.6, side * 0.3))
        return q

    def _update_motion(self, a: Analysis, show_acc: bool) -> None:
        sc = self.scales
        assert sc is not None
        L = sc.size
        c = a.centroid
        self.centroid.show(position=vec3(c))
        self.centroid_label.show(position=vec3(c - np.array([0.02, 0, 0.02]) * L))
        fit = bool(a.omega_is_fit)
        color = PURPLE if fit else ORANGE
        self._labelled_arrow(self.big_arrows, self.omega_label, c, a.omega, sc.angular, color,
                             visible=self._on("omega"), text="ω (fit)" if fit else "ω")
        self._labelled_arrow(self.big_arrows, self.omega_dot_label, c, a.omega_dot,
                             sc.angular_acc, SKY, visible=show_acc and self._on("omega_dot"))

        axis = a.screw_axis
        if axis is not None and self._on("screw_axis"):
            label = "ISA and ω: best rigid fit (least squares)" if fit else "ISA"
            q = self._axis(axis.point, axis.direction, fit, c, label)
            self.axis_point.show(position=vec3(axis.point), color=shade(color))
            self.axis_point_label.show(
                position=vec3(axis.point + np.array([-0.015, 0, 0.015]) * L))
            self._labelled_arrow(self.arrows, self.axis_velocity_label, q, axis.axis_velocity,
                                 sc.vector, GREEN)
            if self.axis_velocity_label in self._tips:
                self.axis_velocity_label.set(position=vec3(
                    self._tips[self.axis_velocity_label] + np.array([0.02, 0, 0]) * L))

        ms = a.min_speed_set
        if ms is not None and axis is not None and self._on("min_speed_set"):
            pts = np.asarray(ms.points, float)
            if ms.kind in ("segment_on_axis", "segment_near_axis") and len(pts) == 2:
                segs = np.asarray(ms.segments, float)
                if segs.ndim != 3 or len(segs) == 0:
                    segs = pts[None]
                self.min_segment.show(points=segs.astype(np.float32))
                where = segs.reshape(-1, 3).mean(axis=0)
                label_at = pts.mean(axis=0)
            else:
                self.min_marker.show(position=vec3(pts[0]))
                where = label_at = pts[0]
            self.min_label.show(position=vec3(label_at + np.array([0.03, 0, -0.03]) * L))
            self._min_at = where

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

    def _on(self, element: str) -> bool:
        """Whether the scene element is switched on (always in Explore)."""
        return self._elements is None or element in self._elements

    def _headline(self, text: str) -> None:
        if text and self._on("pair_checks"):
            self.verdict.show(text=text)
        else:
            self.verdict.hide()

    def _update_wrench(self, w: WrenchAnalysis, pts: np.ndarray) -> None:
        sc = self.scales
        assert sc is not None
        L = sc.size
        c = pts.mean(axis=0)  # drawing anchor only
        self.centroid.show(position=vec3(c))
        self.centroid_label.show(position=vec3(c - np.array([0.02, 0, 0.02]) * L))
        fit = not w.compatible
        color = PURPLE if fit else ORANGE
        if w.line_point is None or w.line_direction is None or not self._on("line_of_action"):
            self._labelled_arrow(self.big_arrows, self.omega_label, c, w.force, sc.angular,
                                 color, visible=self._on("force"), text="f")
        else:
            label = ("line of action — best fit (least squares)" if fit
                     else "line of action (least moment)")
            q = self._axis(w.line_point, w.line_direction, fit, c, label)
            self._labelled_arrow(self.big_arrows, self.omega_label, q, w.force, sc.angular,
                                 color, visible=self._on("force"),
                                 text="f" + (" — best fit" if fit else ""))
            self.axis_point.show(position=vec3(w.line_point), color=shade(color))
            self.axis_point_label.show(
                text="P₀′", position=vec3(w.line_point + np.array([0.02, 0, -0.02]) * L))
            self._labelled_arrow(self.arrows, self.axis_velocity_label, q, w.min_moment,
                                 sc.vector, GREEN, text="least moment")
            if self.axis_velocity_label in self._tips:
                self.axis_velocity_label.set(position=vec3(
                    self._tips[self.axis_velocity_label] + np.array([0.02, 0, 0]) * L))
        if not w.compatibility.compatible:
            self._headline("✖ moments incompatible with one wrench — best fit shown")
        elif w.force is None:
            self._headline("⚠ points collinear: the force is not determined")
        else:
            self._headline("")
