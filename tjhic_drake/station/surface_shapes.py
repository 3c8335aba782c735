"""Curved surfaces (``surface.shape``: sphere, cylinder, mesh): shapes the pad presses
with its flat face, from an effective stiffness in N/m to a hydroelastic modulus.

A mesh (``surface.mesh``, an OBJ file) is a rigid surface of any shape, under the
paper's compliant pad (``surface.compliant: pad``), whose modulus carries
``surface.stiffness`` as on the table (contact_model: exact where the mesh is flat
under the face). It must be closed and outward, every edge shared by two faces that
run it in opposite directions, enclosing a positive volume (read_closed_obj). Its
frame's origin goes to ``surface.crown`` (x, y), and its highest vertex to z = 0. The
rest of this docstring is the sphere's and the
cylinder's.

A shape is a compliant-hydroelastic body on the table body, its top (the crown) at
``surface.crown`` on the table frame's z = 0, under the pad, which is rigid here: on a
sphere the patch lies inside the pad's face, so no side wall of the pad enters it (what
makes the compliant plane's pad compliant, contact_model, "Why not a rigid pad"); on a
cylinder only the pad's two end walls do, over the segment's sliver, δ high (a 2 mm
sliver at 20 N on 10 kN/m; the held force there is within 0.0014 N, docs/surfaces.md).
Drake's field is linear in the depth d below the surface, p = E d / H, with H the
shape's field depth: R for a sphere, min(R, L / 2) for a cylinder
(drake/geometry/proximity/make_sphere_field.h, make_cylinder_field.h): an elastic
foundation of κ = E / H, whose normal force is κ times the overlap volume V (Drake's
"Estimation of Hydroelastic Parameters"). For the pad's flat face pressed a depth δ:

    sphere:    V(δ) = π δ² (R − δ / 3)                         (a cap)
    cylinder:  V(δ) = w (R² acos((R − δ) / R) − (R − δ) √(2 R δ − δ²))

w being the pad's side along the cylinder's axis (its sides along the surface's x and y,
as the shipped tasks hold it). The spring stiffens with depth (F ∝ δ² on a sphere, δ^1.5
on a cylinder), so ``surface.stiffness`` is its secant F / δ at
``surface.reference_force``, as for the paper's pad: κ = F_ref / V(F_ref / K),
E = κ H. Drake tessellates the shape (contact_model.SHAPE_RESOLUTION): the measured
depths at 5-40 N on 10 kN/m are within 1.5 % of V's on a cylinder and 3.5 % on a
sphere (tests/test_compliant_surface.py).

The patch must stay on the pad's face: its half width √(2 R δ − δ²) at the task's largest
force must be within 80 % of half the pad's side across it (the face's edges would
otherwise dig in), and δ within 80 % of H.
"""

import math
from pathlib import Path

import numpy as np

from tjhic_drake.errors import config_error

#: What SurfaceConfig.shape may name.
SHAPES = ("plane", "sphere", "cylinder", "mesh")
#: The surface frame's axis a cylinder lies along (horizontal).
CYLINDER_AXES = ("x", "y")
#: The fraction of its room (half the pad's side, H) a patch may take.
ROOM = 0.8


def field_depth(surface) -> float:
    """H, m: the depth over which the shape's pressure field rises to E."""
    if surface.shape == "sphere":
        return surface.radius
    return min(surface.radius, surface.cylinder_length / 2)


def _along_and_across(surface, pad_size) -> tuple[float, float]:
    """(the pad's side along the cylinder's axis, across it), m; for a sphere both
    are the pad's smaller side (the patch is round)."""
    width, length = float(pad_size[0]), float(pad_size[1])
    if surface.shape == "sphere":
        return min(width, length), min(width, length)
    return (width, length) if surface.cylinder_axis == "x" else (length, width)


def overlap_volume(surface, pad_size, depth: float) -> float:
    """V(δ), m³, of the module docstring."""
    R = surface.radius
    if surface.shape == "sphere":
        return math.pi * depth ** 2 * (R - depth / 3)
    along, _ = _along_and_across(surface, pad_size)
    return along * (R ** 2 * math.acos((R - depth) / R)
                    - (R - depth) * math.sqrt(2 * R * depth - depth ** 2))


def shape_foundation(surface, pad_size) -> float:
    """κ, N/m³, of the shape under the rigid pad: F_ref / V(F_ref / K); a
    ConfigurationError on surface.stiffness when F_ref / K is not within ROOM of H."""
    depth = surface.reference_force / surface.stiffness
    if not depth <= ROOM * field_depth(surface):
        raise config_error(
            "surface.stiffness", surface.stiffness,
            f"is too soft for this {surface.shape}: surface.reference_force = "
            f"{surface.reference_force:g} N would press it {1000 * depth:.0f} mm deep, "
            f"more than 80 % of its field depth ({1000 * field_depth(surface):.0f} mm); "
            f"use at least {surface.reference_force / (ROOM * field_depth(surface)):.0f} "
            "N/m or a larger radius")
    return surface.reference_force / overlap_volume(surface, pad_size, depth)


