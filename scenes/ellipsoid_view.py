"""J's ellipsoid in the scene (Exercise 8.9): one translucent mesh node, moved and scaled in
place. Drawing only: the ellipsoid comes computed (:class:`kinematics.proofs.InertiaEllipsoid`).

The mesh is a unit sphere sent once; a new ellipsoid (a drag, a frame of the motion) changes
only the node's position, orientation and per-axis scale, and only those that differ from
what was sent.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh
import viser.transforms as vtf

from kinematics.proofs import InertiaEllipsoid
from scenes.drawing import shade

if TYPE_CHECKING:
    import viser

COLOR = (240, 228, 66)
"""Okabe–Ito yellow, a colour no other element uses (the panel names it: "J's ellipsoid")."""
OPACITY = 0.3
_SPHERE = trimesh.creation.icosphere(subdivisions=3, radius=1.0)


class EllipsoidView:
    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._handle: Any = None
        self._sent: tuple[Any, Any, Any] | None = None
        self.updates = 0

    @property
    def shown(self) -> bool:
        return self._handle is not None and bool(self._handle.visible)

    def show(self, ellipsoid: InertiaEllipsoid) -> None:
        cx, cy, cz = (float(x) for x in ellipsoid.center)
        qw, qx, qy, qz = (float(x) for x in vtf.SO3.from_matrix(ellipsoid.rotation).wxyz)
        sx, sy, sz = (float(x) for x in ellipsoid.semi_axes)
        position, wxyz, scale = (cx, cy, cz), (qw, qx, qy, qz), (sx, sy, sz)
        if self._handle is None:
            self._handle = self.scene.add_mesh_simple(
                "/inertia_ellipsoid", np.asarray(_SPHERE.vertices, np.float32),
                np.asarray(_SPHERE.faces, np.uint32), color=shade(COLOR), opacity=OPACITY,
                flat_shading=False, side="double", cast_shadow=False, receive_shadow=False,
                position=position, wxyz=wxyz, scale=scale)
            self._sent = (position, wxyz, scale)
            self.updates += 1
            return
        old = self._sent
        if not self._handle.visible:
            self._handle.visible = True
        if old is None or old[0] != position:
            self._handle.position = position
        if old is None or old[1] != wxyz:
            self._handle.wxyz = wxyz
        if old is None or old[2] != scale:
            self._handle.scale = scale
        if old != (position, wxyz, scale):
            self.updates += 1
        self._sent = (position, wxyz, scale)

    def hide(self) -> None:
        if self._handle is not None and self._handle.visible:
            self._handle.visible = False

    def remove(self) -> None:
        if self._handle is not None:
            try:
                self._handle.remove()
            except Exception:  # noqa: BLE001 - already gone
                pass
        self._handle = self._sent = None
