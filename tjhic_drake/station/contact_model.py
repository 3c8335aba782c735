"""The pad-on-table contact: from an effective stiffness in N/m to a hydroelastic modulus.

The paper models the environment as a linear spring, K_c = 10000 N/m (§III.1). Here the
spring is the eraser pad, a compliant-hydroelastic box pressed flat against a rigid table.
Users think in N/m; Drake's hydroelastic model wants a modulus E in Pa. This module maps
one to the other for a box pressed face-down on a rigid plane and applies the result (with
the pair's friction and dissipation) to the geometry of a built scene.

The force law. Drake gives a compliant box the pressure field p(x) = E d(x) / H, with d
the distance from x to the nearest face and H the smallest half size
(drake/geometry/proximity/make_box_field.h; hydroelastic margin 0). Press the w x l face
of a box of thickness h = 2 H a depth δ < H into a rigid plane. On the contact plane
d = min(δ, s), s the in-plane distance to the nearest side face. Drake's discrete contact
solvers (SAP, similar, lagged) treat each contact-surface element as a spring of stiffness
A ∂p/∂n; in the band s < δ along the edges p grows sideways, ∂p/∂n = 0, and those
elements carry no normal force. What remains is the inner rectangle at pressure E δ / H:

    F(δ) = (E / H) δ (w − 2δ)(l − 2δ)                                    (δ ≤ H)

(measured: the discrete plant's quasi-static force matches this to 0.2 % for δ from 0.2
to 4.4 mm; a continuous plant integrates the edge band too and gives
(E/H)(w l δ − (w + l) δ² + 4δ³/3)). The spring is mildly softening: for the default pad
(0.20 x 0.15 x 0.05 m) at K = 10000 N/m, the secant stiffness F/δ stays within ±5 % of K
over 2-40 N. :func:`pad_hydroelastic_modulus` picks E so that F/δ = K exactly at a
reference force (default 20 N, the paper's |F_d|): E = H F_ref / (δ (w − 2δ)(l − 2δ)),
δ = F_ref / K.

The compliant surface (``surface.compliant: surface``, not the paper's model). A surface of
unknown, low or uneven stiffness is soft itself: a foam, a rubber mat, two materials side
by side. Then the surface is a compliant-hydroelastic layer of thickness h_s
(``surface.layer_thickness``) over ``surface.layer_size``, in strips of their own stiffness
(``surface.materials``), and the pad is much stiffer (``surface.pad_stiffness``, 1 MN/m)
but compliant too. Where the two fields meet at equal pressure p, the layer is pressed
d_s = p H_s / E_s and the pad d_p; the layer's field (distance to its top face) is exactly
linear in its mesh, so over the pad's face

    F = (E_s / H_s) w l d_s = K_s d_s,   F ≈ K_pad d_p,   1 / K = 1 / K_s + 1 / K_pad

two springs in series, the pad's nearly linear at its small depth (its edge band, above,
is 2 d_p / w of its face). H_s is the strip box's field depth, its smallest half size:
h_s / 2 unless the strip is narrower than the layer is thick. The layer's K_s is
derived so that the pair has K:
K_s = K K_pad / (K_pad − K), E_s = K_s H_s / (w l). The too-soft rule is the layer's: the
task's largest force must not press it deeper than 80 % of H_s.

Curved surfaces (``surface.shape``: sphere, cylinder) are compliant shapes under a rigid
pad: station.surface_shapes has their force law.

Why not a rigid pad: a rigid box pressed into a soft layer has its side walls inside the
layer at the full pressure of their depth, E_s z / H_s, and their friction (μ times
K δ² P / (2 w l) of normal force, P the pad's perimeter: 9 N at 40 N on 1 kN/m) made
the force chatter at 47 Hz, 0.07 N RMS at 20 N on 1 kN/m (0.0005 N with the compliant
pad). A compliant pad's own field is zero at its side faces, so its sides carry nothing.
"""


import dataclasses as dc

import typing

import numpy as np

