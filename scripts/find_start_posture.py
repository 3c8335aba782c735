"""Finds a start posture for a scenario's arm: the pad facing straight down (its z axis,
the outward normal of its face, along −z of the world) with the centre of its face at a
given point, as close as the arm allows to a nominal posture. Prints it as YAML for
``initial_position``, with σ_min of the augmented Jacobian there, the distance of each
joint from its limits and the additional tasks' values there (the targets that hold
them where they start).

    python3 scripts/find_start_posture.py diagrams/simulation_surface_cleaning.scenario.yaml \\
        --scenario_name panda --point 0.5,0,0.15 [--nominal q1,...,qn] [--yaw_deg Y]

Drake's InverseKinematics (a position and an orientation constraint, a quadratic cost to
the nominal posture, joint limits), solved by Drake's default solver for it from several
seeds: the nominal, the middle of the joint limits and eight postures drawn within them
(a nominal outside the limits, such as zeros on the Jaco, is no dead end). The nominal
defaults to the scenario's initial_position, else the middle of the limits. A point
beyond the arm's reach (run.checks.reach_sphere) is said to be unreachable; one within
it that no seed reaches, "not found from these seeds". It also prints the additional
tasks with their targets set to their values there, as YAML to paste.
"""

import sys

import numpy as np
import yaml
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve
from tjhic_drake.controller.additional_tasks import FramePositionTask, PostureTask
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.errors import config_error
from tjhic_drake.run.checks import check_additional_task_count, check_pad_mount, reach_sphere
from tjhic_drake.run.cli import docstring_summary, floats, run_main, scenario_tool_parser
from tjhic_drake.run.scenario import load_scenario


def make_parser():
    parser = scenario_tool_parser(docstring_summary(__doc__))
    parser.add_argument("--point", type=floats, required=True,
                        help="m, x,y,z in W of the centre of the pad's face")
    parser.add_argument("--nominal", type=floats, default=None,
                        help="rad, the posture to stay close to (default: the scenario's "
                             "initial_position, else the middle of the joint limits)")
    parser.add_argument("--yaw_deg", type=float, default=None,
                        help="the pad's yaw about the world's z (default: free)")
    return parser


def main(args) -> int:
    scenario = load_scenario(args.scenario_file, args.scenario_name, args.scenario_text)
    arm = scenario.arm_model()
    check_pad_mount(scenario, arm)          # a sideways pad: refused before any search
    check_additional_task_count(scenario, arm.num_joints)
    plant, n = arm.plant, arm.num_joints
    low, high = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    middle = np.where(np.isfinite(low) & np.isfinite(high), (low + high) / 2, 0.0)
    nominal = np.array(args.nominal or scenario.initial_position or middle, dtype=float)
    if nominal.shape != (n,):
        raise config_error("--nominal", nominal.tolist(), f"must have {n} entries, one "
                           "per joint")
    if len(args.point) != 3:
        raise config_error("--point", args.point, "must be x,y,z in m")
    ik = InverseKinematics(plant)
    E = arm.end_effector_frame
    point = np.asarray(args.point, dtype=float)
    ik.AddPositionConstraint(E, [0, 0, 0], plant.world_frame(), point, point)
    if args.yaw_deg is None:
        ik.AddAngleBetweenVectorsConstraint(E, [0, 0, 1], plant.world_frame(), [0, 0, -1],
                                            0.0, 1e-6)
    else:
        R_WE = RotationMatrix.MakeZRotation(np.radians(args.yaw_deg)) \
            @ RotationMatrix.MakeXRotation(np.pi)
        ik.AddOrientationConstraint(E, RotationMatrix(), plant.world_frame(), R_WE, 1e-6)
    q = ik.q()
    ik.prog().AddQuadraticErrorCost(np.eye(n), nominal, q)
    rng = np.random.default_rng(0)
    box_low, box_high = np.maximum(low, -np.pi), np.minimum(high, np.pi)
    seeds = [nominal, middle] + [rng.uniform(box_low, box_high) for _ in range(8)]
    best = None
    for seed in seeds:
        ik.prog().SetInitialGuess(q, seed)
        result = Solve(ik.prog())
        if result.is_success() and (best is None or result.get_optimal_cost()
                                    < best.get_optimal_cost()):
            best = result
    if best is None:
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, np.clip(nominal, low, high))
        sphere = reach_sphere(plant, context, E)
        if sphere is not None and np.linalg.norm(point - sphere[0]) > sphere[1]:
            print(f"error: --point {point.tolist()} is unreachable: "
                  f"{np.linalg.norm(point - sphere[0]):.3f} m from the arm's first joint, "
                  f"beyond its reach ({sphere[1]:.3f} m); choose a nearer point",
                  file=sys.stderr)
        else:
            print(f"error: --point {point.tolist()}: no posture with the pad facing down "
                  f"found from {len(seeds)} seeds (the nominal, the middle of the joint "
                  f"limits, 8 drawn within them; the point is within the arm's reach); "
                  f"try another --nominal near the posture you expect, or --yaw_deg",
                  file=sys.stderr)
        return 1
    q0 = best.GetSolution(q)
    fkm = ForwardKinematicsModule(plant, E, scenario.controller.additional_tasks)
    context = fkm.CreateDefaultContext()
    fkm.GetInputPort("state").FixValue(context, np.concatenate((q0, np.zeros(n))))
    sigma = fkm.GetOutputPort("sigma_min").Eval(context)[0]
    z = fkm.GetOutputPort("z").Eval(context)
    margin = np.minimum(q0 - plant.GetPositionLowerLimits(),
                        plant.GetPositionUpperLimits() - q0)
    print(f"# sigma_min of the augmented Jacobian: {sigma:.4f}")
    print(f"# distance to the joint limits, rad: {np.round(margin, 3).tolist()}")
    if z.size:
        print(f"# the additional tasks there (their targets): {np.round(z, 6).tolist()}")
    print(f"initial_position: [{', '.join(f'{x:.12f}' for x in q0)}]")
    tasks = [_with_target(task, float(value)) for task, value in
             zip(scenario.controller.additional_tasks, z)]
    if tasks:
        print("# the additional tasks held where the arm starts (paste under controller:)")
        print("controller:\n  additional_tasks:\n" + "\n".join(f"  - {t}" for t in tasks))
    return 0


def _with_target(task, target: float) -> str:
    """The YAML of ``task`` (a PostureTask or FramePositionTask) with ``target``."""
    if isinstance(task, PostureTask):
        return f"!PostureTask {{joint: {task.joint}, target: {target:.9f}}}"
    assert isinstance(task, FramePositionTask)
    axis = yaml.safe_dump([float(a) for a in task.axis], default_flow_style=True).strip()
    return (f"!FramePositionTask {{frame: '{task.frame}', axis: {axis}, "
            f"target: {target:.9f}}}")


if __name__ == "__main__":
    run_main(main, make_parser())
