"""Rigid bodies drawn under the point data: cube, plate, tetrahedron, ball, or a mesh file.

A preset describes its body with a :class:`BodySpec` (plain numbers, no viser); :func:`build_body`
turns it into a closed ``trimesh.Trimesh`` with outward normals. The body is only the picture
the points belong to: the kinematics never reads it, except to look for the points of minimum
speed (Example 8.3.1 c, Exercise 8.1 e).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import trimesh

from kinematics.bodyset import (
    MinSpeedSet,
    Polygon,
    Sphere,
    closed_mesh,
    min_speed_set,
    polygon_min_speed_set,
    sphere_min_speed_set,
)

SHAPES = ("cube", "plate", "tetrahedron", "ball", "mesh")

PLATE_THICKNESS_FRACTION = 0.02
"""Default plate thickness, as a fraction of the triangle's longest edge."""

BALL_SUBDIVISIONS = 3


class BodyError(ValueError):
    """A body cannot be built: degenerate dimensions, or a mesh file that is missing or bad."""


@dataclass(frozen=True)
class BodySpec:
    """What a preset's ``[body]`` table says, already checked for types and signs.

    Only the fields of the chosen ``shape`` are set:

    * ``cube``: ``origin`` (the corner of least coordinates) and ``size`` (edge length);
    * ``plate``: ``vertices`` (3 points, the triangle) and ``thickness`` (``None``: 2 % of the
      longest edge); the plate is the triangle extruded ± thickness/2 along its normal;
    * ``tetrahedron``: ``vertices`` (4 points);
    * ``ball``: ``center`` and ``radius``;
    * ``mesh``: ``file`` (an absolute path once loaded from a preset) and ``scale``.
    """

    shape: str
    origin: tuple[float, float, float] | None = None
    size: float | None = None
    vertices: tuple[tuple[float, float, float], ...] | None = None
    thickness: float | None = None
    center: tuple[float, float, float] | None = None
    radius: float | None = None
    file: Path | None = None
    scale: float = 1.0


def build_body(spec: BodySpec) -> trimesh.Trimesh:
    """A watertight mesh with outward normals (positive volume) for ``spec``."""
    builders = {
        "cube": _cube,
        "plate": _plate,
        "tetrahedron": _tetrahedron,
        "ball": _ball,
        "mesh": _mesh,
    }
    if spec.shape not in builders:
        raise BodyError(f"shape: expected one of {', '.join(SHAPES)}, got {spec.shape!r}")
    mesh = builders[spec.shape](spec)
    if not mesh.is_watertight or not mesh.volume > 0:
        # Not reachable for the built-in shapes; a mesh file is checked in _mesh.
        raise BodyError(f"{spec.shape}: the mesh is not a closed solid")
    return mesh


MIN_SPEED_CACHE = 64
"""Minimum-speed sets a shared body remembers (distinct screw axes, least recent dropped)."""


class Body:
    """A preset's body, built once per :class:`BodySpec` and shared read-only by every
    session that shows it (:func:`shared_body`): the mesh, its arrays as the browser gets
    them, and the minimum-speed sets already found on it, by screw axis.

    ``analytic``: the body as the preset describes it, when that is not its triangulation —
    a ball (:class:`~kinematics.bodyset.Sphere`: the chord of the axis ends on the sphere, not
    on a facet 0.4 % inside it) or a plate (:class:`~kinematics.bodyset.Polygon`: a flat
    triangle, whose slowest point lies in its plane, not on the face of the 2 %-thick slab
    drawn). The minimum-speed set is found on it; the mesh is what is drawn."""

    def __init__(self, mesh: trimesh.Trimesh, analytic: Sphere | Polygon | None = None
                 ) -> None:
        self.mesh = mesh
        self.analytic = analytic
        self.vertices = np.asarray(mesh.vertices, dtype=float)
        self.faces = np.asarray(mesh.faces, dtype=np.int64)
        self.vertices.setflags(write=False)
        self.faces.setflags(write=False)
        self._closed = closed_mesh(self.vertices, self.faces)  # checked once, not per drag
        self._min_speed: OrderedDict[bytes, MinSpeedSet] = OrderedDict()
        self._lock = threading.Lock()

    def min_speed_set(self, axis_point: np.ndarray, axis_direction: np.ndarray) -> MinSpeedSet:
        """:func:`kinematics.bodyset.min_speed_set` on this body, computed once per axis (the
        same data give the same axis: nothing is recomputed for an unchanged ω and ċ)."""
        key = _axis_key(axis_point, axis_direction)
        with self._lock:
            found = self._min_speed.get(key)
            if found is not None:
                self._min_speed.move_to_end(key)
                return found
        if isinstance(self.analytic, Sphere):
            result = sphere_min_speed_set(self.analytic, axis_point, axis_direction)
        elif isinstance(self.analytic, Polygon):
            result = polygon_min_speed_set(self.analytic, axis_point, axis_direction)
        else:
            result = min_speed_set(self._closed, None, axis_point, axis_direction)
        with self._lock:
            self._min_speed[key] = result
            while len(self._min_speed) > MIN_SPEED_CACHE:
                self._min_speed.popitem(last=False)
        return result


def _axis_key(axis_point: np.ndarray, axis_direction: np.ndarray) -> bytes:
    return np.asarray(axis_point, float).tobytes() + np.asarray(axis_direction, float).tobytes()