from tjhic_drake.errors import config_error
from tjhic_drake.station.surface_shapes import (
    mesh_file,
    mesh_geometry,
    read_closed_obj,
    shape_geometry,
    shape_hydroelastic_modulus,
    validate_shape,
)
from tjhic_drake.validation import (
    require_nonnegative,
    require_one_of,
    require_positive,
    require_range,
    require_vector,
)

#: What SurfaceConfig.compliant may name: the pad (the paper's model) or the surface.
COMPLIANT_SIDES = ("pad", "surface")
#: With a compliant surface, the pad is at least this many times stiffer than it.
PAD_STIFFNESS_RATIO = 10.0
#: A curved shape's tetrahedral mesh's resolution hint, in radii (Drake's
#: resolution_hint: about its edge length). The tessellated crown lies a sagitta below
#: the true one: static presses of 5-40 N are within 1 % of the closed form on a
#: cylinder at 0.01 (1 % at 5 N on 30 kN/m), within 3 % on a 10 kN/m sphere at 0.03
#: and 9 % on a 30 kN/m one at 5 N; a sphere's mesh grows with the square of the
#: resolution and costs 3 ms a plant step at 0.03 (12 ms at 0.02), a cylinder's 1.
SHAPE_RESOLUTION = {"sphere": 0.03, "cylinder": 0.01}
#: m, thickness of the coloured skin that draws each material strip over the table top.
MATERIAL_SKIN = 0.001


@dc.dataclass
class SurfaceMaterial:
    """A strip of a compliant surface with its own stiffness (SurfaceConfig.materials):
    from y = ``start`` (m, along the surface's own y axis, from the centre of the layer)
    to the next material's start, or to the layer's edge.

    Attributes:
        start: m, where the strip begins along the surface's y axis.
        stiffness: N/m, the strip's effective normal stiffness under the pad, as
            SurfaceConfig.stiffness.
    """

    start: float = 0.0
    stiffness: float = 30000.0


