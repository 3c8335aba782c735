"""The controller's gains for a scenario: ``controller.gains: derived`` (the gain rule,
tjhic_drake/controller/gain_rule.py, for the arm, the control period and the station's
transport delay, over the postures the task takes) or ``explicit``.

:func:`resolve_gains` is called once per run, with the controller's model of the arm
(tjhic_drake.run.execute.add_closed_loop). The design postures (:func:`task_postures`)
are the start and the pad's postures on the surface under each waypoint of the task
(a coverage path's: its centre, edges and corners, the pad facing the normal there)
(and halfway down to the first), found by Newton's method on the augmented task
[X; Z] = [X_contact; Z_d], the posture the controller itself converges to there.

A rate the rule cannot make stable is refused (ConfigurationError on
``controller.control_period``), naming the rate, why, and the slowest rate that works
for this arm with the same delay.
"""

import dataclasses as dc
import functools
import typing

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from tjhic_drake import kernels
from tjhic_drake.baselines.baseline_config import RaibertCraigConfig
from tjhic_drake.controller import ArmModel
from tjhic_drake.controller_slot import ControllerConfig
from tjhic_drake.controller.ctgm import facing_orientation
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.controller.arm_model import model_joint_damping
from tjhic_drake.controller.sampled_loop import fastest_dampable_mode
from tjhic_drake.controller.gain_rule import (
    CheckedCase,
    DerivedGains,
    NoStableGains,
    check_sampled_loop,
    derive_atjcm_gains,
    posture_kinematics,
)
from tjhic_drake.errors import ConfigurationError, config_error
from tjhic_drake.run.checks import MIN_START_SIGMA
from tjhic_drake.models import find_body
from tjhic_drake.task_space import TASK_AXES, pose_parts, pose_vector

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario

@dc.dataclass
class ResolvedGains:
    """The controller configuration a run uses, and how its gains came about.

    Attributes:
        controller: ``scenario.controller`` with every ATJCM gain filled in.
        derived: the gain rule's result (None with ``gains: explicit``).
    """

    controller: ControllerConfig
    derived: typing.Optional[DerivedGains] = None

    def summary(self) -> str:
        """One line for the console: where the gains came from and the check."""
        c = self.controller
        if self.derived is None:
            return f"gains: explicit (controller.atjcm), T = {c.control_period * 1e3:g} ms"
        d = self.derived
        least = d.least
        where = "free space" if least.contact_stiffness == 0 else \
            f"on {least.contact_stiffness:g} N/m"
        return (f"gains: derived for T = {d.control_period * 1e3:g} ms, delay "
                f"{d.delay * 1e3:g} ms: stiffness K_p σ/2 = "
                f"{np.round(d.stiffness, 0).tolist()}, task damping α {d.alpha:.3g} /s, "
                f"β {d.beta:.3g} s; sampled loop's least ζ {least.damping_ratio:.3f} "
                f"({least.frequency:.1f} Hz, {where}); contact damping schedule below "
                f"{c.hicm.force_damping_below:.0f} N/m"
                + (f"; backed off: {d.backed_off}" if d.backed_off else ""))

    def as_yaml(self) -> str:
        """The ATJCM's gains as a ``controller`` block with ``gains: explicit`` (to
        paste into a scenario), with what they were derived for (gains.yaml)."""
        a = self.controller.atjcm
        lines = []
        if self.derived is not None:
            d = self.derived
            lines += [f"# derived by the gain rule (tjhic_drake/controller/gain_rule.py) "
                      f"for T = {d.control_period} s, a transport delay of {d.delay} s,",
                      f"# over {len(d.postures)} postures; the sampled loop's least "
                      f"damping ratio {d.least.damping_ratio:.4f}",
                      f"# omega_max {d.omega_max:.2f} rad/s, alpha {d.alpha:.6g} 1/s, "
                      f"beta {d.beta:.6g} s; stiffness K_p sigma / 2: "
                      f"{_fmt(d.stiffness)}"]
            if d.backed_off:
                lines.append(f"# the check's back-off (gain_rule step 6): {d.backed_off}")
        lines += ["controller:", "  gains: explicit",
                  f"  control_period: {self.controller.control_period}", "  atjcm:",
                  f"    potential: {a.potential}",
                  f"    K_p: {_fmt(a.K_p)}", f"    sigma: {_fmt(a.sigma)}",
                  f"    K_v: {_fmt(a.K_v)}",
                  f"    joint_damping_compensation: {_fmt(a.joint_damping_compensation)}"]
        if a.task_damping:
            lines.append(f"    task_damping: {_fmt(a.task_damping)}")
        if a.task_damping_matrix:
            lines.append("    task_damping_matrix:")
            lines += [f"    - {_fmt(row)}" for row in a.task_damping_matrix]
        lines += ["  hicm:   # the contact damping schedule's knee, capped for the rate "
                  "(run/gains.py, sampled_force_damping_below)",
                  f"    force_damping_below: "
                  f"{self.controller.hicm.force_damping_below:.6g}"]
        return "\n".join(lines) + "\n"


