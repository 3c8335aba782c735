"""The two driver message sets, as Drake ships them: drake-franka-driver's torque mode
(lcmt_panda_status / lcmt_panda_command; Drake's PandaStatusSender and
PandaCommandReceiver with PandaControlMode.kTorque) and
drake-iiwa-driver's joint torque (lcmt_iiwa_status / lcmt_iiwa_command, the Iiwa*
systems with IiwaControlMode.kTorqueOnly). Each is used with the arm's own number of
joints.

What the station (which stands for the driver) and the controller need of either:

    status:  a sender with inputs position_measured, velocity, torque_commanded (the
             station's side); the message's position and velocity fields, which the
             controller's loop reads itself (tjhic_drake.hardware.controller_client: it
             fills the periods of a lost status from the two it has)
    command: a receiver with inputs the message and position_measured, output torque
             (the station's side); the message the controller's loop encodes
             (command_message: the stamp of the status it answers)
"""

import dataclasses as dc
import struct
import typing

import drake
import numpy as np
from pydrake.manipulation import (
    IiwaCommandReceiver,
    IiwaControlMode,
    IiwaStatusSender,
    PandaCommandReceiver,
    PandaControlMode,
    PandaStatusSender,
)


@dc.dataclass(frozen=True)
class DriverMessages:
    """One driver's message set.

    Attributes:
        name: "panda" or "iiwa".
        status_type, command_type: the lcmt message classes.
        status_channel, command_channel: the driver's own channel names.
        velocity_port: the name of the joint velocity on the status systems.
        make_status_sender, make_command_receiver: n → the Drake system (the
            station's side).
        position_field, velocity_field: the status message's joint positions and
            velocities.
    """

    name: str
    status_type: type
    command_type: type
    status_channel: str
    command_channel: str
    velocity_port: str
    make_status_sender: typing.Callable
    make_command_receiver: typing.Callable
    position_field: str = "joint_position"
    velocity_field: str = "joint_velocity"
    #: the status sender's inputs the station leaves unconnected in torque mode and
    #: fills with the measured position (iiwa: position_commanded is required)
    position_commanded_port: typing.Optional[str] = None
    #: status.robot_mode values in which the arm takes no torque command (the Franka's
    #: reflex, user stop, error recovery), with what each means
    stopped_modes: typing.Dict[int, str] = dc.field(default_factory=dict)

    def stopped(self, status) -> str:
        """"" or why the driver's status says the arm takes no command."""
        mode = getattr(status, "robot_mode", None)
        return self.stopped_modes.get(mode, "") if mode is not None else ""


DRIVER_MESSAGES = {
    "panda": DriverMessages(
        "panda", drake.lcmt_panda_status, drake.lcmt_panda_command, "PANDA_STATUS",
        "PANDA_COMMAND", "velocity_measured", PandaStatusSender,
        lambda n: PandaCommandReceiver(n, PandaControlMode.kTorque),
        stopped_modes={
            drake.lcmt_panda_status.kReflex: "robot_mode kReflex: the Franka's own "
            "reflex stopped it (a collision or a limit of libfranka's)",
            drake.lcmt_panda_status.kUserStopped: "robot_mode kUserStopped: the user "
            "stop was pressed",
            drake.lcmt_panda_status.kAutomaticErrorRecovery: "robot_mode "
            "kAutomaticErrorRecovery: the Franka is recovering from an error"}),
    "iiwa": DriverMessages(
        "iiwa", drake.lcmt_iiwa_status, drake.lcmt_iiwa_command, "IIWA_STATUS",
        "IIWA_COMMAND", "velocity_estimated", IiwaStatusSender,
        lambda n: IiwaCommandReceiver(n, IiwaControlMode.kTorqueOnly),
        position_field="joint_position_measured", velocity_field="joint_velocity_estimated",
        position_commanded_port="position_commanded"),
}


def driver_messages(config) -> DriverMessages:
    """The message set of a HardwareConfig, its channels as configured."""
    messages = DRIVER_MESSAGES[config.driver]
    return dc.replace(messages,
                      status_channel=config.status_channel or messages.status_channel,
                      command_channel=config.command_channel or messages.command_channel)


def command_message(messages: DriverMessages, torque, utime: int):
    """The torque command of ``messages``'s driver, stamped ``utime`` (µs): the fields
    Drake's PandaCommandSender (kTorque) and IiwaCommandSender (kTorqueOnly) set
    (tests/test_hardware.py compares them), with the stamp of the status the command
    answers. drake-franka-driver drops a command whose stamp is more than its
    --expire_sec from its own clock, which also stamps the status: Drake's senders stamp
    the diagram's time, the controller's own clock, which starts at 0."""
    message = messages.command_type()
    message.utime = int(utime)
    torque = [float(value) for value in torque]
    message.joint_torque = torque
    if messages.name == "panda":
        message.num_joint_position = message.num_joint_velocity = 0
        message.num_joint_torque = len(torque)
        message.control_mode_expected = drake.lcmt_panda_status.CONTROL_MODE_TORQUE
    else:
        message.num_joints = 0
        message.num_torques = len(torque)
    return message


class CommandEncoder:
    """command_message(...).encode() for one driver and n joints, in a few µs: the
    message's bytes are its fixed parts around the stamp and the torques, found once
    from two encodings of command_message and checked against a third (the control
    period has no room for the generic encoder's 20 µs)."""

    def __init__(self, messages: DriverMessages, n: int):
        probe = [1.0 + 1e-3 * (j + 1) for j in range(n)]
        data = command_message(messages, probe, 0).encode()
        torques = struct.pack(f">{n}d", *probe)
        at = data.index(torques)
        stamp = struct.pack(">q", 0)
        if data[8:16] != stamp:       # the fingerprint, then utime: both messages' layout
            raise ValueError(f"{messages.command_type.__name__}: utime is not first")
        self._head, self._middle, self._tail = data[:8], data[16:at], data[at + 8 * n:]
        self._stamp = struct.Struct(">q")
        check = [-2.5 + 0.1 * j for j in range(n)]
        if self.encode(check, 123456789) != command_message(
                messages, check, 123456789).encode():
            raise ValueError(f"{messages.command_type.__name__}: the layout did not hold")

    def encode(self, torque, utime: int) -> bytes:
        return b"".join((self._head, self._stamp.pack(int(utime)), self._middle,
                         np.asarray(torque, dtype=">f8").tobytes(), self._tail))
