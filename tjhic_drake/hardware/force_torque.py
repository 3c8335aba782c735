"""The wrist sensor on LCM: its wrench F_e (the paper's order [f; τ], in W about E, N
and N·m) as Drake's ``lcmt_force_torque`` message, and back. Drake ships the message but
no systems for it; the two loops encode and decode it themselves (a Python message in a
Drake system's abstract state is deep-copied at every update: the control period has no
room for that).
"""

import drake
import numpy as np

def wrench_message(wrench: np.ndarray, t: float) -> drake.lcmt_force_torque:
    """The wrench as an lcmt_force_torque stamped ``t`` (s; the message's µs)."""
    message = drake.lcmt_force_torque()
    message.timestamp = int(round(t * 1e6))
    message.fx, message.fy, message.fz, message.tx, message.ty, message.tz = (
        float(value) for value in wrench)
    return message


def message_wrench(message: drake.lcmt_force_torque) -> np.ndarray:
    """The wrench of an lcmt_force_torque."""
    return np.array([message.fx, message.fy, message.fz,
                     message.tx, message.ty, message.tz])