def _fmt(values) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in values) + "]"


def resolve_gains(scenario: "Scenario", arm: ArmModel, R_WC: RotationMatrix,
                  real_arm: bool = False) -> ResolvedGains:
    """The gains of ``scenario`` (module docstring) for the task frame R_WC; ``real_arm``
    for a controller driving an arm over LCM (scripts/run_controller.py), where the
    model's joint damping is not compensated unless the scenario says so
    (AtjcmConfig.joint_damping_compensation; with explicit gains neither)."""
    controller = scenario.controller
    if not controller.atjcm.joint_damping_compensation and (
            real_arm or controller.gains == "explicit"):
        controller = dc.replace(controller, atjcm=dc.replace(
            controller.atjcm, joint_damping_compensation=[0.0]))
        scenario = dc.replace(scenario, controller=controller)
    controller = dc.replace(controller, hicm=dc.replace(
        controller.hicm, force_damping_below=sampled_force_damping_below(scenario)))
    scenario = dc.replace(scenario, controller=controller)
    if controller.gains == "explicit":
        resolved = dc.replace(controller, atjcm=controller.atjcm.with_paper_gains())
        if controller.kind == "tjhic":
            check_explicit_gains(scenario, arm, R_WC, resolved)
        return ResolvedGains(resolved)
    postures, contact = task_postures(scenario, arm, R_WC)
    T = controller.control_period
    try:
        derived = _derive(scenario, arm, R_WC, postures, contact, T,
                          scenario.station.actuation_delay)
    except NoStableGains as e:
        raise _refusal(scenario, arm, R_WC, postures, contact, str(e)) from None
    least = derived.least
    if least.damping_ratio < controller.gain_rule.min_damping_ratio:
        where = "in free space" if least.contact_stiffness == 0 else \
            f"on a {least.contact_stiffness:g} N/m surface"
        raise _refusal(scenario, arm, R_WC, postures, contact, (
            f"the sampled loop's least damping ratio would be {least.damping_ratio:.3f} "
            f"({least.frequency:.1f} Hz, {where}), below "
            f"controller.gain_rule.min_damping_ratio = "
            f"{controller.gain_rule.min_damping_ratio}"))
    resolved = dc.replace(controller, atjcm=derived.atjcm)
    if controller.kind == "raibert_craig":
        resolved = dc.replace(resolved, raibert_craig=_raibert_craig_for_rate(
            controller.raibert_craig or RaibertCraigConfig(), derived))
    return ResolvedGains(resolved, derived)


#: The HICM's contact damping schedule keeps the force loop's pole, force_damping_below
#: / B_force, this many times slower than the fastest mode the sampled loop can damp.
SCHEDULE_SEPARATION = 10.0


def sampled_force_damping_below(scenario: "Scenario") -> float:
    """controller.hicm.force_damping_below, capped for the control period and the
    transport delay: the schedule (hicm.py, "Contact damping schedule") makes the force
    loop's pole on a soft surface below / B_d, and that pole is kept a decade
    (SCHEDULE_SEPARATION) slower than ω_max, the fastest mode the sampled loop can damp
    (gain_rule step 1), as an outer loop is kept slower than the inner one it commands:

        below ≤ min_i B_force,i · ω_max / SCHEDULE_SEPARATION   (i: the force axes)

    At 1 ms, and at 2 ms with no delay, that is above the default 8 kN/m; at 4 ms with a
    one-period delay (ω_max 57 rad/s) it is 2.6 kN/m, so a 3 kN/m surface keeps Table
    1's B_d: there the lighter damper let a 5 Hz pad mode ring (0.18 N, docs/rates.md),
    which the rule's contact model (a normal spring, the pad pinned in its plane) does
    not have."""
    c = scenario.controller
    below = float(c.hicm.force_damping_below)
    S = np.asarray(scenario.task.selection[-1].S, dtype=float)
    force_axes = (S[:3] < 0.5)
    if below <= 0.0 or not force_axes.any():
        return below
    T = c.control_period
    rule = c.gain_rule
    omega_max = fastest_dampable_mode(scenario.station.actuation_delay / T,
                                      scenario.plant_config.time_step / T,
                                      rule.damping_ratio, rule.mass_uncertainty) / T
    B = float(np.min(np.asarray(c.hicm.B_force, dtype=float)[:3][force_axes]))
    return min(below, B * omega_max / SCHEDULE_SEPARATION)