@lru_cache(maxsize=32)
def shared_body(spec: BodySpec) -> Body:
    """The :class:`Body` of ``spec``, built on first use (then shared; do not modify it)."""
    return Body(build_body(spec), analytic_body(spec))


def analytic_body(spec: BodySpec) -> Sphere | Polygon | None:
    """The exact shape of a ball or a plate (None for a cube, a tetrahedron, a mesh file:
    their triangulations are exact already, or all there is)."""
    if spec.shape == "ball" and spec.center is not None and spec.radius is not None:
        return Sphere(np.asarray(spec.center, dtype=float), float(spec.radius))
    if spec.shape == "plate" and spec.vertices is not None:
        return Polygon(np.asarray(spec.vertices, dtype=float))
    return None


def _vec(value: object, field: str) -> np.ndarray:
    if value is None:
        raise BodyError(f"{field}: missing")
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise BodyError(f"{field}: expected 3 finite numbers, got {value!r}")
    return arr


def _positive(value: object, field: str) -> float:
    if value is None:
        raise BodyError(f"{field}: missing")
    x = float(value)  # type: ignore[arg-type]
    if not np.isfinite(x) or x <= 0:
        raise BodyError(f"{field}: must be a positive number, got {value!r}")
    return x


def _vertices(spec: BodySpec, count: int) -> np.ndarray:
    if spec.vertices is None:
        raise BodyError("vertices: missing")
    arr = np.asarray(spec.vertices, dtype=float)
    if arr.shape != (count, 3) or not np.all(np.isfinite(arr)):
        raise BodyError(f"vertices: expected {count} points of 3 finite numbers")
    return arr


def _cube(spec: BodySpec) -> trimesh.Trimesh:
    origin = _vec(spec.origin, "origin")
    size = _positive(spec.size, "size")
    mesh = trimesh.creation.box(extents=(size, size, size))
    mesh.apply_translation(origin + size / 2.0)
    return mesh


def _plate(spec: BodySpec) -> trimesh.Trimesh:
    a, b, c = _vertices(spec, 3)
    edges = np.array([b - a, c - b, a - c])
    longest = float(np.max(np.linalg.norm(edges, axis=1)))
    normal = np.cross(b - a, c - a)
    area2 = float(np.linalg.norm(normal))
    if longest == 0 or area2 <= 1e-12 * longest**2:
        raise BodyError("vertices: the three plate vertices are collinear (no triangle)")
    normal /= area2
    if spec.thickness is None:
        thickness = PLATE_THICKNESS_FRACTION * longest
    else:
        thickness = _positive(spec.thickness, "thickness")
    half = 0.5 * thickness * normal
    # 0,1,2: the bottom triangle (−normal side); 3,4,5: the top one (+normal side).
    vertices = np.array([a - half, b - half, c - half, a + half, b + half, c + half])
    faces = np.array([
        [0, 2, 1],            # bottom, facing −normal
        [3, 4, 5],            # top, facing +normal
        [0, 1, 4], [0, 4, 3],  # side a–b
        [1, 2, 5], [1, 5, 4],  # side b–c
        [2, 0, 3], [2, 3, 5],  # side c–a
    ])
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    return mesh


def _tetrahedron(spec: BodySpec) -> trimesh.Trimesh:
    verts = _vertices(spec, 4)
    scale = float(np.max(np.linalg.norm(verts - verts.mean(axis=0), axis=1)))
    volume6 = abs(float(np.linalg.det(verts[1:] - verts[0])))
    if scale == 0 or volume6 <= 1e-12 * scale**3:
        raise BodyError("vertices: the four tetrahedron vertices are coplanar (no volume)")
    # Each face, oriented so that its normal points away from the opposite vertex.
    faces = []
    for opposite in range(4):
        i, j, k = [v for v in range(4) if v != opposite]
        n = np.cross(verts[j] - verts[i], verts[k] - verts[i])
        if np.dot(n, verts[opposite] - verts[i]) > 0:
            j, k = k, j
        faces.append([i, j, k])
    return trimesh.Trimesh(vertices=verts, faces=np.array(faces), process=False)


def _ball(spec: BodySpec) -> trimesh.Trimesh:
    center = _vec(spec.center, "center")
    radius = _positive(spec.radius, "radius")
    mesh = trimesh.creation.icosphere(subdivisions=BALL_SUBDIVISIONS, radius=radius)
    mesh.apply_translation(center)
    return mesh


def _mesh(spec: BodySpec) -> trimesh.Trimesh:
    if spec.file is None:
        raise BodyError("file: missing")
    path = Path(spec.file)
    scale = _positive(spec.scale, "scale")
    if not path.is_file():
        raise BodyError(f"file: mesh file not found: {path}")
    try:
        loaded = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise BodyError(f"file: cannot read mesh {path.name}: {exc}") from exc
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise BodyError(f"file: {path.name} contains no triangle mesh")
    mesh = loaded.copy()
    if scale != 1.0:
        mesh.apply_scale(scale)
    if not mesh.is_watertight:
        raise BodyError(f"file: the mesh in {path.name} is not watertight (not a closed solid)")
    trimesh.repair.fix_normals(mesh)
    if not mesh.volume > 0:
        raise BodyError(f"file: the mesh in {path.name} encloses no volume")
    return mesh
