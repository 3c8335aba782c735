"""Every signal of a TJ-HIC run, logged with Drake's LogVectorOutput, saved as log.npz.

The signals are stacked by a Multiplexer into one vector that one logger records, so
the log has one time vector ``t``. In
``log.npz`` each signal is an array of shape (N, size) under its name, next to ``t``
(N,), and ``meta`` (a JSON string: for each signal its units, size and meaning). Poses
are 12-vectors [p; n; s; a] (tjhic_drake.task_space); task vectors are in the paper's
order [x y z α β γ].

Rows. A row is sampled at time t, before that tick's updates: q, v, X, z, F_e and
f_contact are those of the state at t; tau_command, tau_applied, y_err and X_r are what
the controller computed from that same state (at the end of the previous tick, when the
plant's step to t was done), the torque the plant applies over [t, t + T). So τ can be
recomputed from a row alone (tests/test_tjhic_controller.py does), but for the task
damping's term, which also needs Ẋ_r.

Each signal's columns are named in ``meta`` (``components``, :func:`component_names`):
``F_e`` f_x … τ_z, ``X`` p_x p_y p_z n_x … a_z, ``q`` q1 … qn, and so on. Read it back
with :func:`load_log`; ``scripts/export_log.py LOG.npz --csv`` writes it as one CSV
table, a column per component (``F_e.f_x``, ``q.q3``, ...).
"""

import dataclasses as dc
import json
from pathlib import Path

import numpy as np
from pydrake.systems.framework import Context, DiagramBuilder, TriggerType
from pydrake.systems.primitives import LogVectorOutput, Multiplexer

from tjhic_drake.task_space import TASK_AXES

#: name → (units, meaning), in the order they are saved.
SIGNALS = {
    "F_e": ("N, N·m", "contact wrench the end-effector exerts, as the HICM sees it "
                      "(sensor, after filter/noise/bias), about E, in W"),
    "f_contact": ("N", "true force the pad exerts on the surface (ContactResults), in W"),
    "F_d": ("N, N·m", "desired contact wrench (CTGM)"),
    "S": ("1", "diagonal of the selection matrix (1 position, 0 force)"),
    "X": ("m, 1", "end-effector pose [p; n; s; a] (FKM)"),
    "X_d": ("m, 1", "desired pose (CTGM)"),
    "Xdot_d": ("m/s, rad/s", "desired velocity (CTGM)"),
    "X_r": ("m, 1", "hybrid-impedance reference pose (HICM) that the same row's "
                    "tau_command was computed from (the ATJCM's X_r_used)"),
    "q": ("rad", "joint positions"),
    "v": ("rad/s", "joint velocities"),
    "tau_command": ("N·m", "joint torque commanded by the ATJCM, before saturation"),
    "tau_applied": ("N·m", "joint torque applied to the arm, after saturation"),
    "z": ("rad or m", "additional-task values Z = g(q)"),
    "z_d": ("rad or m", "additional-task references Z_d"),
    "y_err": ("m, rad", "augmented task error ỹ = Y_d − Y (ATJCM)"),
    "sigma_min": ("mixed", "smallest singular value of the augmented Jacobian (FKM)"),
    "sigma_min_e": ("mixed", "smallest singular value of the end-effector Jacobian J_e "
                    "(FKM)"),
    "contact_stiffness": ("N/m", "the surface's stiffness k̂ the HICM estimates on each "
                          "translational axis of the task frame C, from force against "
                          "penetration since touchdown (0: no estimate; its contact "
                          "damping schedule, hicm.py)"),
    "task_frame": ("1", "the moving task frame's R_WC, column by column (task.frame "
                        "surface_normal; controller.surface_frame)"),
}


_WRENCH = ["f_x", "f_y", "f_z", "τ_x", "τ_y", "τ_z"]
_TWIST = ["v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"]
_POSE = ["p_x", "p_y", "p_z"] + [f"{c}_{a}" for c in "nsa" for a in "xyz"]
_TASK = list(TASK_AXES)
#: Column names of the signals whose layout is fixed; the others are numbered
#: (component_names).
_COMPONENTS = {"F_e": _WRENCH, "F_d": _WRENCH, "f_contact": ["f_x", "f_y", "f_z"],
               "S": _TASK, "X": _POSE, "X_d": _POSE, "X_r": _POSE, "Xdot_d": _TWIST,
               "sigma_min": ["σ_min"], "sigma_min_e": ["σ_min"],
               "contact_stiffness": ["k_x", "k_y", "k_z"]}