def shape_hydroelastic_modulus(surface, pad_size, largest_force: float = 0.0) -> float:
    """E_s = κ H, Pa, of the shape (module docstring), after the patch rule for
    ``largest_force`` (N, the task's largest |F_d|)."""
    kappa = shape_foundation(surface, pad_size)
    _check_patch(surface, pad_size, max(largest_force, surface.reference_force), kappa)
    return kappa * field_depth(surface)


def depth_at(surface, pad_size, force: float, kappa: float) -> float:
    """δ, m, at which κ V(δ) = ``force`` (bisection; V grows with δ)."""
    low, high = 0.0, field_depth(surface)
    for _ in range(100):
        mid = (low + high) / 2
        low, high = (mid, high) if kappa * overlap_volume(surface, pad_size, mid) < force \
            else (low, mid)
    return (low + high) / 2


def _check_patch(surface, pad_size, force: float, kappa: float) -> None:
    depth = depth_at(surface, pad_size, force, kappa)
    R = surface.radius
    half_width = math.sqrt(max(2 * R * depth - depth ** 2, 0.0))
    _, across = _along_and_across(surface, pad_size)
    if depth > ROOM * field_depth(surface):
        raise config_error(
            "surface.stiffness", surface.stiffness,
            f"is too soft for this {surface.shape}: {force:g} N would press it "
            f"{1000 * depth:.1f} mm deep, more than 80 % of its field depth "
            f"({1000 * field_depth(surface):.0f} mm, min(R, L / 2)). Use a stiffer "
            "surface, a smaller force, or a larger surface.radius or cylinder_length")
    if half_width > ROOM * across / 2:
        raise config_error(
            "surface.stiffness", surface.stiffness,
            f"is too soft for this {surface.shape}: {force:g} N would press it "
            f"{1000 * depth:.1f} mm deep, a patch {2000 * half_width:.0f} mm wide, more "
            f"than 80 % of the pad's {1000 * across:.0f} mm across it (the patch is "
            "√(2 R δ) wide). Use a stiffer surface, a smaller force or a smaller "
            "surface.radius, or surface.shape plane for a surface this flat")


def shape_geometry(surface):
    """(Drake Shape, X_TS: its pose in the table frame) of the shape."""
    from pydrake.geometry import Cylinder, Sphere
    from pydrake.math import RigidTransform, RotationMatrix

    R = surface.radius
    centre = [surface.crown[0], surface.crown[1], -R]
    if surface.shape == "sphere":
        return Sphere(R), RigidTransform(centre)
    # Drake's cylinder lies along its frame's z: turn z onto the surface's x or y.
    turn = (RotationMatrix.MakeYRotation(np.pi / 2) if surface.cylinder_axis == "x"
            else RotationMatrix.MakeXRotation(np.pi / 2))
    return Cylinder(R, surface.cylinder_length), RigidTransform(turn, centre)


def validate_shape(surface, field: str) -> None:
    """The shape's own fields (SurfaceConfig.validate calls it)."""
    from tjhic_drake.validation import require_one_of, require_positive, require_vector

    require_one_of(f"{field}.shape", surface.shape, SHAPES)
    if surface.shape == "plane":
        return
    if surface.shape == "mesh":
        if surface.compliant != "pad":
            raise config_error(f"{field}.shape", surface.shape, f"is rigid: its stiffness "
                               f"is the pad's; set {field}.compliant: pad")
        if not surface.mesh.lower().endswith(".obj"):
            raise config_error(f"{field}.mesh", surface.mesh, "must name an OBJ file "
                               "(package://tjhic_drake/... or a path ending in .obj)")
        require_positive(f"{field}.mesh_scale", surface.mesh_scale, "", 1.0)
        require_vector(f"{field}.crown", surface.crown, 2, what="numbers [x, y] (m)")
        return
    if surface.compliant != "surface":
        raise config_error(f"{field}.shape", surface.shape, "needs "
                           f"{field}.compliant: surface (a curved surface is a compliant "
                           "shape pressed by the stiffer pad)")
    if surface.materials:
        raise config_error(f"{field}.materials", "[...]", f"are strips of a plane; a "
                           f"{surface.shape} has one stiffness ({field}.stiffness)")
    require_positive(f"{field}.radius", surface.radius, "m", 0.3)
    require_vector(f"{field}.crown", surface.crown, 2, what="numbers [x, y] (m)")
    if surface.shape == "cylinder":
        require_one_of(f"{field}.cylinder_axis", surface.cylinder_axis, CYLINDER_AXES)
        require_positive(f"{field}.cylinder_length", surface.cylinder_length, "m", 0.6)