@dc.dataclass
class SurfaceConfig:
    """The surface the pad presses on (scenario field ``surface``).

    Attributes:
        stiffness: effective normal contact stiffness K_c of pad against table, N/m (the
            paper's "surface K", Table 1: 10000). The hydroelastic modulus of the pad is
            derived from it (:func:`pad_hydroelastic_modulus`), or with ``compliant``
            "surface" the layer's, of its first strip (:func:`layer_hydroelastic_modulus`).
        reference_force: contact force magnitude, N, at which the secant stiffness F/δ
            equals ``stiffness`` exactly (the spring is slightly softening at the pad's
            edges; the module docstring gives the closed form).
        height_offset: m, moves the table up (+) or down (−) from where the scene's model
            directives put it, without changing the task: the contact then happens earlier
            or later than the scenario expects.
        tilt_deg: degrees, tilts the table about the world x axis through its frame's
            origin (the centre of its top). The task frame follows the surface
            (TaskConfig.frame), so S and F_d stay normal and tangent to it.
        mu_static, mu_dynamic: Coulomb friction of the pad-table pair (dimensionless). Both
            geometries get these values, so Drake's combination rule 2 μ₁μ₂/(μ₁+μ₂)
            returns them unchanged. Defaults: a sponge or felt eraser on laminate, estimate.
        hunt_crossley_dissipation: s/m, contact dissipation used by the "tamsi", "similar"
            and "lagged" discrete contact approximations.
        relaxation_time: s, contact dissipation used by the "sap" approximation
            (linear damping = relaxation_time x stiffness).
        compliant: which side of the contact is soft: "pad" (default, the paper's model:
            the pad's modulus carries ``stiffness``, the table is rigid) or "surface"
            (the table's top is a compliant layer, under a much stiffer compliant
            pad (``pad_stiffness``), or a compliant shape under a rigid pad; module docstring,
            "The compliant surface"). The surface's own stiffness then sets how deep
            the pad may press (a soft foam a few centimetres), and ``materials`` may
            give it strips of other stiffnesses.
        pad_stiffness: N/m, with compliant "surface": the pad's own stiffness, in
            series with each strip's (which is derived so that the pair has
            ``stiffness``); the pad must be PAD_STIFFNESS_RATIO times stiffer than the
            stiffest strip. A compliant pad, not a rigid one: a rigid pad's side walls
            would enter a soft layer with the full pressure of its depth, and their
            friction made the force chatter (docs/surfaces.md).
        layer_thickness: m, with compliant "surface": the layer's thickness (its
            pressure field scale is half of it; the pad may press 80 % of that).
        layer_size: m, with compliant "surface": the layer's extent [x, y] along the
            surface's own axes, centred on the table frame (the centre of its top):
            the shipped table's top, 0.6 x 0.8.
        materials: with compliant "surface": strips of their own stiffness along the
            surface's y axis (SurfaceMaterial), in increasing ``start``; the layer from
            its edge to the first start has ``stiffness``.
        shape: "plane" (default: the table's top, or with compliant "surface" its
            layer), or with compliant "surface" a curved compliant shape on the table:
            "sphere" or "cylinder" (station.surface_shapes: its modulus from
            ``stiffness``, the secant F / δ at ``reference_force``), or with compliant
            "pad" a rigid closed OBJ "mesh" (``mesh``).
        radius: m, the sphere's or the cylinder's radius.
        crown: m, [x, y] of the shape's top in the surface frame; the top is on the
            table frame's z = 0, where the plane would be.
        cylinder_axis: the surface frame's axis the cylinder lies along, "x" or "y".
        cylinder_length: m, the cylinder's length.
        mesh: with shape "mesh": the OBJ file of a closed rigid surface
            (package://tjhic_drake/... or a path), under the compliant pad
            (``compliant`` "pad"), put on the table with its top at ``crown``.
        mesh_scale: the mesh's scale (its units to m).
    """

    stiffness: float = 10000.0
    reference_force: float = 20.0
    height_offset: float = 0.0
    tilt_deg: float = 0.0
    mu_static: float = 0.5
    mu_dynamic: float = 0.4
    hunt_crossley_dissipation: float = 10.0
    relaxation_time: float = 0.02
    compliant: str = "pad"
    pad_stiffness: float = 1.0e6
    layer_thickness: float = 0.2
    layer_size: typing.List[float] = dc.field(default_factory=lambda: [0.6, 0.8])
    materials: typing.List[SurfaceMaterial] = dc.field(default_factory=list)
    shape: str = "plane"
    radius: float = 0.3
    crown: typing.List[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    cylinder_axis: str = "y"
    cylinder_length: float = 0.6
    mesh: str = ""
    mesh_scale: float = 1.0

    def validate(self, field: str) -> None:
        """Checks every field (called once, when the scenario loads); whether the
        stiffness suits the pad is checked once the pad's model is known
        (pad_hydroelastic_modulus)."""
        require_positive(f"{field}.stiffness", self.stiffness, "N/m", 10000)
        require_positive(f"{field}.reference_force", self.reference_force, "N", 20)
        require_range(f"{field}.height_offset", self.height_offset, -0.2, 0.2, "m")
        require_range(f"{field}.tilt_deg", self.tilt_deg, -45.0, 45.0, "degrees")
        for name in ("mu_static", "mu_dynamic", "hunt_crossley_dissipation",
                     "relaxation_time"):
            require_nonnegative(f"{field}.{name}", getattr(self, name))
        if self.mu_dynamic > self.mu_static:
            raise config_error(f"{field}.mu_dynamic", self.mu_dynamic,
                               f"must not exceed {field}.mu_static = {self.mu_static}")
        require_one_of(f"{field}.compliant", self.compliant, COMPLIANT_SIDES)
        require_positive(f"{field}.layer_thickness", self.layer_thickness, "m", 0.2)
        require_positive(f"{field}.pad_stiffness", self.pad_stiffness, "N/m", 1.0e6)
        require_vector(f"{field}.layer_size", self.layer_size, 2, positive=True,
                       what="numbers [x, y] (m)")
        if self.materials and self.compliant != "surface":
            raise config_error(f"{field}.materials", "[...]", "needs "
                               f"{field}.compliant: surface (strips of their own "
                               "stiffness are a compliant surface's; with a compliant "
                               "pad the pad carries the one stiffness)")
        half_y = self.layer_size[1] / 2
        for i, material in enumerate(self.materials):
            require_positive(f"{field}.materials[{i}].stiffness", material.stiffness,
                             "N/m", 30000)
            require_range(f"{field}.materials[{i}].start", material.start, -half_y,
                          half_y, "m, along the layer's y axis from its centre")
            if abs(material.start) == half_y:
                raise config_error(f"{field}.materials[{i}].start", material.start,
                                   f"is the layer's edge: a strip from there would be "
                                   f"empty; give a start strictly inside ±{half_y:g} m")
        starts = [m.start for m in self.materials]
        if np.any(np.diff(starts) <= 0):
            raise config_error(f"{field}.materials[*].start", starts,
                               "must increase strictly (strips from −y to +y)")
        validate_shape(self, field)

    def strips(self) -> list[tuple[float, float, float, str]]:
        """(y_from, y_to, stiffness, the stiffness's field) of each strip of the
        compliant layer, along the surface's y axis from its −y edge (one strip without
        materials; validate() keeps every start strictly inside the layer)."""
        half_y = self.layer_size[1] / 2
        starts = [-half_y] + [m.start for m in self.materials]
        ends = starts[1:] + [half_y]
        stiffnesses = [self.stiffness] + [m.stiffness for m in self.materials]
        fields = ["surface.stiffness"] + [f"surface.materials[{i}].stiffness"
                                          for i in range(len(self.materials))]
        return list(zip(starts, ends, stiffnesses, fields))

    def placed_pose(self, X_WT):
        """The table frame's pose X_WT (a RigidTransform, as the directives weld it)
        moved up by ``height_offset`` and tilted by ``tilt_deg`` about the world x axis
        through its origin: where the station puts it (make_station's
        placed_table_directives)."""
        from pydrake.math import RigidTransform, RotationMatrix

        return RigidTransform(
            RotationMatrix.MakeXRotation(np.radians(self.tilt_deg)) @ X_WT.rotation(),
            X_WT.translation() + [0.0, 0.0, self.height_offset])

    def strip_field_depth(self, y_from: float, y_to: float) -> float:
        """H, m, of a strip's box: its smallest half size (Drake's box field,
        p = E d / H; half the layer's thickness unless the strip is narrower)."""
        return min(self.layer_size[0], y_to - y_from, self.layer_thickness) / 2


def pressed_face_area_moment(delta: float, width: float, length: float) -> float:
    """δ (w − 2δ)(l − 2δ), m³: F = (E / H) times this (module docstring)."""
    return delta * (width - 2 * delta) * (length - 2 * delta)


def _check_pad_size(size: np.ndarray) -> tuple[float, float, float]:
    width, length, thickness = (float(s) for s in size)
    if thickness > min(width, length):
        raise config_error(
            "station.pad_body", f"box {size.tolist()}", "the pressed face must be the "
            "pad box's largest (its z side the thinnest), because Drake's box pressure "
            "field is scaled by the smallest half size")
    return width, length, thickness


def pad_hydroelastic_modulus(stiffness: float, size: np.ndarray,
                             reference_force: float = 20.0,
                             largest_force: float = 0.0,
                             field: str = "surface.stiffness") -> float:
    """Hydroelastic modulus E (Pa) giving secant stiffness F/δ = ``stiffness`` (N/m) at
    contact force ``reference_force`` (N), for a compliant box of ``size`` (w, l, h)
    pressed on its w x l face against a rigid plane (module docstring).

    The too-soft rule: the largest force the pad will carry, max(reference_force,
    largest_force) (the task's |F_d|), must not press it deeper than 80 % of its half
    thickness, where the law above holds."""
    width, length, thickness = _check_pad_size(np.asarray(size))
    half = thickness / 2
    force = max(reference_force, largest_force)
    depth = force / stiffness
    if depth >= 0.8 * min(half, width / 2, length / 2):
        what = ("surface.reference_force" if force == reference_force
                else "the task's largest |F_d|")
        raise config_error(
            field, stiffness,
            f"is too soft for this pad: {force:g} N ({what}) would press it "
            f"{1000 * depth:.1f} mm deep, more than 80 % of half its thickness "
            f"({1000 * half:.1f} mm). Use a stiffness of at least "
            f"{force / (0.8 * half):.0f} N/m, a smaller force, a thicker pad, or "
            "surface.compliant: surface (a soft surface, docs/surfaces.md)")
    delta = reference_force / stiffness
    return half * reference_force / pressed_face_area_moment(delta, width, length)


def layer_hydroelastic_modulus(stiffness: float, pad_size: np.ndarray,
                               field_depth: float, largest_force: float,
                               field: str = "surface.stiffness",
                               pad_stiffness: float = np.inf) -> float:
    """Hydroelastic modulus E (Pa) of a compliant strip whose box field has depth
    ``field_depth`` (m, H_s: SurfaceConfig.strip_field_depth) on which a pad of
    ``pad_size`` (w, l, h) and of stiffness ``pad_stiffness`` (N/m; inf: rigid),
    pressed on its w x l face, meets the spring ``stiffness`` (N/m), the two in series:
    K_s = K K_pad / (K_pad − K), E = K_s H_s / (w l) (module docstring, "The compliant
    surface").

    The too-soft rule: ``largest_force`` (N, the task's largest |F_d|) must not press
    the layer deeper than 80 % of H_s."""
    width, length, _ = _check_pad_size(np.asarray(pad_size))
    if not stiffness * PAD_STIFFNESS_RATIO <= pad_stiffness:
        raise config_error(
            field, stiffness, f"is too stiff for surface.pad_stiffness = "
            f"{pad_stiffness:g} N/m: the pad must be at least {PAD_STIFFNESS_RATIO:g} "
            "times stiffer than the surface it presses (raise surface.pad_stiffness)")
    layer = (stiffness if np.isinf(pad_stiffness)
             else stiffness * pad_stiffness / (pad_stiffness - stiffness))
    half = field_depth
    depth = largest_force / layer
    if depth >= 0.8 * half:
        raise config_error(
            field, stiffness,
            f"is too soft for this layer: {largest_force:g} N (the task's largest |F_d|) "
            f"would press it {1000 * depth:.1f} mm deep, more than 80 % of half its "
            f"thickness ({1000 * half:.1f} mm; a strip narrower than the layer is thick "
            f"has half its width). Use a surface.layer_thickness of at least "
            f"{2 * largest_force / (0.8 * stiffness):.3g} m (no more than the strip's "
            f"width and surface.layer_size[0]), a stiffness of at least "
            f"{largest_force / (0.8 * half):.0f} N/m, or a smaller force")
    return layer * half / (width * length)


def check_surface_carries(surface: SurfaceConfig, pad_size: np.ndarray,
                          largest_force: float) -> None:
    """The too-soft rule of either model (pad_hydroelastic_modulus,
    layer_hydroelastic_modulus) for a task whose largest |F_d| is ``largest_force``:
    a ConfigurationError naming the field otherwise."""
    if surface.compliant == "pad":
        pad_hydroelastic_modulus(surface.stiffness, pad_size, surface.reference_force,
                                 largest_force)
        if surface.shape == "mesh":
            read_closed_obj(mesh_file(surface))
        return
    if surface.shape != "plane":
        shape_hydroelastic_modulus(surface, pad_size, largest_force)
        return
    pad_hydroelastic_modulus(surface.pad_stiffness, pad_size, surface.reference_force,
                             largest_force, "surface.pad_stiffness")
    for y_from, y_to, stiffness, field in surface.strips():
        layer_hydroelastic_modulus(stiffness, pad_size,
                                   surface.strip_field_depth(y_from, y_to),
                                   largest_force, field, surface.pad_stiffness)


def apply_surface_config(plant, scene_graph, pad_body, table_body,
                         surface: SurfaceConfig, largest_force: float = 0.0) -> float:
    """Sets the contact's compliance from ``surface`` and the pair's friction and
    dissipation on both sides; returns the modulus (Pa) of the compliant side (with a
    compliant surface, of its first strip).

    With ``surface.compliant`` "pad": the pad's hydroelastic modulus from
    ``surface.stiffness`` (and with ``surface.shape`` "mesh" the rigid mesh in place of
    the table's geometry). With "surface": the pad given ``surface.pad_stiffness`` (rigid
    under a shape), the table's own collision
    geometry filtered out of contact with it, and the compliant layer's strips
    registered on the table body (collision and a coloured skin: add_compliant_layer).

    Call after the scene is parsed and before any Context is made (SceneGraph's model is
    edited in place with RoleAssign.kReplace).
    """
    from pydrake.geometry import Box, RoleAssign
    from pydrake.multibody.plant import CoulombFriction

    inspector = scene_graph.model_inspector()
    pad_ids = plant.GetCollisionGeometriesForBody(pad_body)
    table_ids = plant.GetCollisionGeometriesForBody(table_body)
    if len(pad_ids) != 1 or not isinstance(inspector.GetShape(pad_ids[0]), Box):
        raise config_error(
            "station.pad_body", pad_body.scoped_name().get_full(), "must have exactly one "
            f"collision geometry, a Box (the compliant pad); it has {len(pad_ids)}")
    if not table_ids:
        raise config_error("station.table_body", table_body.scoped_name().get_full(),
                           "has no collision geometry")
    pad_size = inspector.GetShape(pad_ids[0]).size()
    if surface.compliant == "surface":
        return add_compliant_layer(plant, scene_graph, pad_ids[0], table_body,
                                   table_ids, surface, pad_size, largest_force)
    modulus = pad_hydroelastic_modulus(
        surface.stiffness, pad_size, surface.reference_force, largest_force)
    if surface.shape == "mesh":
        table_ids = [_add_rigid_mesh(plant, scene_graph, pad_ids, table_body, table_ids,
                                     surface)]
    for geometry_id in list(pad_ids) + list(table_ids):
        props = inspector.GetProximityProperties(geometry_id)
        if props is None:
            raise config_error("directives", inspector.GetName(geometry_id),
                               "this collision geometry has no proximity properties")
        props = type(props)(props)
        props.UpdateProperty("material", "coulomb_friction",
                             CoulombFriction(surface.mu_static, surface.mu_dynamic))
        if geometry_id in pad_ids:
            props.UpdateProperty("hydroelastic", "hydroelastic_modulus", modulus)
            props.UpdateProperty("material", "hunt_crossley_dissipation",
                                 surface.hunt_crossley_dissipation)
            props.UpdateProperty("material", "relaxation_time", surface.relaxation_time)
        scene_graph.AssignRole(plant.get_source_id(), geometry_id, props,
                               RoleAssign.kReplace)
    return modulus


def _keep_table_out_of_pad_contact(scene_graph, pad_ids, table_ids) -> None:
    """Drake's collision filter between the pad's and the table's own geometries: the
    surface the station registers on the table body replaces the table's in contact."""
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet

    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(GeometrySet(list(pad_ids)),
                                                    GeometrySet(list(table_ids))))


