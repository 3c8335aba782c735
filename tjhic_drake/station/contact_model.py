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
"""


import dataclasses as dc

import numpy as np

from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_nonnegative, require_positive, require_range


@dc.dataclass
class SurfaceConfig:
    """The surface the pad presses on (scenario field ``surface``).

    Attributes:
        stiffness: effective normal contact stiffness K_c of pad against table, N/m (the
            paper's "surface K", Table 1: 10000). The hydroelastic modulus of the pad is
            derived from it; see :func:`pad_hydroelastic_modulus`.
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
    """

    stiffness: float = 10000.0
    reference_force: float = 20.0
    height_offset: float = 0.0
    tilt_deg: float = 0.0
    mu_static: float = 0.5
    mu_dynamic: float = 0.4
    hunt_crossley_dissipation: float = 10.0
    relaxation_time: float = 0.02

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
                             largest_force: float = 0.0) -> float:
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
            "surface.stiffness", stiffness,
            f"is too soft for this pad: {force:g} N ({what}) would press it "
            f"{1000 * depth:.1f} mm deep, more than 80 % of half its thickness "
            f"({1000 * half:.1f} mm). Use a stiffness of at least "
            f"{force / (0.8 * half):.0f} N/m, a smaller force or a thicker pad")
    delta = reference_force / stiffness
    return half * reference_force / pressed_face_area_moment(delta, width, length)


def apply_surface_config(plant, scene_graph, pad_body, table_body,
                         surface: SurfaceConfig, largest_force: float = 0.0) -> float:
    """Sets the pad's hydroelastic modulus from ``surface.stiffness`` and the pair's
    friction and dissipation on both geometries; returns the modulus (Pa).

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
    modulus = pad_hydroelastic_modulus(
        surface.stiffness, inspector.GetShape(pad_ids[0]).size(),
        surface.reference_force, largest_force)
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
