"""Drawing geometry of a preset's scene: colours as rendered, arrow scales, sizes, dashes.

Pure functions of the data (no viser, no kinematics): how long an arrow of a unit velocity is
drawn, which colour a mesh is given to show a palette colour, which of the body's edges are
drawn. :mod:`scenes.view` puts the results into scene nodes; the camera is
:mod:`scenes.camera`; the browser tests use :func:`fit_scales` to find the handles on screen.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypedDict

import numpy as np

from kinematics import vec3

if TYPE_CHECKING:
    import trimesh

    from scenes.state import State

Color = tuple[int, int, int]

# Okabe–Ito palette, as the scene shows it (the legend's swatches are these colours).
BLUE = (0, 114, 178)          # velocities, moments
ORANGE = (221, 149, 24)       # ω, the ISA, the force and its line of action
VERMILLION = (211, 94, 8)     # disagreement (incompatible pairs)
GREEN = (0, 158, 115)         # minimum-speed set / minimum moment
SKY = (86, 180, 233)          # accelerations, ω̇
PURPLE = (204, 121, 167)      # best rigid fit (least squares) style
GREY = (64, 64, 64)           # points
BODY = (150, 170, 190)
BLACK = (0, 0, 0)
"""Okabe–Ito's orange (230, 159, 0) and vermillion (213, 94, 0) cannot be rendered on a mesh
by the browser's tone mapping (it desaturates them): ORANGE and VERMILLION are the nearest
colours it can show (27 and 9 RGB units away), used for the meshes, the lines and the legend
alike, so that what the legend names is what is seen."""

AMBIENT_INTENSITY = 3.83
"""The scene is lit by one ambient light of this intensity (no directional lights, no
environment map): every mesh is drawn flat, in one colour whatever its orientation, so that
the colour on screen is a function of the mesh's colour alone (:func:`rendered`)."""
EXPOSURE = 0.3135 * AMBIENT_INTENSITY
"""The linear factor between a mesh's colour and the light that reaches the tone mapper
(fitted to screenshots of viser 1.1.1 in chromium: 0.3126 at intensity 1, 0.314 at π)."""

_ACES_IN = np.array([[0.59719, 0.35458, 0.04823], [0.07600, 0.90834, 0.01566],
                     [0.02840, 0.13383, 0.83777]])
_ACES_OUT = np.array([[1.60475, -0.53108, -0.07367], [-0.10208, 1.10813, -0.00605],
                      [-0.00327, -0.07276, 1.07602]])


def rendered(base: Color, exposure: float = EXPOSURE) -> Color:
    """The colour a mesh of colour ``base`` shows on screen under the scene's flat light.

    viser hands a mesh's 8-bit colour to three.js as linear values (no sRGB decoding); the
    renderer applies three.js's ACES filmic tone mapping and encodes sRGB. Lines and labels
    are not tone mapped: they show their colour as given.
    """
    x = exposure * np.asarray(base, float) / 255.0 / 0.6
    v = _ACES_IN @ x
    v = (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081)
    lin = np.clip(_ACES_OUT @ v, 0.0, 1.0)
    srgb = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
    r, g, b = (int(round(255 * float(c))) for c in srgb)
    return (r, g, b)


MESH_BASE = {
    BLUE: (0, 32, 82),
    ORANGE: (149, 48, 0),
    VERMILLION: (120, 21, 0),
    GREEN: (0, 59, 31),
    SKY: (3, 79, 255),
    PURPLE: (113, 32, 67),
    GREY: (14, 14, 14),
    BODY: (49, 69, 97),
    BLACK: (0, 0, 0),
}
"""The colour a mesh (arrow, ball, box) is given to show each palette colour: ``rendered(
MESH_BASE[c])`` is within 3 RGB units of ``c`` (solved once with :func:`rendered`, tested)."""


def shade(color: Color) -> Color:
    """The colour a mesh is given so that it shows the palette colour ``color``."""
    return MESH_BASE.get(color, color)


