"""Bodies: every shape is a closed solid with outward normals that holds its preset's points."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from scenes.bodies import (
    PLATE_THICKNESS_FRACTION,
    BodyError,
    BodySpec,
    build_body,
)
from scenes.presets import PresetError, load_preset, load_presets
from tests.mesh_geometry import distance_outside

PRESETS = load_presets()
S3 = math.sqrt(3)

SPECS = {
    "cube": BodySpec("cube", origin=(1.0, -2.0, 0.5), size=2.0),
    "plate": BodySpec("plate", vertices=((0.5, -S3 / 6, 0), (0, S3 / 3, 0), (-0.5, -S3 / 6, 0))),
    "plate-tilted": BodySpec("plate", vertices=((1, 1, 1), (1, -1, 1), (-1, 1, -1)), thickness=0.1),
    "tetrahedron": BodySpec("tetrahedron", vertices=((0, 0, 0), (0.5, S3 / 2, 0), (-0.5, S3 / 2, 0),
                                                      (0, S3 / 3, math.sqrt(6) / 3))),
    "tetrahedron-left-handed": BodySpec("tetrahedron", vertices=((0, 0, 0), (0, 1, 0), (1, 0, 0),
                                                                  (0, 0, 1))),
    "ball": BodySpec("ball", center=(0, 0, 30), radius=30.0),
}


def assert_closed_outward(mesh: trimesh.Trimesh) -> None:
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.volume > 0
    # Every shape here is convex: each face normal points away from the interior.
    centre = mesh.vertices.mean(axis=0)
    outward = np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles_center - centre)
    assert np.all(outward > 0)


@pytest.mark.parametrize("name", list(SPECS))
def test_each_shape_is_watertight_with_outward_normals(name):
    assert_closed_outward(build_body(SPECS[name]))


def test_cube_is_placed_by_its_min_corner_and_size():
    mesh = build_body(SPECS["cube"])
    assert np.allclose(mesh.bounds, [[1, -2, 0.5], [3, 0, 2.5]])
    assert math.isclose(mesh.volume, 8.0)


def test_plate_is_the_triangle_extruded_both_ways_along_its_normal():
    spec = SPECS["plate"]
    mesh = build_body(spec)
    longest = 1.0
    thickness = PLATE_THICKNESS_FRACTION * longest
    assert np.allclose(mesh.bounds[:, 2], [-thickness / 2, thickness / 2])
    area = S3 / 4
    assert math.isclose(mesh.volume, area * thickness)
    # Explicit thickness, tilted plane: volume = area × thickness, mid-plane holds the triangle.
    tilted = build_body(SPECS["plate-tilted"])
    a, b, c = (np.array(v, dtype=float) for v in SPECS["plate-tilted"].vertices)
    area = np.linalg.norm(np.cross(b - a, c - a)) / 2
    assert math.isclose(tilted.volume, area * 0.1)
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    heights = (tilted.vertices - a) @ n
    assert np.allclose(np.abs(heights), 0.05)


def test_tetrahedron_volume_matches_the_determinant_whatever_the_vertex_order():
    for name in ("tetrahedron", "tetrahedron-left-handed"):
        verts = np.array(SPECS[name].vertices, dtype=float)
        mesh = build_body(SPECS[name])
        assert math.isclose(mesh.volume, abs(np.linalg.det(verts[1:] - verts[0])) / 6)


def test_ball_is_an_icosphere_around_the_center():
    mesh = build_body(SPECS["ball"])
    assert np.allclose(np.linalg.norm(mesh.vertices - [0, 0, 30], axis=1), 30)
    assert abs(mesh.volume / (4 / 3 * math.pi * 30**3) - 1) < 0.02


def _tolerance(p) -> float:
    """How far outside the mesh a point of the ideal body may be."""
    mesh = build_body(p.body)
    if p.body.shape == "ball":
        centre = np.array(p.body.center)
        inradius = np.min(np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles[:, 0] - centre))
        return p.body.radius - inradius + 1e-9
    return 1e-9 * float(np.max(mesh.extents))


@pytest.mark.parametrize("p", list(PRESETS.values()), ids=lambda p: p.id)
def test_every_preset_body_is_closed_and_contains_its_points(p):
    mesh = build_body(p.body)
    assert_closed_outward(mesh)
    outside = distance_outside(mesh, p.points)
    assert np.all(outside <= _tolerance(p)), dict(zip(p.labels, outside, strict=False))
    if p.fixed_point is not None:
        assert distance_outside(mesh, p.fixed_point)[0] <= _tolerance(p)


def test_distance_outside_is_zero_inside_and_euclidean_outside():
    mesh = build_body(BodySpec("cube", origin=(0, 0, 0), size=1.0))
    pts = [[0.5, 0.5, 0.5], [1, 1, 1], [0.5, 0.5, 1.0], [0.5, 0.5, 3.0], [2, 2, 2], [-1, 0.5, 0.5]]
    assert np.allclose(distance_outside(mesh, pts), [0, 0, 0, 2, math.sqrt(3), 1])


# --------------------------------------------------------------------------- mesh files


def _preset_text(body: str) -> str:
    return f'''\
id = "meshy"
kind = "demo"
number = "0"
title = "A body from a mesh file"
summary = "Test."

[body]
{body}

[data]
points = [["0", "0", "0"], ["1", "0", "0"], ["0", "1", "0"]]
velocities = [["0", "0", "0"], ["0", "0", "0"], ["0", "0", "0"]]

[[parts]]
label = "a"
question = "?"
answer = "text"
'''


def test_mesh_file_is_loaded_relative_to_the_preset_and_scaled(tmp_path):
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.apply_translation((0.5, 0.5, 0.5))
    (tmp_path / "meshes").mkdir()
    box.export(tmp_path / "meshes" / "box.stl")
    path = tmp_path / "meshy.toml"
    path.write_text(_preset_text('shape = "mesh"\nfile = "meshes/box.stl"\nscale = "2"'))
    p = load_preset(path)
    assert p.body.file == (tmp_path / "meshes" / "box.stl").resolve()
    mesh = build_body(p.body)
    assert_closed_outward(mesh)
    assert math.isclose(mesh.volume, 8.0)
    assert np.all(distance_outside(mesh, p.points) <= 1e-9)


def test_inside_out_mesh_file_gets_outward_normals(tmp_path):
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.invert()
    box.export(tmp_path / "inverted.stl")
    mesh = build_body(BodySpec("mesh", file=tmp_path / "inverted.stl"))
    assert_closed_outward(mesh)


def test_mesh_file_with_inconsistent_winding_is_rewound_outward(tmp_path):
    # trimesh's fix_winding walks the face graph with networkx (a requirement for this path).
    box = trimesh.creation.box(extents=(1, 2, 3))
    faces = box.faces.copy()
    faces[[0, 5]] = faces[[0, 5]][:, ::-1]
    mixed = trimesh.Trimesh(box.vertices, faces, process=False)
    assert mixed.is_watertight and not mixed.is_winding_consistent
    mixed.export(tmp_path / "mixed.stl")
    mesh = build_body(BodySpec("mesh", file=tmp_path / "mixed.stl"))
    assert_closed_outward(mesh)
    assert math.isclose(mesh.volume, 6.0)


def test_open_mesh_file_is_refused_naming_the_file(tmp_path):
    box = trimesh.creation.box(extents=(1, 1, 1))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2], process=False)
    open_box.export(tmp_path / "open.stl")
    with pytest.raises(BodyError, match=r"open\.stl.*not watertight"):
        build_body(BodySpec("mesh", file=tmp_path / "open.stl"))


def test_unreadable_or_missing_mesh_file_is_refused_naming_the_file(tmp_path):
    (tmp_path / "garbage.stl").write_bytes(b"\x00\x01 not a mesh at all")
    with pytest.raises(BodyError, match=r"garbage\.stl"):
        build_body(BodySpec("mesh", file=tmp_path / "garbage.stl"))
    with pytest.raises(BodyError, match=r"nothing\.obj"):
        build_body(BodySpec("mesh", file=tmp_path / "nothing.obj"))
    path = tmp_path / "meshy.toml"
    path.write_text(_preset_text('shape = "mesh"\nfile = "nothing.obj"'))
    with pytest.raises(PresetError, match=r"^meshy\.toml: body\.file: .*nothing\.obj"):
        load_preset(path)


# --------------------------------------------------------------------------- degenerate specs


@pytest.mark.parametrize("spec, match", [
    (BodySpec("plate", vertices=((0, 0, 0), (1, 1, 1), (2, 2, 2))), "collinear"),
    (BodySpec("tetrahedron", vertices=((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0))), "coplanar"),
    (BodySpec("cube", origin=(0, 0, 0), size=0.0), "size"),
    (BodySpec("ball", center=(0, 0, 0), radius=-1.0), "radius"),
    (BodySpec("plate", vertices=((0, 0, 0), (1, 0, 0), (0, 1, 0)), thickness=0.0), "thickness"),
    (BodySpec("sphere"), "expected one of cube, plate, tetrahedron, ball, mesh"),
])
def test_degenerate_specs_raise_body_error(spec, match):
    with pytest.raises(BodyError, match=match):
        build_body(spec)


def test_distance_outside_handles_a_non_convex_mesh():
    ring = trimesh.creation.annulus(r_min=1, r_max=2, height=1, sections=64)
    assert not ring.is_convex
    d = distance_outside(ring, [[1.5, 0, 0], [0, -1.5, 0.4], [0, 0, 0], [3, 0, 0]])
    assert np.allclose(d[:2], 0)
    assert math.isclose(d[2], math.cos(math.pi / 64), rel_tol=1e-9)  # the hole is outside
    assert math.isclose(d[3], 1.0, rel_tol=1e-9)