#: Explicit gains are refused below this least ζ of the model: a mode that grows, by
#: more than the model's error (its least ζ is within about 0.01 of the simulated
#: loop's, docs/rates.md), so the run is known to be unstable.
EXPLICIT_UNSTABLE = -0.02


def explicit_gains_check(scenario: "Scenario", arm: ArmModel, R_WC: RotationMatrix,
                         controller: ControllerConfig) -> CheckedCase:
    """The least damped mode of the rule's model of the sampled loop (step 6,
    gain_rule.check_sampled_loop) with the ATJCM's gains as ``controller`` gives them
    (``gains: explicit``), at the design postures as the run meets them: in free space
    before the surface, on the scenario's own surface from the first on it."""
    atjcm = controller.atjcm
    n = arm.num_joints
    postures, contact = task_postures(scenario, arm, R_WC)
    kinematics = [posture_kinematics(arm, controller.additional_tasks, np.asarray(q))
                  for q in postures]
    D = atjcm.damping_matrix()
    K_v = np.asarray(atjcm.K_v, dtype=float) - np.broadcast_to(np.asarray(
        atjcm.joint_damping_compensation or [0.0], dtype=float), (n,)) \
        * model_joint_damping(arm.plant)
    # The cases the run meets: free space before the surface, the surface after it
    # (the rule's own check is wider: free space everywhere, the whole range).
    check = functools.partial(
        check_sampled_loop, arm,
        stiffness=0.5 * np.asarray(atjcm.K_p) * np.asarray(atjcm.sigma),
        D=np.zeros((n, n)) if D is None else D, K_v=K_v, T=controller.control_period,
        delay=scenario.station.actuation_delay, h=scenario.plant_config.time_step,
        hicm=controller.hicm.arrays(),
        selection=np.asarray(scenario.task.selection[-1].S, dtype=float),
        desired_force=scenario.desired_force,
        hunt_crossley_dissipation=scenario.surface.hunt_crossley_dissipation,
        R_WC=R_WC.matrix(), mode_shapes=True,
        normal=R_WC.matrix() @ np.asarray(scenario.task.force_direction, dtype=float))
    free = check(kinematics[:contact], contact_range=[], first_on_surface=contact)
    on_surface = check(kinematics[contact:], contact_range=[scenario.surface.stiffness],
                       first_on_surface=0)
    on_surface = [dc.replace(c, posture=c.posture + contact) for c in on_surface
                  if c.contact_stiffness > 0]
    return min(free + on_surface, key=lambda c: c.damping_ratio)


def check_explicit_gains(scenario: "Scenario", arm: ArmModel, R_WC: RotationMatrix,
                         controller: ControllerConfig) -> None:
    """Refuses (ConfigurationError on controller.atjcm) explicit gains whose sampled
    loop the model knows to be unstable (a mode with ζ < EXPLICIT_UNSTABLE), naming the rate,
    the mode and the fix; the rule's own gains are checked by the rule."""
    least = explicit_gains_check(scenario, arm, R_WC, controller)
    if least.damping_ratio >= EXPLICIT_UNSTABLE:
        return
    T = controller.control_period
    where = ("in free space" if least.contact_stiffness == 0
             else f"on the {least.contact_stiffness:g} N/m surface")
    moves, fix = "", ""
    if least.task_axis >= 0:
        i = least.task_axis
        axis = TASK_AXES[i] if i < len(TASK_AXES) else f"additional task {i - 5}"
        atjcm = controller.atjcm
        moves = (f", mostly joint {least.joint + 1} on task axis {axis} (K_p σ/2 = "
                 f"{0.5 * atjcm.K_p[i] * atjcm.sigma[i]:.4g}, K_v "
                 f"{atjcm.K_v[least.joint]:.3g})")
        fix = f" or lower {axis}'s K_p σ/2"
    raise ConfigurationError("controller.atjcm", (
        f"controller.atjcm (gains: explicit) is unstable at control_period {T:g} s "
        f"(delay {scenario.station.actuation_delay:g} s): a {least.frequency:.1f} Hz mode "
        f"{where} grows (ζ {least.damping_ratio:.3f}, design posture {least.posture})"
        f"{moves}; set controller.gains: derived (docs/rates.md){fix}"))


