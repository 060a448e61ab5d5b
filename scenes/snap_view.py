"""What a snap to the nearest rigid motion moved, in the scene: each old arrow as a thin grey
ghost, and a dashed purple line from its old tip to its new one (the distance it moved).

Sent once when the snap is made, removed when the data change again. Drawing only: the old
and new vectors come from the session, their scale from the view.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from scenes.drawing import GREY, PURPLE, dashes

if TYPE_CHECKING:
    import viser


class SnapView:
    """The ghosts of one snap (created by :meth:`show`, gone after :meth:`hide`)."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._generation = 0
        self._handles: list[Any] = []

    @property
    def shown(self) -> bool:
        return bool(self._handles)

    def show(self, points: np.ndarray, moves: list[tuple[np.ndarray, np.ndarray, float]],
             size: float, thickness: float = 1.0) -> None:
        """``moves``: per kind of vector, (old, new, drawing scale) arrays (n, 3)."""
        self.hide()
        self._generation += 1
        root = f"/snap{self._generation}"
        ghosts, shifts = [], []
        for old, new, scale in moves:
            for p, a, b in zip(points, old, new, strict=True):
                tip_old, tip_new = p + scale * a, p + scale * b
                ghosts.append([p, tip_old])
                if np.linalg.norm(tip_new - tip_old) > 1e-6 * size:
                    shifts.append(dashes(tip_old, tip_new))
        if ghosts:
            self._handles.append(self.scene.add_line_segments(
                f"{root}_ghosts", np.asarray(ghosts, dtype=np.float32), GREY,
                thickness=0.004 * thickness * size))
        if shifts:
            self._handles.append(self.scene.add_line_segments(
                f"{root}_shifts", np.concatenate(shifts).astype(np.float32), PURPLE,
                thickness=0.005 * thickness * size))

    def hide(self) -> None:
        for handle in self._handles:
            try:
                handle.remove()
            except Exception:  # noqa: BLE001 - already gone (the client left)
                pass
        self._handles = []
