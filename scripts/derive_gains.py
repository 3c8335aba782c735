"""Derives the ATJCM's gains (K_p, σ, task damping) for a scenario's arm by the
documented rule (tjhic_drake.controller.gain_rule) and prints them as YAML for
controller.atjcm.

    python3 scripts/derive_gains.py diagrams/simulation_surface_cleaning.scenario.yaml \\
        [--scenario_name N] [--posture q1,...,qn] [--stiffness k1,...] [--sigma s1,...]
        [--zeta Z] [--zeta_force ZF] [--contact_stiffness KC] [--max_omega_T W]
        [--joint_damping_ratio ZQ]

Defaults: the scenario's initial_position as the posture, its present small-error
stiffness K_p σ / 2 and σ, ζ = 0.15 on every task coordinate and 0.5 on the force axes,
K_c = 100 kN/m (the stiffest surface the task must handle), Table 1's force impedance,
the rule's cap ω T ≤ 0.7, and the scenario's joint damping K_v (--joint_damping_ratio:
the rule's instead). For a new arm (docs/own_arm.md):

    python3 scripts/derive_gains.py diagrams/simulation_surface_cleaning.scenario.yaml \
        --scenario_name panda --stiffness 1e5,1e5,1e5,27000,27000,27000,20000 \
        --sigma 50,50,50,60,60,60,100 --joint_damping_ratio 0.02
"""

import sys

import numpy as np

from tjhic_drake.controller import scenario_arm_model
from tjhic_drake.controller.gain_rule import derive_atjcm_gains
from tjhic_drake.errors import config_error
from tjhic_drake.run.cli import floats, run_main, scenario_tool_parser
from tjhic_drake.run.scenario import load_scenario


#: Above this (Jᵀ D J + K_v)_jj T / M_jj, a joint's sampled damper is likely unstable:
#: REDIESTRO's largest, 1.04 (joint 6), is damped in the closed loop (docs/contact.md);
#: the xArm7 at 1.43 (joint 6, REDIESTRO's stiffness) went into a limit cycle before
#: contact (docs/own_arm.md).
EXPLICIT_DAMPING_WARNING = 1.1


def make_parser():
    parser = scenario_tool_parser(__doc__.splitlines()[0])
    parser.add_argument("--posture", type=floats, default=None, help="rad, n angles")
    parser.add_argument("--stiffness", type=floats, default=None)
    parser.add_argument("--sigma", type=floats, default=None)
    parser.add_argument("--zeta", type=float, default=0.15)
    parser.add_argument("--zeta_force", type=float, default=0.5)
    parser.add_argument("--contact_stiffness", type=float, default=1e5)
    parser.add_argument("--max_omega_T", type=float, default=0.7)
    parser.add_argument("--joint_damping_ratio", type=float, default=None)
    return parser


def main(args) -> int:
    scenario = load_scenario(args.scenario_file, args.scenario_name, args.scenario_text)
    arm = scenario_arm_model(scenario)
    config = scenario.controller
    n = arm.num_joints
    sigma = np.array(args.sigma or config.atjcm.sigma)
    K_p = np.array(config.atjcm.K_p)
    q = np.array(args.posture or scenario.initial_position or np.zeros(n))
    for name, value in (("posture", q), ("sigma", sigma),
                        ("stiffness", np.array(args.stiffness or K_p))):
        if value.shape != (n,):
            raise config_error(f"--{name}", value.tolist(), f"must have {n} entries (one "
                               "per joint or task coordinate)")
    stiffness = np.array(args.stiffness or 0.5 * K_p * sigma)
    S = np.asarray(scenario.task.selection[-1].S)
    force_axes = [i for i in range(6) if S[i] == 0]
    zeta = np.full(n, args.zeta)
    zeta[force_axes] = args.zeta_force
    gains = derive_atjcm_gains(
        arm, q, config.additional_tasks, stiffness, sigma, zeta, force_axes,
        args.contact_stiffness, (config.hicm.M_force[2], config.hicm.B_force[2]),
        config.control_period, config.atjcm.potential,
        None if args.joint_damping_ratio is not None else config.atjcm.K_v,
        args.max_omega_T, args.joint_damping_ratio or 0.0)
    print(f"# sigma_min at the posture: {gains.sigma_min:.4f}")
    print(f"# small-error stiffness K_t: {np.round(gains.stiffness, 1).tolist()}"
          + (f"   (capped: {np.flatnonzero(gains.capped).tolist()})"
             if gains.capped.any() else ""))
    print(f"# ω_i T with the contact:   {np.round(gains.omega_T, 3).tolist()}")
    print(f"# task inertia Λ_ii:      {np.round(gains.task_inertia, 3).tolist()}")
    print(f"# task damping d_i:       {np.round(gains.task_damping, 1).tolist()}")
    print(f"# (JᵀDJ + K_v) T / M_jj:  {np.round(gains.explicit_damping, 3).tolist()}"
          "   (check the closed loop with scripts/modes.py)")
    for j in np.flatnonzero(gains.explicit_damping > EXPLICIT_DAMPING_WARNING):
        print(f"# warning: joint {j + 1}'s damper is {gains.explicit_damping[j]:.2f} T / M_jj "
              f"(> {EXPLICIT_DAMPING_WARNING}): too stiff a damper for the period, likely "
              "unstable; lower --stiffness (or --contact_stiffness) on the axes that move "
              "this joint (docs/own_arm.md)", file=sys.stderr)
    print("atjcm:")
    print(f"  potential: {gains.atjcm.potential}")
    for name in ("K_p", "sigma", "K_v", "task_damping"):
        print(f"  {name}: {np.round(getattr(gains.atjcm, name), 2).tolist()}")
    return 0


if __name__ == "__main__":
    run_main(main, make_parser())