def _raibert_craig_for_rate(section: RaibertCraigConfig,
                            derived: DerivedGains) -> RaibertCraigConfig:
    """Raibert–Craig tuned for the rate as TJ-HIC is: its joint servo no faster than
    the gain rule's ω_max (with the rule's damping ratio there, when capped), its
    resolved-rate gain at most a fifth of the servo's bandwidth. (The OSC and the
    impedance take TJ-HIC's derived stiffness and damping: baseline_config.)"""
    bandwidth = min(section.joint_bandwidth, derived.omega_max)
    ratio = section.joint_damping_ratio if bandwidth == section.joint_bandwidth \
        else derived.zeta_fast
    return dc.replace(section, joint_bandwidth=bandwidth, joint_damping_ratio=ratio,
                      ik_gain=[min(k, bandwidth / 5.0) for k in section.ik_gain])


def _derive(scenario: "Scenario", arm, R_WC, postures, contact, T: float,
            delay: float) -> DerivedGains:
    c = scenario.controller
    S = np.asarray(scenario.task.selection[-1].S, dtype=float)
    normal = R_WC.matrix() @ np.asarray(scenario.task.force_direction, dtype=float)
    return derive_atjcm_gains(
        arm, postures, c.additional_tasks, c.gain_rule, T, delay,
        scenario.plant_config.time_step, c.hicm.arrays(), S, scenario.desired_force,
        scenario.surface.hunt_crossley_dissipation, c.atjcm, contact, R_WC.matrix(),
        normal)


def _refusal(scenario: "Scenario", arm, R_WC, postures, contact, why: str):
    """The ConfigurationError for a rate the rule cannot make stable (``why``), with the
    slowest rate at which it can for this arm: the longest period, in plant steps, with
    the transport delay the same number of periods (a driver's delay goes with its
    rate), found by bisection."""
    h = scenario.plant_config.time_step
    T = scenario.controller.control_period
    delay = scenario.station.actuation_delay
    periods = delay / T

    def stable(steps: int) -> bool:
        period = steps * h
        try:
            d = _derive(scenario, arm, R_WC, postures, contact, period,
                        round(periods * steps) * h)
        except NoStableGains:
            return False
        return d.least.damping_ratio >= scenario.controller.gain_rule.min_damping_ratio

    steps = int(round(T / h))
    if stable(1):
        low, high = 1, steps                       # stable at low, not at high
        while high - low > 1:
            mid = (low + high) // 2
            low, high = (mid, high) if stable(mid) else (low, mid)
        fix = (f"the slowest rate that works for this arm is {1.0 / (low * h):g} Hz "
               f"(control_period: {low * h:g}"
               + (f", with actuation_delay {round(periods * low) * h:g}" if delay else "")
               + ")")
    else:
        atjcm = scenario.controller.atjcm
        given = [name for name in ("K_p", "sigma", "K_v", "task_damping",
                                   "task_damping_matrix") if getattr(atjcm, name)]
        if given:
            fix = (f"no rate works for this arm with the gains the scenario gives "
                   f"(controller.atjcm.{', controller.atjcm.'.join(given)}): leave them "
                   f"empty to have the rule derive them")
        elif delay > 0:
            fix = (f"no rate works for this arm with a delay of {periods:g} control "
                   f"periods: lengthen controller.control_period towards the delay, or "
                   f"shorten station.actuation_delay")
        else:
            fix = "no rate works for this arm, down to the plant's step"
    return config_error(
        "controller.control_period", T,
        f"({1.0 / T:g} Hz): the gain rule finds no stable gains for this arm at this "
        f"rate with a transport delay of {delay:g} s (station.actuation_delay): {why}; "
        f"{fix}")