#: The prefix of the numbered signals' columns (1-based, as the paper's q2).
_NUMBERED = {"q": "q", "v": "v", "tau_command": "τ", "tau_applied": "τ", "z": "z",
             "z_d": "z", "y_err": "ỹ"}


def component_names(name: str, size: int) -> list:
    """The names of signal ``name``'s ``size`` columns (module docstring): the task
    vectors' [x y z α β γ] order, a wrench's f and τ, a pose's [p; n; s; a]; joint
    signals numbered from 1; y_err the task's six, then the additional tasks'."""
    if name in _COMPONENTS and len(_COMPONENTS[name]) == size:
        return list(_COMPONENTS[name])
    if name == "y_err" and size >= 6:
        return [f"ỹ_{c}" for c in _TASK] + [f"ỹ_z{i + 1}" for i in range(size - 6)]
    prefix = _NUMBERED.get(name, name)
    return [f"{prefix}{i + 1}" for i in range(size)]


@dc.dataclass
class SignalLoggers:
    """The one logger of a diagram and the signals it records: ``sizes`` maps each
    signal's name to its width, in the order of the logged vector."""

    logger: object
    sizes: dict
    period: float

    @property
    def num_values(self) -> int:
        """Numbers logged per sample (all signals), without the time."""
        return sum(self.sizes.values())

    def extract(self, root_context: Context) -> dict:
        """{"t": (N,), name: (N, size), ...} of everything logged so far."""
        log = self.logger.FindLog(root_context)
        data = log.data()
        out = {"t": log.sample_times().copy()}
        start = 0
        for name, size in self.sizes.items():
            out[name] = data[start:start + size].T.copy()
            start += size
        return out


def add_signal_loggers(builder: DiagramBuilder, ports: dict, period: float,
                       forced: bool = False) -> SignalLoggers:
    """Logs each port of ``ports`` (name → OutputPort; names from SIGNALS) at ``period``:
    Drake's Multiplexer stacks them into one vector, which one LogVectorOutput records.
    (One logger, not one per signal: the Simulator pays a few µs per step for every
    system with a periodic event, whatever its period; docs/performance.md.) With
    ``forced`` the logger records only when it is told to (its ForcedPublish: the
    hardware loop logs after it has sent the tick's command)."""
    unknown = set(ports) - set(SIGNALS)
    if unknown:
        raise ValueError(f"no units/meaning declared for signals {sorted(unknown)}")
    names = [name for name in SIGNALS if ports.get(name) is not None]
    sizes = {name: ports[name].size() for name in names}
    mux = builder.AddNamedSystem("signals", Multiplexer(list(sizes.values())))
    for i, name in enumerate(names):
        builder.Connect(ports[name], mux.get_input_port(i))
    logger = (LogVectorOutput(mux.get_output_port(0), builder, {TriggerType.kForced})
              if forced else LogVectorOutput(mux.get_output_port(0), builder, period))
    logger.set_name("signal_log")
    return SignalLoggers(logger, sizes, period)


def save_log(log: dict, path: "str | Path") -> Path:
    """Writes log.npz (compressed) with the signals' units, meanings and column names
    in ``meta``."""
    meta = {name: {"units": SIGNALS[name][0], "meaning": SIGNALS[name][1],
                   "size": int(log[name].shape[1]),
                   "components": component_names(name, int(log[name].shape[1]))}
            for name in log if name != "t"}
    meta["t"] = {"units": "s", "meaning": "sample times", "size": 1}
    path = Path(path)
    with open(path, "wb") as f:     # a file object: numpy adds no ".npz" to the name
        np.savez_compressed(f, meta=json.dumps(meta, ensure_ascii=False), **log)
    return path


def load_log(path: "str | Path") -> tuple[dict, dict]:
    """(signals, meta) from a log.npz."""
    with np.load(path) as data:
        signals = {name: data[name] for name in data.files if name != "meta"}
        meta = json.loads(str(data["meta"]))
    return signals, meta
