"""The turned reference frame of the frame-rotation sweep (Exercise 8.12), in the scene: its
axes at the origin, beside the world frame's. Drawing only."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import viser.transforms as vtf

if TYPE_CHECKING:
    import viser


class TurnedFrame:
    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._handle: Any = None
        self._pose: tuple[float, float, float, float] | None = None

    def show(self, axis: np.ndarray, radians: float, size: float) -> None:
        u = np.asarray(axis, float)
        u = u / np.linalg.norm(u)
        w, x, y, z = (float(c) for c in vtf.SO3.exp(u * radians).wxyz)
        wxyz = (w, x, y, z)
        if self._handle is None:
            self._handle = self.scene.add_frame(
                "/turned_frame", axes_length=0.3 * size, axes_radius=0.005 * size,
                origin_radius=0.0, wxyz=wxyz)
        elif wxyz != self._pose:
            self._handle.wxyz = wxyz
        self._pose = wxyz

    def hide(self) -> None:
        if self._handle is not None:
            try:
                self._handle.remove()
            except Exception:  # noqa: BLE001 - already gone
                pass
        self._handle = self._pose = None