def task_postures(scenario: "Scenario", arm: ArmModel, R_WC: RotationMatrix
                  ) -> typing.Tuple[typing.List[np.ndarray], int]:
    """(postures, the index of the first on the surface): the start, halfway down to
    the surface under the first waypoint, and on the surface under every waypoint (the
    pad facing the surface when task.face_surface), each by Newton's method on the
    augmented task from the one before; for a task in free space
    (controller.gain_rule.contact_stiffness empty), the start and the waypoints' own
    poses. A posture Newton's method cannot reach within the joint limits, or with a
    singular augmented Jacobian, is left out."""
    n = arm.num_joints
    plant = arm.plant
    tasks = scenario.controller.additional_tasks
    fkm = ForwardKinematicsModule(plant, arm.end_effector_frame, tasks)
    context = fkm.CreateDefaultContext()
    q0 = (np.asarray(scenario.initial_position, dtype=float) if scenario.initial_position
          else plant.GetDefaultPositions())

    def evaluate(q):
        fkm.GetInputPort("state").FixValue(context, np.concatenate((q, np.zeros(n))))
        kin = fkm.GetOutputPort("kinematics").Eval(context)
        return kin.X.copy(), kin.z.copy(), kin.J_aug.copy()

    X0, z0, _ = evaluate(q0)
    z_d = np.array([z0[i] if t.target is None else t.target for i, t in enumerate(tasks)])
    p0, R0 = pose_parts(X0)
    task = scenario.task
    n_W = R_WC.matrix() @ np.asarray(task.force_direction, dtype=float)
    table = find_body(plant, scenario.station.table_body, "station.table_body")
    p_T = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), table).translation()
    p_T = p_T + np.array([0.0, 0.0, scenario.surface.height_offset])
    R_face = facing_orientation(RotationMatrix(R0), n_W).matrix() if task.face_surface \
        else R0
    free_space = not scenario.controller.gain_rule.contact_stiffness
    targets = []
    if task.coverage() is not None:    # the coverage path's own poses: corners, edges
        targets = _coverage_design_poses(scenario, plant, R_WC, R_face)
    for w in task.waypoints if not targets else ():
        p = (np.asarray(w.position, dtype=float) if w.position is not None
             else p0 + R_WC.matrix() @ np.asarray(w.offset, dtype=float))
        R = (RotationMatrix(RollPitchYaw(np.radians(w.rpy_deg))).matrix()
             if w.rpy_deg is not None else R_face)
        if not free_space:                 # where the pad meets the surface under it
            p = p - ((p - p_T) @ n_W) * n_W
        if not targets or np.linalg.norm(p - targets[-1][0]) > 1e-4 or \
                np.linalg.norm(R - targets[-1][1]) > 1e-4:
            targets.append((p, R))
    first = targets[0][0]
    path = [(0.5 * (p0 + first), targets[0][1])] \
        if np.linalg.norm(first - p0) > 1e-3 and not free_space else []
    postures, q = [q0], q0
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    contact = None
    for i, (p, R) in enumerate(path + targets):
        solution = _newton(evaluate, q, pose_vector(RigidTransform(RotationMatrix(R), p)), z_d)
        if solution is None or np.any(solution < lower) or np.any(solution > upper):
            continue
        q = solution
        if i >= len(path) and contact is None:
            contact = len(postures)
        postures.append(q)
    return postures, (contact if contact is not None else len(postures) - 1)


def _coverage_design_poses(scenario, plant, R_WC: RotationMatrix,
                           R_face: np.ndarray) -> list:
    """[(p, R)]: the pad on the surface, facing its normal (as the moving task frame
    turns it), at the coverage area's centre, the middles of its bounding box's edges
    and its corners (CoverageConfig.design_points, in surface coordinates): where it
    tilts the most, which a gain
    designed at the start alone does not see (the Panda's wrist rang at the Nyquist
    rate 45° round a cylinder with gains designed for its flat start)."""
    from tjhic_drake.controller.surface_frame import aligned_frame
    from tjhic_drake.surface_geometry import SurfaceGeometry

    geometry = SurfaceGeometry.from_scenario(scenario, plant)
    P, n, _ = geometry.points(*scenario.task.coverage().design_points())
    R_WC0 = R_WC.matrix()
    return [(p, aligned_frame(R_WC0, normal) @ R_WC0.T @ R_face) for p, normal in zip(P, n)]


def _newton(evaluate, q: np.ndarray, X_target: np.ndarray, z_d: np.ndarray,
            iterations: int = 60) -> "np.ndarray | None":
    """q with [X; Z](q) = [X_target; z_d] (ỹ = 0, eqs. 9-10), by Newton's method on
    the augmented Jacobian, steps clipped to 0.2 rad; None if it does not converge."""
    n = q.size
    error = np.empty(n)
    for _ in range(iterations):
        X, z, J = evaluate(q)
        kernels.task_error(X_target, z_d, X, z, error)
        if np.max(np.abs(error)) < 1e-10:
            # A posture at a singularity has no finite task inertia to design with.
            return q if np.linalg.svd(J, compute_uv=False)[-1] >= MIN_START_SIGMA else None
        try:
            step = np.linalg.solve(J, error)
        except np.linalg.LinAlgError:
            return None
        largest = np.max(np.abs(step))
        q = q + (step * (0.2 / largest) if largest > 0.2 else step)
    return None
