"""What the station is built from (scenario field ``station``)."""

import dataclasses as dc

from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_nonnegative
from tjhic_drake.station.joint_friction import JointFrictionConfig
from tjhic_drake.station.wrist_force_sensor import ForceSensorConfig


@dc.dataclass
class StationConfig:
    """Which parts of the scene play which role, and the hardware's own models.

    Attributes:
        robot_model: model instance name of the arm; its actuated joints, in order, are the
            controlled joints q, and the station's ports are named after it. Required
            when the directives hold the arm (REDIESTRO's scenarios: ``rediestro``);
            empty with a scenario ``arm``: named after it (``panda``, or the model
            file's name).
        end_effector_frame: scoped name of the tool centre point frame E.
        sensor_child_frame: scoped name of the frame welded to the arm's flange whose weld
            joint carries the force/torque sensor reading (child side = the tool).
        pad_body: scoped name of the body with the compliant pad geometry.
        table_body: scoped name of the body with the rigid surface geometry.
        force_sensor: the wrist sensor model (weight compensation, filter, noise, bias).
        joint_friction: unmodeled friction added to the simulated arm's joints (the
            controller does not know about it); empty by default.
        actuation_delay: s, the transport delay of a real arm's driver between the
            controller's torque command and the torque the arm applies (a whole number
            of plant steps; 0, the default, is the paper's ideal sampled controller).
            The station delays its ``<arm>.actuation`` input by it (Drake's
            DiscreteTimeDelay at the plant's step). A real driver adds about one control
            period (the Franka's FCI at 1 kHz, a UR at 500 Hz); the gain rule and the
            modal analysis account for it (docs/rates.md).
    """

    robot_model: str = ""
    end_effector_frame: str = "eraser_pad::pad_contact"
    sensor_child_frame: str = "eraser_pad::pad_mount"
    pad_body: str = "eraser_pad::pad"
    table_body: str = "table::table_top"
    force_sensor: ForceSensorConfig = dc.field(default_factory=ForceSensorConfig)
    joint_friction: JointFrictionConfig = dc.field(default_factory=JointFrictionConfig)
    actuation_delay: float = 0.0

    def validate(self, field: str) -> None:
        """Checks every field; the names are looked up in the model once it is built."""
        for name in ("end_effector_frame", "sensor_child_frame", "pad_body", "table_body"):
            if not getattr(self, name):
                raise config_error(f"{field}.{name}", getattr(self, name),
                                   "must name a part of the scene")
        self.force_sensor.validate(f"{field}.force_sensor")
        self.joint_friction.validate(f"{field}.joint_friction")
        require_nonnegative(f"{field}.actuation_delay", self.actuation_delay, "s",
                            " (0: none; a whole number of plant steps)")
