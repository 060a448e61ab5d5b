"""The playing motion in the scene: a moving copy of the body, the points' paths, the axis.

The instantaneous figure (arrows, ω, the screw axis at t = 0) stays where it is; a translucent
copy of the body with its points moves along the loop of :class:`scenes.player.Track`. Its
nodes sit under one frame, so a frame of the animation is one pose message (two properties of
that frame), plus the axis line when the axis moves. The paths of the points over the loop are
sent once, when playing starts.

Drawing only: the poses come precomputed from the track.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import viser.transforms as vtf

from scenes import fastprops
from scenes.drawing import BODY, GREY, ORANGE, shade
from scenes.player import Track

if TYPE_CHECKING:
    import trimesh
    import viser

GHOST_OPACITY = 0.45


class MotionView:
    """The animation's nodes of one client (created by :meth:`show`, gone after :meth:`hide`)."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._generation = 0
        self._frame: Any = None
        self._paths: Any = None
        self._axis: Any = None
        self._track: Track | None = None
        self._wxyz: np.ndarray | None = None
        self._shown = -1
        self._size = 1.0
        self._thickness = 1.0
        self.frames_sent = 0

    @property
    def shown(self) -> bool:
        return self._frame is not None

    def show(self, track: Track, points: np.ndarray, mesh: trimesh.Trimesh | None,
             size: float, *, paths: bool, thickness: float = 1.0) -> None:
        """Create the moving copy at the loop's start (and the paths if ``paths``)."""
        self.hide()
        self._size = size
        self._thickness = thickness
        self._generation += 1
        root = f"/motion{self._generation}"
        self._track = track
        self._wxyz = np.asarray(vtf.SO3.from_matrix(track.rotations).wxyz, dtype=float)
        self._frame = self.scene.add_frame(root, show_axes=False)
        if mesh is not None:
            self.scene.add_mesh_simple(
                f"{root}/body", np.asarray(mesh.vertices, dtype=np.float32),
                np.asarray(mesh.faces, dtype=np.uint32), color=shade(BODY),
                opacity=GHOST_OPACITY, side="double", flat_shading=True, cast_shadow=False,
                receive_shadow=False)
        pts = np.asarray(points, dtype=np.float32)
        n = len(pts)
        if n >= 2:  # the points joined in order (a closed polygon): the body's "shape"
            loop = np.stack([pts, np.roll(pts, -1, axis=0)], axis=1)[: n if n > 2 else 1]
            self.scene.add_line_segments(f"{root}/edges", loop, GREY,
                                         thickness=0.004 * thickness * size)
        self.scene.add_point_cloud(f"{root}/points", pts, colors=GREY,
                                   point_size=0.024 * size, point_shape="circle",
                                   precision="float32")
        self._paths = None
        self.set_paths(paths)
        self._axis = None
        if track.varying:
            self._axis = self.scene.add_line_segments(
                f"/motion_axis{self._generation}", self._axis_segment(0, size), ORANGE,
                thickness=0.005 * thickness * size)
        self._shown = -1
        self.move(0)

    def set_paths(self, on: bool) -> None:
        """The paths of the points over one loop, shown or not."""
        if self._track is None:
            return
        if on and self._paths is None:
            p = self._track.paths.astype(np.float32)            # (S, n, 3)
            segments = np.stack([p[:-1], p[1:]], axis=2)         # (S-1, n, 2, 3)
            self._paths = self.scene.add_line_segments(
                f"/motion_paths{self._generation}", segments.reshape(-1, 2, 3), GREY,
                thickness=0.0025 * self._thickness * self._size)
        elif not on and self._paths is not None:
            self._paths.remove()
            self._paths = None

    def _axis_segment(self, i: int, size: float) -> np.ndarray:
        assert self._track is not None
        tr = self._track
        if not tr.turning[i]:
            return np.zeros((1, 2, 3), dtype=np.float32)
        # The part of the axis near the body: centred on the axis point nearest the centroid.
        centre = tr.paths[i].mean(axis=0)
        e = tr.axis_directions[i]
        foot = tr.axis_points[i] + float((centre - tr.axis_points[i]) @ e) * e
        half = 1.5 * size * e
        return np.array([[foot - half, foot + half]], dtype=np.float32)

    def move(self, i: int) -> bool:
        """Show instant ``i`` of the loop; False if it is already shown (nothing sent)."""
        if self._frame is None or self._track is None or self._wxyz is None or i == self._shown:
            return False
        fastprops.assign(self._frame, "wxyz", self._wxyz[i])
        fastprops.assign(self._frame, "position", self._track.translations[i])
        if self._axis is not None:
            fastprops.assign(self._axis, "points", self._axis_segment(i, self._size))
        self._shown = i
        self.frames_sent += 1
        return True

    def hide(self) -> None:
        """Remove the animation's nodes."""
        for handle in (self._frame, self._paths, self._axis):
            if handle is not None:
                try:
                    handle.remove()
                except Exception:  # noqa: BLE001 - already gone (the client left)
                    pass
        self._frame = self._paths = self._axis = None
        self._track = self._wxyz = None
        self._shown = -1
