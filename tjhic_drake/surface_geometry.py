"""The surface's geometry as the controller and the metrics see it: its outward normal
at the point closest to the pad (``task.normal_from: model``), and its own coordinates
(u, v) over which a coverage path (``task.path: raster``) and the coverage metric are
laid out.

Frames: W world, T the table (surface) frame, placed as the station places it
(SurfaceConfig.placed_pose: height_offset, tilt); a shape's crown is at
(crown_x, crown_y, 0) of T, its centre (sphere) or axis (cylinder) a radius R below.

Surface coordinates (u, v), m:

* plane: u, v the surface frame's x, y (the table's centre at 0, 0);
* sphere: u, v the x, y offsets in T from the crown, the point the surface above
  them (a height map): z = √(R² − u² − v²) − R, area element R / √(R² − u² − v²);
* cylinder: u along its axis from the crown, v the arc length around it from the crown
  line (φ = v / R from the top, towards T's +y for an axis along x, +x for one along
  y), area element 1.

The shapes are those of station.surface_shapes (a mesh has no model normal here: use
``normal_from: force``).
"""

import math

import numpy as np
from pydrake.math import RigidTransform

#: The shapes this module describes (SurfaceConfig.shape).
MODEL_SHAPES = ("plane", "sphere", "cylinder")


class SurfaceGeometry:
    """A plane, sphere or cylinder placed in W (module docstring).

    Args:
        shape: "plane", "sphere" or "cylinder".
        X_WT: the surface frame's pose (as the station places it).
        radius, crown, cylinder_axis: SurfaceConfig's (ignored for a plane).
    """

    def __init__(self, shape: str, X_WT: RigidTransform, radius: float = 0.0,
                 crown=(0.0, 0.0), cylinder_axis: str = "x"):
        assert shape in MODEL_SHAPES, shape
        self.shape = shape
        self.X_WT = X_WT
        self.R = float(radius)
        self.crown = np.asarray(crown, dtype=float)
        self.axis = cylinder_axis
        R_WT = X_WT.rotation().matrix()
        self._R_WT = R_WT
        self._n_plane = R_WT[:, 2].copy()
        # the sphere's centre, or a point on the cylinder's axis, in W
        self._centre = X_WT @ np.array([self.crown[0], self.crown[1], -self.R])
        self._axis_W = R_WT[:, 0 if cylinder_axis == "x" else 1].copy()

    @classmethod
    def from_surface(cls, surface, X_WT_directives: RigidTransform) -> "SurfaceGeometry":
        """From a validated SurfaceConfig and the table frame's pose as the model
        directives weld it (placed here with SurfaceConfig.placed_pose)."""
        return cls(surface.shape, surface.placed_pose(X_WT_directives), surface.radius,
                   surface.crown, surface.cylinder_axis)

    @classmethod
    def from_scenario(cls, scenario, plant) -> "SurfaceGeometry | None":
        """The surface of ``scenario`` (validated) placed where the station places the
        table: the table body's pose in ``plant`` (the arm's model, with the scene's
        directives) at its default context; None for a mesh."""
        if scenario.surface.shape not in MODEL_SHAPES:
            return None
        from tjhic_drake.models import find_body

        table = find_body(plant, scenario.station.table_body, "station.table_body")
        return cls.from_surface(scenario.surface, plant.EvalBodyPoseInWorld(
            plant.CreateDefaultContext(), table))

    def normal_at(self, p_W: np.ndarray) -> np.ndarray:
        """The outward unit normal, in W, at the surface's point closest to p_W."""
        if self.shape == "plane":
            return self._n_plane
        d = np.asarray(p_W, dtype=float) - self._centre
        if self.shape == "cylinder":
            d = d - (d @ self._axis_W) * self._axis_W
        norm = math.sqrt(float(d @ d))
        return self._n_plane if norm < 1e-12 else d / norm

    def points(self, u: np.ndarray, v: np.ndarray) -> tuple:
        """(P, n, dA): the surface's points (N, 3) and outward normals (N, 3) in W at the
        surface coordinates (u, v) (arrays of N), and the area element of each (module
        docstring)."""
        u, v = np.asarray(u, dtype=float).ravel(), np.asarray(v, dtype=float).ravel()
        R, (cx, cy) = self.R, self.crown
        if self.shape == "plane":
            P_T = np.stack((u, v, np.zeros_like(u)), axis=1)
            n_T = np.tile([0.0, 0.0, 1.0], (u.size, 1))
            dA = np.ones_like(u)
        elif self.shape == "sphere":
            h = np.sqrt(np.maximum(R * R - u * u - v * v, 1e-12))
            P_T = np.stack((cx + u, cy + v, h - R), axis=1)
            n_T = np.stack((u, v, h), axis=1) / R
            dA = R / h
        else:
            phi = v / R
            s, c = np.sin(phi), np.cos(phi)
            if self.axis == "x":
                P_T = np.stack((cx + u, cy + R * s, R * c - R), axis=1)
                n_T = np.stack((np.zeros_like(u), s, c), axis=1)
            else:
                P_T = np.stack((cx + R * s, cy + u, R * c - R), axis=1)
                n_T = np.stack((s, np.zeros_like(u), c), axis=1)
            dA = np.ones_like(u)
        P = P_T @ self._R_WT.T + self.X_WT.translation()
        return P, n_T @ self._R_WT.T, dA