def _add_rigid_mesh(plant, scene_graph, pad_ids, table_body, table_ids, surface):
    """The closed OBJ surface of ``surface.mesh`` registered on ``table_body`` as a
    rigid-hydroelastic collision geometry (drawn too), the table's own geometries kept
    out of contact with the pad; its GeometryId (its friction is set with the table's,
    by the caller)."""
    from pydrake.geometry import AddRigidHydroelasticProperties, ProximityProperties

    shape, X_TM = mesh_geometry(surface)
    _keep_table_out_of_pad_contact(scene_graph, pad_ids, table_ids)
    props = ProximityProperties()
    AddRigidHydroelasticProperties(0.01, props)
    geometry = plant.RegisterCollisionGeometry(table_body, X_TM, shape, "mesh", props)
    plant.RegisterVisualGeometry(table_body, X_TM, shape, "mesh",
                                 _strip_colour(surface.stiffness))
    return geometry


def _strip_colour(stiffness: float) -> np.ndarray:
    """RGBA of a strip: light and warm at 1 kN/m, dark and cool at 100 kN/m (log)."""
    level = float(np.clip(np.log10(stiffness / 1000.0) / 2.0, 0.0, 1.0))
    soft, stiff = np.array([0.93, 0.78, 0.45]), np.array([0.30, 0.36, 0.45])
    return np.append(soft + level * (stiff - soft), 1.0)