PRESENT_LABELS = 1.8
"""Presentation mode: every scene label this many times its normal size (the smallest,
0.85, becomes 1.53, i.e. 18.4 px: viser draws a label 12 CSS px high per unit of
``font_screen_scale``)."""
LABEL_EM_PX = 12.0
"""Height in CSS px of a scene label at ``font_screen_scale`` 1 (viser 1.1.1)."""
PRESENT_THICKNESS = 1.6
"""Presentation mode: arrows and lines this many times thicker."""
GIZMO_FRACTION = 0.09
"""A drag handle's axis arrows are this fraction of the body size long (normal mode)."""
GIZMO_PRESENT = 1.3
GIZMO_LINE = 2.5
GIZMO_LINE_PRESENT = 4.0


def label_scale(scale: float, present: bool) -> float:
    """The ``font_screen_scale`` of a label of normal scale ``scale``."""
    return scale * PRESENT_LABELS if present else scale


def gizmo_scale(size: float, present: bool) -> float:
    """The ``scale`` of a drag handle for a body of ``size``."""
    return GIZMO_FRACTION * size * (GIZMO_PRESENT if present else 1.0)


class ArrowStyle(TypedDict):
    """The dimensions viser's ``add_arrows`` takes (world units)."""

    shaft_radius: float
    head_radius: float
    head_length: float


def arrow_style(size: float, shaft: float, head: float, length: float) -> ArrowStyle:
    """Arrow dimensions as fractions of the body ``size``."""
    return ArrowStyle(shaft_radius=shaft * size, head_radius=head * size,
                      head_length=length * size)


ARROW_FRACTION = 0.45
"""The longest input vector is drawn this fraction of the body size long."""


def dashes(a: np.ndarray, b: np.ndarray, count: int = 9, duty: float = 0.55) -> np.ndarray:
    """``count`` dashes from ``a`` to ``b`` as (count, 2, 3) segments (drawing geometry)."""
    t = _dash_ends(count, duty)                                  # (count, 2, 1)
    a = np.asarray(a, float)
    return a + t * (np.asarray(b, float) - a)


def beside(a: np.ndarray, b: np.ndarray, toward: np.ndarray,
           gap: float) -> tuple[np.ndarray, np.ndarray]:
    """The segment ``a``–``b`` moved by ``gap`` across itself, toward the point ``toward``
    (not moved when that point is on its line): a line drawn beside an arrow that runs
    along the same segment instead of hiding it (drawing geometry)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    w = np.asarray(toward, float) - a
    dd = float(d @ d)
    across = w - (float(w @ d) / dd) * d if dd > 0.0 else np.zeros(3)
    n = vec3.norm(across.tolist())  # (math.hypot: a fraction of np.linalg.norm's call)
    if n <= 1e-9 * max(dd ** 0.5, vec3.norm(w.tolist())):
        return a, b
    shift = (gap / n) * across
    return a + shift, b + shift


@functools.lru_cache(maxsize=8)
def _dash_ends(count: int, duty: float) -> np.ndarray:
    """Where the dashes of :func:`dashes` start and end, as fractions of the way."""
    t0 = np.arange(count) / count
    ends = np.stack([t0, t0 + duty / count], axis=1)[:, :, None]
    ends.setflags(write=False)
    return ends


def rotation_from_x(direction: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (w, x, y, z) that turns the x axis onto ``direction`` (a node drawn
    along x in its own frame is then pointed by its pose, not by re-sent geometry)."""
    e = np.asarray(direction, float)
    e = e / vec3.norm(e.tolist())
    c = float(e[0])  # cos of the angle between x and e
    if c < -1.0 + 1e-12:
        return (0.0, 0.0, 0.0, 1.0)  # half a turn about z
    axis = np.array([0.0, -e[2], e[1]])  # x × e
    w = np.sqrt(0.5 * (1.0 + c))
    v = axis / (2.0 * w)
    return (float(w), float(v[0]), float(v[1]), float(v[2]))


def segment(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The one segment from ``a`` to ``b`` as a (1, 2, 3) array."""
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
    pts = state.points()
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


def nice_step(x: float) -> float:
    """1, 2 or 5 times a power of ten, near ``x`` (grid spacing)."""
    if x <= 0:
        return 1.0
    exp = np.floor(np.log10(x))
    base = x / 10**exp
    nice = 1.0 if base < 1.5 else 2.0 if base < 3.5 else 5.0
    return float(nice * 10**exp)


def feature_edges(mesh: trimesh.Trimesh, angle_deg: float = 20.0) -> np.ndarray:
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
