"""A static press test of the pad against the table, to measure the contact stiffness.

A rigid ram slides on a vertical prismatic joint above the table; the pad is welded under
it exactly as it is welded under the arm's flange (so the weld carries the wrist sensor's
reading). A constant actuator force presses the ram down; after it settles, the contact
force (from Drake's ContactResults) and the penetration of the pad's face below the table
top are read. ``scripts/measure_pad_stiffness.py`` prints the result for a scenario's
surface; the tests use it to check the effective stiffness and the sensor's sign.
"""

import copy
import dataclasses as dc

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from tjhic_drake.models import make_parser
from tjhic_drake.station.contact_model import SurfaceConfig, apply_surface_config

PAD_URL = "package://tjhic_drake/eraser_pad/eraser_pad.sdf"
TABLE_URL = "package://tjhic_drake/table/table_plane.sdf"   # as in the main scene
BOX_TABLE_URL = "package://tjhic_drake/table/table.sdf"
RAM_MASS = 1.0  # kg


@dc.dataclass
class PressResult:
    """One static press: forces in N, lengths in m."""

    push_force: float          # actuator force on the ram, downwards
    contact_force_W: np.ndarray  # force of the table on the pad (ContactResults), in W
    contact_moment_E_W: np.ndarray  # its moment about the pad's face centre E, in W
    penetration: float         # depth of E below the table top
    settled_speed: float       # |ram speed| at the end (m/s), to check it is static


class PressRig:
    """The ram, the pad and the table in their own diagram (no arm).

    Args:
        surface: the contact properties (stiffness, friction, dissipation).
        plant_config: the plant's time step and contact approximation.
        tilt_rpy: orientation of the ram, roll-pitch-yaw (rad), applied on top of "pad
            facing down"; a small tilt presses on an edge of the pad.
        table_url: the table model (its top at z = 0): the plane contact of the main
            scene, or BOX_TABLE_URL for the finite box.
    """

    def __init__(self, surface: SurfaceConfig, plant_config: MultibodyPlantConfig,
                 tilt_rpy=(0.0, 0.0, 0.0), table_url: str = TABLE_URL):
        builder = DiagramBuilder()
        # Unsampled output ports: the contact results and the weld's reaction are those
        # of the state the rig settled in, not of the step before it.
        config = copy.copy(plant_config)
        config.use_sampled_output_ports = False
        plant, scene_graph = AddMultibodyPlant(config, builder)
        parser = make_parser(plant)
        (pad,) = parser.AddModels(url=PAD_URL)
        parser.AddModels(url=table_url)
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top"))
        ram = plant.AddRigidBody("ram", plant.AddModelInstance("press_rig"), SpatialInertia(
            RAM_MASS, np.zeros(3), UnitInertia.SolidCube(0.05)))
        X_WG = RigidTransform(RollPitchYaw(np.pi + tilt_rpy[0], tilt_rpy[1], tilt_rpy[2]),
                              [0.0, 0.0, 0.3])
        guide = plant.AddFrame(FixedOffsetFrame("guide", plant.world_frame(), X_WG))
        down_G = X_WG.rotation().inverse() @ np.array([0.0, 0.0, -1.0])
        self.slider = plant.AddJoint(PrismaticJoint(
            "slider", guide, ram.body_frame(), down_G))
        plant.AddJointActuator("press", self.slider)
        mount = plant.GetFrameByName("pad_mount", pad)
        self.sensor_joint = plant.WeldFrames(ram.body_frame(), mount)
        self.pad_body = plant.GetBodyByName("pad", pad)
        self.modulus = apply_surface_config(
            plant, scene_graph, self.pad_body, plant.GetBodyByName("table_top"), surface)
        plant.Finalize()
        default_context = plant.CreateDefaultContext()
        #: N, weight of the ram and the pad (the contact carries it on top of the push)
        self.moving_weight = -plant.gravity_field().gravity_vector()[2] * (
            RAM_MASS + self.pad_body.get_mass(default_context))
        self.plant = plant
        self.scene_graph = scene_graph
        self.pad_contact = plant.GetFrameByName("pad_contact", pad)
        self._push = builder.AddSystem(ConstantVectorSource([0.0]))
        builder.Connect(self._push.get_output_port(), plant.get_actuation_input_port())
        self.builder = builder
        self.diagram = None

    def build(self):
        """Finishes the diagram (after adding any system under test to ``builder``)."""
        self.diagram = self.builder.Build()
        return self.diagram

    def press(self, push_force: float, duration: float = 1.0):
        """Presses with ``push_force`` (N, downwards on the ram) from first touch for
        ``duration`` s; returns (PressResult, root context)."""
        if self.diagram is None:
            self.build()
        context = self.diagram.CreateDefaultContext()
        plant_context = self.plant.GetMyContextFromRoot(context)
        self._push.get_mutable_source_value(
            self._push.GetMyContextFromRoot(context)).set_value([push_force])
        self.slider.set_translation(plant_context, self._touch_translation(plant_context))
        simulator = Simulator(self.diagram, context)
        simulator.AdvanceTo(duration)
        return self.read(context, push_force), context

    def _touch_translation(self, plant_context) -> float:
        """Slider translation (downwards) at which the pad's lowest corner touches the
        table top z = 0."""
        self.slider.set_translation(plant_context, 0.0)
        inspector = self.scene_graph.model_inspector()
        (geometry_id,) = self.plant.GetCollisionGeometriesForBody(self.pad_body)
        size = inspector.GetShape(geometry_id).size()
        X_WB = self.plant.EvalBodyPoseInWorld(plant_context, self.pad_body)
        X_BG = inspector.GetPoseInFrame(geometry_id)
        corners = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)
                            for sz in (-0.5, 0.5)]) * size
        lowest = min((X_WB @ X_BG @ corner)[2] for corner in corners)
        return lowest

    def read(self, context, push_force: float) -> PressResult:
        plant_context = self.plant.GetMyContextFromRoot(context)
        results = self.plant.get_contact_results_output_port().Eval(plant_context)
        (pad_geometry,) = self.plant.GetCollisionGeometriesForBody(self.pad_body)
        p_WE = self.pad_contact.CalcPoseInWorld(plant_context).translation()
        force, moment = np.zeros(3), np.zeros(3)
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            F_Ac_W = info.F_Ac_W()
            p_WC = info.contact_surface().centroid()
            # F_Ac_W acts on the body of geometry M; flip it if that is the table.
            sign = 1.0 if info.contact_surface().id_M() == pad_geometry else -1.0
            f = sign * F_Ac_W.translational()
            force += f
            moment += sign * F_Ac_W.rotational() + np.cross(p_WC - p_WE, f)
        return PressResult(
            push_force=push_force,
            contact_force_W=force,
            contact_moment_E_W=moment,
            penetration=-p_WE[2],
            settled_speed=abs(self.slider.get_translation_rate(plant_context)),
        )


def fit_stiffness(results: list[PressResult]) -> tuple[float, float]:
    """Least-squares line through (penetration, normal force): (slope N/m, offset N)."""
    delta = np.array([r.penetration for r in results])
    force = np.array([r.contact_force_W[2] for r in results])
    slope, offset = np.polyfit(delta, force, 1)
    return float(slope), float(offset)