def add_compliant_layer(plant, scene_graph, pad_id, table_body, table_ids,
                        surface: SurfaceConfig, pad_size: np.ndarray,
                        largest_force: float = 0.0) -> float:
    """The compliant surface (module docstring): the pad ``pad_id`` given the modulus
    of ``surface.pad_stiffness``, the table's geometries ``table_ids`` kept out of
    contact with it (Drake's collision filter), and on ``table_body`` either one
    compliant box per strip of ``surface.strips()``, its top on the table frame's
    z = 0, with a coloured skin drawn over it (MATERIAL_SKIN), or the curved shape of
    ``surface.shape`` (station.surface_shapes), drawn in its stiffness's colour.
    Returns the (first strip's) modulus (Pa)."""
    from pydrake.geometry import (
        AddCompliantHydroelasticProperties,
        AddContactMaterial,
        AddRigidHydroelasticProperties,
        Box,
        ProximityProperties,
        RoleAssign,
    )
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import CoulombFriction

    friction = CoulombFriction(surface.mu_static, surface.mu_dynamic)

    def material(props: ProximityProperties) -> ProximityProperties:
        AddContactMaterial(dissipation=surface.hunt_crossley_dissipation,
                           friction=friction, properties=props)
        props.AddProperty("material", "relaxation_time", surface.relaxation_time)
        return props

    pad = material(ProximityProperties())
    if surface.shape == "plane":
        AddCompliantHydroelasticProperties(float(min(pad_size)), pad_hydroelastic_modulus(
            surface.pad_stiffness, pad_size, surface.reference_force, largest_force,
            "surface.pad_stiffness"), pad)
    else:       # under a shape the pad is rigid (surface_shapes' docstring)
        AddRigidHydroelasticProperties(float(min(pad_size)), pad)
    scene_graph.AssignRole(plant.get_source_id(), pad_id, pad, RoleAssign.kReplace)
    _keep_table_out_of_pad_contact(scene_graph, [pad_id], table_ids)
    if surface.shape != "plane":
        modulus = shape_hydroelastic_modulus(surface, pad_size, largest_force)
        shape, X_TS = shape_geometry(surface)
        props = material(ProximityProperties())
        AddCompliantHydroelasticProperties(
            SHAPE_RESOLUTION[surface.shape] * surface.radius, modulus, props)
        plant.RegisterCollisionGeometry(table_body, X_TS, shape, surface.shape, props)
        plant.RegisterVisualGeometry(table_body, X_TS, shape, surface.shape,
                                     _strip_colour(surface.stiffness))
        return modulus
    size_x, thickness = surface.layer_size[0], surface.layer_thickness
    moduli = []
    for i, (y_from, y_to, stiffness, field) in enumerate(surface.strips()):
        modulus = layer_hydroelastic_modulus(stiffness, pad_size,
                                             surface.strip_field_depth(y_from, y_to),
                                             largest_force, field, surface.pad_stiffness)
        props = material(ProximityProperties())
        AddCompliantHydroelasticProperties(thickness, modulus, props)
        y_mid = (y_from + y_to) / 2
        plant.RegisterCollisionGeometry(
            table_body, RigidTransform([0.0, y_mid, -thickness / 2]),
            Box(size_x, y_to - y_from, thickness), f"compliant_layer_{i}", props)
        plant.RegisterVisualGeometry(
            table_body, RigidTransform([0.0, y_mid, -MATERIAL_SKIN / 2 + 1e-4]),
            Box(size_x, y_to - y_from, MATERIAL_SKIN), f"compliant_layer_{i}",
            _strip_colour(stiffness))
        moduli.append(modulus)
    return moduli[0]
