"""Derives the ATJCM's gains (K_p, σ, task damping) for a scenario's arm by the
documented rule (tjhic_drake.controller.gain_rule) and prints them as YAML for
controller.atjcm (K_v: the scenario's joint damping, kept).

    python3 scripts/derive_gains.py diagrams/simulation_surface_cleaning.scenario.yaml \\
        [--scenario_name N] [--posture q1,...,qn] [--stiffness k1,...] [--sigma s1,...]
        [--zeta Z] [--zeta_force ZF] [--contact_stiffness KC]

Defaults: the scenario's initial_position as the posture, its present small-error
stiffness K_p σ / 2 and σ, ζ = 0.15 on every task coordinate and 0.5 on the force axes,
K_c = 100 kN/m (the stiffest surface the task must handle), Table 1's force impedance.
"""

import argparse
import sys

import numpy as np

from tjhic_drake.controller import make_arm_model
from tjhic_drake.controller.gain_rule import derive_atjcm_gains
from tjhic_drake.errors import TjhicDrakeError
from tjhic_drake.run.scenario import load_scenario


def floats(text: str) -> list:
    return [float(x) for x in text.split(",")]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario_file")
    parser.add_argument("--scenario_name", default=None)
    parser.add_argument("--scenario_text", default="{}")
    parser.add_argument("--posture", type=floats, default=None, help="rad, n angles")
    parser.add_argument("--stiffness", type=floats, default=None)
    parser.add_argument("--sigma", type=floats, default=None)
    parser.add_argument("--zeta", type=float, default=0.15)
    parser.add_argument("--zeta_force", type=float, default=0.5)
    parser.add_argument("--contact_stiffness", type=float, default=1e5)
    args = parser.parse_args()
    try:
        scenario = load_scenario(args.scenario_file, args.scenario_name, args.scenario_text)
        arm = make_arm_model(scenario.directives, scenario.station.end_effector_frame,
                             scenario.controller.controller_model)
    except TjhicDrakeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    config = scenario.controller
    n = arm.num_joints
    sigma = np.array(args.sigma or config.atjcm.sigma)
    stiffness = np.array(args.stiffness or 0.5 * np.array(config.atjcm.K_p) * sigma)
    q = np.array(args.posture or scenario.initial_position or np.zeros(n))
    S = np.asarray(scenario.task.selection[-1].S)
    force_axes = [i for i in range(6) if S[i] == 0]
    zeta = np.full(n, args.zeta)
    zeta[force_axes] = args.zeta_force
    for name, value in (("posture", q), ("stiffness", stiffness), ("sigma", sigma)):
        if value.shape != (n,):
            print(f"error: --{name} must have {n} entries (one per joint or task "
                  "coordinate)", file=sys.stderr)
            return 2
    gains = derive_atjcm_gains(
        arm, q, config.additional_tasks, stiffness, sigma, zeta, force_axes,
        args.contact_stiffness, (config.hicm.M_force[2], config.hicm.B_force[2]),
        config.control_period, config.atjcm.potential, config.atjcm.K_v)
    print(f"# task inertia Λ_ii:      {np.round(gains.task_inertia, 3).tolist()}")
    print(f"# task damping d_i:       {np.round(gains.task_damping, 1).tolist()}")
    print(f"# (JᵀDJ + K_v) T / M_jj:  {np.round(gains.explicit_damping, 3).tolist()}"
          "   (check the closed loop with scripts/modes.py)")
    print("atjcm:")
    print(f"  potential: {gains.atjcm.potential}")
    for name in ("K_p", "sigma", "K_v", "task_damping"):
        print(f"  {name}: {np.round(getattr(gains.atjcm, name), 1).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
