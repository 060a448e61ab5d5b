"""The noise study in the scene: the tips of the ω estimated in the noisy trials, a cloud of
points around the tip of the noise-free ω arrow. Drawing only: the estimates come from the
session (:func:`kinematics.noise.noise_study`), the arrow's scale from the view.

One point-cloud node, created when first shown and updated in place (its points and its
position), hidden when the study is off.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from scenes.drawing import PURPLE

if TYPE_CHECKING:
    import viser

CLOUD_POINTS = 2000
"""Trials drawn in the scene (the statistics use all of them): 12 KB per update."""


class NoiseCloud:
    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._handle: Any = None
        self._generation = 0
        self._size: float | None = None
        self.shown = False

    def show(self, tip: np.ndarray, deviations: np.ndarray, size: float) -> None:
        """``deviations`` (k, 3): the scaled ω_k − ω drawn around ``tip``; ``size``: the
        figure's size (the points' size follows it)."""
        pts = np.asarray(deviations[:CLOUD_POINTS], dtype=np.float16)
        position = (float(tip[0]), float(tip[1]), float(tip[2]))
        if self._handle is None or self._size != size:
            self.remove()
            self._generation += 1
            self._handle = self.scene.add_point_cloud(
                f"/noise_cloud{self._generation}", pts, PURPLE, point_size=0.005 * size,
                point_shape="circle", position=position)
            self._size = size
        else:
            self._handle.points = pts
            self._handle.position = position
            if not self.shown:
                self._handle.visible = True
        self.shown = True

    def hide(self) -> None:
        if self._handle is not None and self.shown:
            self._handle.visible = False
        self.shown = False

    def remove(self) -> None:
        if self._handle is not None:
            try:
                self._handle.remove()
            except Exception:  # noqa: BLE001 - already gone (the client left)
                pass
        self._handle = None
        self.shown = False