def read_closed_obj(path, field: str = "surface.mesh") -> np.ndarray:
    """The vertices (n x 3, in the file's units) of the OBJ file at ``path``, once it is
    known to be a closed surface: faces of at least 3 vertices, each edge shared by
    exactly two faces. A ConfigurationError naming ``field`` otherwise (hydroelastic
    contact with an open surface has no inside to press into)."""
    vertices, edges, directed, polygons = [], {}, {}, []
    try:
        lines = open(path, encoding="utf-8", errors="replace").read().splitlines()
    except OSError as e:
        raise config_error(field, str(path), f"cannot be read ({e.strerror})") from None
    faces = 0
    for number, line in enumerate(lines, 1):
        parts = line.split()
        if not parts:
            continue
        try:
            if parts[0] == "v":
                if len(parts) < 4:
                    raise ValueError("a vertex needs x, y and z")
                vertices.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                index = [int(part.split("/")[0]) for part in parts[1:]]
                index = [i - 1 if i > 0 else len(vertices) + i for i in index]
                if len(index) < 3 or not all(0 <= i < len(vertices) for i in index):
                    raise ValueError("a face needs 3 or more known vertices")
                faces += 1
                polygons.append(index)
                for a, b in zip(index, index[1:] + index[:1]):
                    key = (min(a, b), max(a, b))
                    edges[key] = edges.get(key, 0) + 1
                    directed[(a, b)] = directed.get((a, b), 0) + 1
        except (ValueError, IndexError) as e:
            raise config_error(field, str(path), f"line {number} is not a valid OBJ "
                               f"vertex or face ({e})") from None
    if not faces:
        raise config_error(field, str(path), "has no faces")
    open_edges = [edge for edge, count in edges.items() if count != 2]
    if open_edges:
        a, b = open_edges[0]
        raise config_error(field, str(path), f"is not a closed surface: {len(open_edges)} "
                           f"of its {len(edges)} edges are not shared by exactly two faces "
                           f"(e.g. the edge between vertices {a + 1} and {b + 1}); close "
                           "it (every edge between two faces) so the pad has an inside "
                           "to press into")
    twice = [edge for edge, count in directed.items() if count != 1]
    if twice:
        a, b = twice[0]
        raise config_error(field, str(path), f"has faces wound inconsistently: the edge "
                           f"from vertex {a + 1} to {b + 1} is run the same way by two "
                           "faces; wind every face counter-clockwise seen from outside")
    vertices = np.asarray(vertices, dtype=float)
    if not np.all(np.isfinite(vertices)):
        raise config_error(field, str(path), "has a vertex that is not finite")
    volume = sum(np.dot(vertices[f[0]], np.cross(vertices[f[i]], vertices[f[i + 1]]))
                 for f in polygons for i in range(1, len(f) - 1)) / 6
    if not volume > 0:
        raise config_error(field, str(path), f"encloses a volume of {volume:.3g} (its "
                           "units³): its faces are wound inward; wind every face "
                           "counter-clockwise seen from outside")
    return vertices


def mesh_file(surface) -> Path:
    """The OBJ file ``surface.mesh`` names, resolved through the project's package
    map (package://tjhic_drake/...) or as a path; ConfigurationError if missing."""
    from pydrake.multibody.plant import MultibodyPlant

    from tjhic_drake.models import make_parser

    name = surface.mesh
    if name.startswith("package://"):
        try:
            path = Path(make_parser(MultibodyPlant(0.0)).package_map().ResolveUrl(name))
        except RuntimeError as e:
            raise config_error("surface.mesh", name, "does not resolve ("
                               + str(e).removeprefix("error: ") + ")") from None
    else:
        path = Path(name.removeprefix("file://")).expanduser()
    if not path.is_file():
        raise config_error("surface.mesh", name, f"no such file ({path}); give the path "
                           "of a closed OBJ surface, or package://tjhic_drake/... for one "
                           "in models/")
    return path.resolve()


def mesh_geometry(surface):
    """(Drake Mesh, X_TM: its pose in the table frame) of a closed OBJ surface: its
    frame's origin at the crown's x, y, its highest vertex at z = 0."""
    from pydrake.geometry import Mesh
    from pydrake.math import RigidTransform

    path = mesh_file(surface)
    top = float(read_closed_obj(path)[:, 2].max()) * surface.mesh_scale
    return (Mesh(str(path), surface.mesh_scale),
            RigidTransform([surface.crown[0], surface.crown[1], -top]))
