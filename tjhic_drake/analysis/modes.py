"""Closed-loop modes: the eigenvalues of the sampled closed loop (station + TJ-HIC) about
its contact equilibrium, with the states that take part in each.

The closed loop is a discrete-time system. Its state is the diagram's discrete state:
the plant's x = [q; v] (a discrete MultibodyPlant, step h), the HICM's [Δ; Δ̇], the
ATJCM's held torque τ (the zero-order hold), the driver's delay line of past commands
(station.actuation_delay, if any: so the map includes the transport delay), the sensor
filter's state if any, and the CTGM's held samples. Over one control period T (T = N h, the plant taking N steps) it
advances by a map

    x_{k+1} = f(x_k)                                                          (1)

which :class:`ClosedLoop` evaluates with Drake's Simulator: the state is written into a
Context at the tick time t_k = k T, the Simulator re-initialized *without* initialization
events, and advanced to t_{k+1}. It is the very map a simulation iterates (checked in
tests/test_modes.py: N applications of (1) equal N periods of one simulation to the last
bit, with N = 1 and N = 2 plant steps per period).

Equilibrium. The scenario is simulated from its start (or from a given state) until the
pad has been in contact a few seconds (:meth:`ClosedLoop.settle`); there, once the
CTGM's outputs have stopped changing so that (1) is time-invariant, x* is refined as the
fixed point f(x*) = x* by Newton's method with the finite-difference Jacobian, over the
modes faster than 10 s (:meth:`ClosedLoop.refine`; the slower ones are the creep of the
pad held by regularized stiction). An unstable equilibrium, which no simulation reaches,
is refined the same way from a guess (closed_loop_modes' equilibrium_guess).

Linearization. A = ∂f/∂x at x* by finite differences (:meth:`ClosedLoop.jacobian`): per
state j, f at x* + k h_j e_j for k = −5 … 5, and per entry the median of the ten
one-step slopes; the same for the sensed normal force after the step, F_n = n · F_e,
C = ∂F_n/∂x. The steps h_j are set per kind of state (KINDS: 10 nrad for q, 1 µrad/s for
v, 10 nm for Δ_p, 30 µN·m for τ, ...). Why so small, and why a median rather than a
central difference: the hydroelastic force of the flat pad jumps by about 1 mN where the
pad's tilt relative to the table passes through zero about either axis, and the pad rests
within a microradian of parallel (after Newton's refinement, on it, chattering at the
mN level): f is smooth to 10⁻⁸ relative except at those jumps, and a central difference
across one is wrong by jump / 2h. The steps are halved once and the eigenvalues compared
(ModalAnalysis.step_check; a note warns above 10⁻³).

Modes. Each eigenvalue z_i of A is a mode of the sampled loop; its continuous-time
equivalent s_i = ln(z_i) / T, frequency f_i = |Im s_i| / 2π, damping ratio
ζ_i = −Re s_i / |s_i| (ζ < 0: unstable, |z_i| > 1; ζ = 1 for real z in (0, 1); a real
negative z is at the Nyquist frequency 1 / 2T), time constant 1 / (−Re s_i). Of a
complex pair one member is kept. A mode's states are read off its eigenvector v_i scaled
by a typical magnitude per state (KINDS: 1 mrad for q, 0.1 rad/s for v, 1 mm for Δ_p,
30 N·m for τ, ...): w = v_i / scale, ‖w‖ = 1, and the share of state j is |w_j|². Also
per mode (Mode): its force gain |C v_i|, how strongly it shows in the measured contact
force; the end-effector axes it moves (J δq through the augmented Jacobian); and its
amplitude in F_n in the settling transient 0.5 s after touch-down (the state there,
minus x*, decomposed over the eigenvectors). Three modes are singled out
(ModalAnalysis): the force loop (the largest share in the HICM's force-axis states; often
two real modes, reported as one second-order pair), the arm mode along the force axis,
and the mode that rings after contact.

States left out of A (StateInfo.role), both checked on every analysis
(ModalAnalysis.checks):

    held         the CTGM's samples (X_d, Ẋ_d, Ẍ_d, F_d, S, Z_d and the recorded start)
                 and the HICM's touchdown record (hicm.py, "Contact damping schedule"):
                 constant once the task is static; they parametrize the equilibrium,
                 and kept they would only add eigenvalues z = 1. Checked: f leaves
                 them unchanged.
    output-only  the ATJCM's ỹ (y_err): written every tick, read by nothing in the loop
                 (a diagnostic port); kept it would add z = 0. Checked: perturbing it
                 changes no other state.
    derived      the HICM's held reference X_r, Ẋ_r: a function of its deviation Δ and
                 the CTGM's held next sample, recomputed from them whenever the state is
                 written (set_state). Checked: f's values equal that recomputation.

Noise. Sensor noise makes (1) random; the analysis is of the noise-free loop (the
scenario's noise_std is set to zero, with a note).

Timing pitfalls (all handled here): (a) tick times must be computed as k·T, exactly as
Drake computes periodic event times (offset + k·period): t_k + T can differ from
(k + 1)·T by one ulp, and when it lands after the tick Drake handles the tick's updates
before stopping, so the "next state" is a tick too late in part of the diagram (the
plant and ATJCM states came out wrong by 3·10⁻⁴ that way, at about a third of the
ticks); (b) the Simulator must be re-initialized after the Context's time and state are
written, with initialization events suppressed (they would reset the HICM to X_r = X and
recompute the ATJCM's τ and the CTGM's start) but with the periodic events due at the
tick still pending: Drake's Initialize looks for timed events from just before the
current time, so the first AdvanceTo handles them; (c) the plant's sampled outputs
(reaction forces, contact results) live in abstract state, which (1) does not carry:
they are rewritten by the plant's step at the start of the tick before anything reads
them, so f depends on the discrete state alone (checked: the map from a Context whose
abstract state is another time's gives the same result).
"""

import collections
import dataclasses as dc
import math
import time
import typing

import numpy as np
from pydrake.systems.analysis import InitializeParams, Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder

from tjhic_drake.controller.atjcm import AugmentedTransposeJacobianController
from tjhic_drake.controller.ctgm import CartesianTrajectoryGenerator
from tjhic_drake.controller.hicm import HybridImpedanceModule
from tjhic_drake.errors import TjhicDrakeError, config_error
from tjhic_drake.run.execute import add_closed_loop, hold_first_command
from tjhic_drake.run.scenario import apply_overrides
from tjhic_drake.station import WRENCH_PORT
from tjhic_drake.task_space import TASK_AXES, TASK_DIM

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario

AXES = TASK_AXES

#: Per state kind: (typical magnitude, finite-difference step), in the state's units.
#: The typical magnitudes go together (1 mrad of joint angle moves the pad about 0.5 mm;
#: 0.1 rad/s is 1 mrad at 16 Hz; 30 N·m is what 0.5 mm at the inner loop's stiffness
#: K_p σ / 2 = 100 kN/m gives through a 0.6 m lever). The steps are 10⁻⁵ of them (10⁻⁶
#: for τ): far inside the stick regime of the pad's friction, a hundred times finer than
#: the spacing of the contact force's jumps (module docstring), and still well above
#: round-off (f is smooth to about 10⁻⁸ relative at these steps).
KINDS = {
    "q": (1e-3, 1e-8),      # rad
    "v": (1e-1, 1e-6),      # rad/s
    "Δ_p": (1e-3, 1e-8),    # m
    "Δ_o": (1e-3, 1e-8),    # rad
    "Δ̇_p": (1e-1, 1e-6),    # m/s
    "Δ̇_o": (1e-1, 1e-6),    # rad/s
    "τ": (30.0, 3e-5),      # N·m
    "f": (10.0, 1e-4),      # N (sensor filter)
    "m": (1.0, 1e-5),       # N·m (sensor filter)
    "k": (1e3, 1e-2),       # N/m (the HICM's contact stiffness estimate)
    "other": (1.0, 1e-8),
}

#: rad/s: a joint faster than this while settling means the loop has diverged (the
#: tasks move the joints at a few hundredths of that).
DIVERGED_SPEED = 2.0

#: |z| below this: a deadbeat (trivial) mode, left out of the damping statistics.
TRIVIAL_MAGNITUDE = 1e-6

_NO_INITIALIZATION_EVENTS = InitializeParams(suppress_initialization_events=True)


class AnalysisError(TjhicDrakeError):
    """The closed loop could not be brought to an equilibrium (it diverged, or never
    touched the surface)."""


@dc.dataclass(frozen=True)
class StateInfo:
    """One entry of the diagram's discrete-state vector.

    Attributes:
        index: position in the full vector (ClosedLoop.get_state).
        subsystem: the leaf system holding it ("plant", "HICM", "ATJCM", ...).
        label: what it is, e.g. "plant v3", "HICM Δ_z", "HICM Δ̇_z", "ATJCM τ5".
        kind: a key of KINDS.
        role: "active" (in A), "held", "output-only" or "derived" (module docstring).
    """

    index: int
    subsystem: str
    label: str
    kind: str
    role: str = "active"

    @property
    def scale(self) -> float:
        return KINDS[self.kind][0]

    @property
    def step(self) -> float:
        return KINDS[self.kind][1]


@dc.dataclass
class TickState:
    """The closed loop's discrete state ``x`` (full vector) at tick ``tick`` (t = tick·T),
    just before that tick's events."""

    tick: int
    x: np.ndarray


@dc.dataclass
class SettleRecord:
    """The sensed normal force F_n = n · F_e (N) at every control tick of the settling
    simulation, the time of first contact (ClosedLoop.in_contact), s (None: none), and
    the state a little after it (None: no contact)."""

    t: np.ndarray
    force: np.ndarray
    contact_time: typing.Optional[float]
    after_contact: typing.Optional[TickState] = None


def _leaves(system):
    """The leaf systems of ``system``, depth first in the Diagram's order."""
    if isinstance(system, Diagram):
        for child in system.GetSystems():
            yield from _leaves(child)
    else:
        yield system


class ClosedLoop:
    """The station and the TJ-HIC controller of a scenario, wired as in a run
    (tjhic_drake.run.execute.add_closed_loop) and nothing else: no loggers,
    watchdog, monitor or visualization. Evaluates the one-step map (1) of the module
    docstring and simulates the loop.

    Attributes:
        scenario, diagram, station, controller, plant: what it is built from.
        T: s, the control period; the map advances ``period_ticks`` control periods
            (1, or more when the sensor's sample period is a larger multiple of T).
        states: every discrete state (StateInfo), in vector order.
        active: indices of the states in the linearization.
        static_time: s, after which the CTGM's outputs no longer change.
    """

    def __init__(self, scenario: "Scenario"):
        if scenario.station.force_sensor.has_noise:
            raise config_error("station.force_sensor.noise_std",
                               scenario.station.force_sensor.noise_std,
                               "must be zero for a modal analysis (closed_loop_modes "
                               "removes it)")
        self.scenario = scenario
        builder = DiagramBuilder()
        loop = add_closed_loop(builder, scenario)
        self.station, self.controller = loop.station, loop.controller
        self.diagram = builder.Build()
        self.diagram.set_name("closed_loop")
        self.plant = self.station.GetSubsystemByName("plant")
        self.T = scenario.controller.control_period
        self.period_ticks = _map_period_ticks(scenario)
        n = np.asarray(scenario.task.force_direction, dtype=float)
        self._normal = np.concatenate((n, np.zeros(3)))
        self._wrench = self.station.GetOutputPort(WRENCH_PORT)
        self._contact_results = self.station.GetOutputPort("contact_results")
        self.static_time = _static_time(scenario.task)
        self._simulator = Simulator(self.diagram)
        self._sizes = [self._simulator.get_context().get_discrete_state(i).size()
                       for i in range(self._simulator.get_context()
                                      .num_discrete_state_groups())]
        self.derived = np.zeros(0, dtype=int)    # (set_state, while classifying)
        self.states = self._classify_states()
        self.active = np.array([s.index for s in self.states if s.role == "active"])
        self.held = np.array([s.index for s in self.states if s.role == "held"], dtype=int)
        self.output_only = np.array([s.index for s in self.states
                                     if s.role == "output-only"], dtype=int)
        self.derived = np.array([s.index for s in self.states if s.role == "derived"],
                                dtype=int)
        self._hicm = next((leaf for leaf in _leaves(self.diagram)
                           if isinstance(leaf, HybridImpedanceModule)), None)

    # -- the state vector ---------------------------------------------------------------

    def get_state(self, context) -> np.ndarray:
        """The full discrete-state vector of a Context of ``diagram``."""
        values = context.get_discrete_state()
        return np.concatenate([values.get_vector(i).CopyToVector()
                               for i in range(values.num_groups())])

    def set_state(self, context, x: np.ndarray) -> None:
        """Writes the full discrete-state vector ``x`` into ``context``; the derived
        states (the HICM's held X_r, Ẋ_r) are then recomputed from the rest."""
        start = 0
        for i, size in enumerate(self._sizes):
            if size:
                context.get_mutable_discrete_state(i).SetFromVector(x[start:start + size])
            start += size
        if self.derived.size:
            self._hicm.refresh_reference(self._hicm.GetMyMutableContextFromRoot(context))

    def force(self, context) -> float:
        """F_n = n · F_e, N: the sensed wrench along the task's force direction."""
        return float(self._wrench.Eval(self.station.GetMyContextFromRoot(context))
                     @ self._normal)

    def _classify_states(self) -> typing.List[StateInfo]:
        """StateInfo of every entry of the vector, found by marking each leaf's groups
        in a scratch Context and reading where the marks land."""
        context = self.diagram.CreateDefaultContext()
        self.set_state(context, np.zeros(sum(self._sizes)))
        groups = []
        for leaf in _leaves(self.diagram):
            leaf_context = leaf.GetMyContextFromRoot(context)
            for g in range(leaf_context.num_discrete_state_groups()):
                size = leaf_context.get_discrete_state(g).size()
                if size:
                    groups.append((leaf, g, size))
                    mark = float(len(groups))
                    leaf_context.get_mutable_discrete_state(g).SetFromVector(
                        np.full(size, mark))
        x = self.get_state(context)
        states = [None] * len(x)
        for number, (leaf, g, size) in enumerate(groups, start=1):
            where = np.flatnonzero(x == number)
            assert where.size == size and np.all(np.diff(where) == 1), "state layout"
            for i, index in enumerate(where):
                states[index] = self._describe(leaf, g, i, size, int(index))
        return states

    def _describe(self, leaf, group: int, i: int, size: int, index: int) -> StateInfo:
        name = leaf.get_name()
        if leaf is self.plant:
            n = size // 2
            kind = "q" if i < n else "v"
            return StateInfo(index, "plant", f"plant {kind}{i % n + 1}", kind)
        if isinstance(leaf, HybridImpedanceModule):
            if group == 3:     # the contact damping schedule: touchdown held, k̂ active
                what = ("touched", "p_n0", "F_n0", "k̂")[i // 3]
                label = f"{name} {what}_{AXES[i % 3]}"
                return (StateInfo(index, name, label, "k")
                        if what == "k̂" and leaf.schedules_force_damping
                        else StateInfo(index, name, label, "other", "held"))
            if group > 0:      # X_r, Ẋ_r held for the next tick: functions of Δ and X_d
                return StateInfo(index, name, f"{name} {('X_r', 'Xdot_r')[group - 1]}[{i}]",
                                 "other", "derived")
            axis, rate = AXES[i % TASK_DIM], i >= TASK_DIM
            kind = ("Δ̇" if rate else "Δ") + ("_p" if i % TASK_DIM < 3 else "_o")
            return StateInfo(index, name, f"{name} {'Δ̇' if rate else 'Δ'}_{axis}", kind)
        if isinstance(leaf, AugmentedTransposeJacobianController):
            if group == 0:
                return StateInfo(index, name, f"{name} τ{i + 1}", "τ")
            return StateInfo(index, name, f"{name} ỹ{i + 1}", "other", "output-only")
        if isinstance(leaf, CartesianTrajectoryGenerator):
            return StateInfo(index, name, f"{name}[{group}][{i}]", "other", "held")
        if name == "actuation_delay":       # the driver's delay line: past commands
            n = self.plant.num_velocities()
            return StateInfo(index, name, f"delay τ{i % n + 1}[{i // n}]", "τ")
        if name == "sensor_filter":
            component = ("f_x", "f_y", "f_z", "τ_x", "τ_y", "τ_z")[i]
            return StateInfo(index, name, f"filter {component}", "f" if i < 3 else "m")
        return StateInfo(index, name, f"{name}[{group}][{i}]", "other")

    # -- the map and simulations ------------------------------------------------------

    def _restart(self, x: np.ndarray, tick: int):
        context = self._simulator.get_mutable_context()
        context.SetTime(tick * self.T)
        self.set_state(context, x)
        self._simulator.Initialize(_NO_INITIALIZATION_EVENTS)
        return context

    def _advance(self, tick: int) -> None:
        status = self._simulator.AdvanceTo(tick * self.T)
        if status.reason() == status.ReturnReason.kReachedTerminationCondition:
            raise AnalysisError(f"the closed loop stopped: {status.message()}")

    def step(self, x: np.ndarray, tick: int) -> typing.Tuple[np.ndarray, float]:
        """The map (1) over ``period_ticks`` control periods from tick ``tick``:
        (x at tick + period_ticks, F_n sensed after the last plant step)."""
        context = self._restart(x, tick)
        self._advance(tick + self.period_ticks)
        return self.get_state(context), self.force(context)

    def simulate(self, x: np.ndarray, tick: int, num_ticks: int
                 ) -> typing.Tuple[np.ndarray, np.ndarray]:
        """Simulates ``num_ticks`` control periods from state ``x`` at ``tick`` in one
        Simulator run: (x at the end, F_n after each period)."""
        context = self._restart(x, tick)
        forces = np.empty(num_ticks)
        for i in range(num_ticks):
            self._advance(tick + i + 1)
            forces[i] = self.force(context)
        return self.get_state(context), forces

    def _run(self, start: typing.Optional[TickState]):
        """Simulates from the scenario's start (its initial conditions and
        initialization events) or from ``start``, yielding (tick, F_n, Context) after
        every control period; raises AnalysisError if the loop diverges."""
        simulator = Simulator(self.diagram)
        context = simulator.get_mutable_context()
        if start is None:
            tick = 0
            simulator.Initialize()
            hold_first_command(self.station, self.controller, context)
        else:
            tick = start.tick
            context.SetTime(tick * self.T)
            self.set_state(context, start.x)
            simulator.Initialize(_NO_INITIALIZATION_EVENTS)
        while True:
            tick += 1
            status = simulator.AdvanceTo(tick * self.T)
            force = self.force(context)
            speed = float(np.max(np.abs(self.plant.GetVelocities(
                self.plant.GetMyContextFromRoot(context)))))
            if (status.reason() == status.ReturnReason.kReachedTerminationCondition
                    or not math.isfinite(force) or not speed <= DIVERGED_SPEED):
                reason = status.message() or (f"F_n = {force}" if not math.isfinite(force)
                                              else f"a joint speed of {speed:.2f} rad/s")
                raise AnalysisError(
                    f"the closed loop diverged at t = {tick * self.T:.3f} s before "
                    f"reaching an equilibrium ({reason}); if it is unstable, seed it "
                    "with another scenario's equilibrium (equilibrium_guess, "
                    "--guess_text)")
            yield tick, force, context

    def in_contact(self, context) -> bool:
        """Whether anything touches in ``context`` (the plant's contact results, from
        its last step): true contact, unlike the sensed force, which also carries the
        tool's inertial forces."""
        results = self._contact_results.Eval(self.station.GetMyContextFromRoot(context))
        return results.num_hydroelastic_contacts() + results.num_point_pair_contacts() > 0

    def _contact_search_limit(self) -> float:
        return max(self.scenario.simulation_duration, self.static_time)

    def settle(self, t_equilibrium: typing.Optional[float] = None,
               settle_time: float = 3.0, start: typing.Optional[TickState] = None,
               ringing_delay: float = 0.5) -> typing.Tuple[TickState, SettleRecord]:
        """Simulates the scenario from its start, or from ``start``, to
        ``t_equilibrium`` or, by default, to ``settle_time`` after first contact or
        after the task becomes static, whichever is later. Returns the state there
        (rounded up to a whole map period) and the record, with the state
        ``ringing_delay`` after first contact (the transient that
        ModalAnalysis.ringing_mode decomposes)."""
        T = self.T
        limit = self._contact_search_limit()
        end_tick = None if t_equilibrium is None else self._round_tick(t_equilibrium)
        times, forces, contact_time, after_contact = [], [], None, None
        for tick, force, context in self._run(start):
            times.append(tick * T)
            forces.append(force)
            if contact_time is None and self.in_contact(context):
                contact_time = tick * T
                ringing_tick = self._round_tick(contact_time + ringing_delay)
                if end_tick is None:
                    end_tick = self._round_tick(max(contact_time, self.static_time)
                                                + settle_time)
            if contact_time is not None and after_contact is None and \
                    tick >= ringing_tick:
                after_contact = TickState(tick, self.get_state(context))
            if end_tick is not None and tick >= end_tick:
                break
            if end_tick is None and tick * T >= limit:
                raise AnalysisError(
                    f"no contact in {limit:g} s: give the time of the state to analyse "
                    "(t_equilibrium, --at)")
        record = SettleRecord(np.array(times), np.array(forces), contact_time,
                              after_contact)
        return TickState(tick, self.get_state(context)), record

    def approach(self, margin: float = 0.2) -> TickState:
        """The state ``margin`` seconds before first contact, simulated from the
        scenario's start: where a sweep over the surface's properties can start each
        case (the free approach does not depend on them)."""
        keep = int(round(margin / self.T)) + 1
        history = collections.deque(maxlen=keep)
        limit = self._contact_search_limit()
        for tick, force, context in self._run(None):
            if tick % self.period_ticks == 0:
                history.append(TickState(tick, self.get_state(context)))
            if self.in_contact(context):
                return history[0]
            if tick * self.T >= limit:
                raise AnalysisError(f"no contact in {limit:g} s")

    def _round_tick(self, t: float) -> int:
        """The first tick at or after ``t`` that starts a map period."""
        p = self.period_ticks
        return int(math.ceil(t / self.T / p - 1e-9)) * p

    def augmented_jacobian(self, x: np.ndarray) -> np.ndarray:
        """The controller's augmented Jacobian J = [J_e; J_c] (n x n, eq. 11) at the
        joint positions of state ``x`` (from the FKM)."""
        context = self.diagram.CreateDefaultContext()
        self.set_state(context, x)
        fkm = self.controller.GetSubsystemByName("FKM")
        return fkm.GetOutputPort("kinematics").Eval(
            fkm.GetMyContextFromRoot(context)).J_aug.copy()

    # -- linearization and equilibrium ---------------------------------------------------

    def scales(self) -> np.ndarray:
        """Typical magnitudes of the active states."""
        return np.array([self.states[i].scale for i in self.active])

    def jacobian(self, x: np.ndarray, tick: int, step_factor: float = 1.0,
                 points: int = 5) -> typing.Tuple[np.ndarray, np.ndarray]:
        """(A, C): ∂f/∂x over the active states and ∂F_n/∂x, by finite differences
        with the steps h of KINDS times ``step_factor``: per column, f is evaluated at
        x + k h e_j, k = −points … points, and the derivative is the component-wise
        median of the 2·points one-step slopes (f(x + (k+1) h e_j) − f(x + k h e_j)) / h.
        For a smooth f that is the derivative to O(points·h); unlike a central
        difference it is not thrown off by a few jumps of f inside the window. (The
        contact of the flat pad has them: its hydroelastic force jumps by about 1 mN
        where the pad's tilt relative to the table passes through zero about either
        axis, and the pad rests within a microradian of parallel, or, after Newton's
        refinement, right on it.)"""
        active = self.active
        x_next, F = self.step(x, tick)
        A = np.empty((active.size, active.size))
        C = np.empty(active.size)
        for column, index in enumerate(active):
            h = self.states[index].step * step_factor
            values, forces = [], []
            for k in range(-points, points + 1):
                if k == 0:
                    value, force = x_next, F
                else:
                    shifted = x.copy()
                    shifted[index] += k * h
                    value, force = self.step(shifted, tick)
                values.append(value[active])
                forces.append(force)
            A[:, column] = np.median(np.diff(np.array(values), axis=0), axis=0) / h
            C[column] = np.median(np.diff(forces)) / h
        return A, C

    def refine(self, x: np.ndarray, tick: int, max_iterations: int = 6,
               tolerance: float = 1e-9, slow_time: float = 10.0, periods: int = 16
               ) -> typing.Tuple[np.ndarray, typing.List[float], float]:
        """Newton's method for the fixed point f(x*) = x* over the active states (the
        others held), with the finite-difference Jacobian A, in coordinates scaled by
        the typical magnitudes.

        It solves g(x) = fᵐ(x) − x = 0 with m = ``periods``, whose Jacobian is Aᵐ − I:
        the same fixed point, but the residual is averaged over m periods, so that the
        chatter of the pad on the discontinuity of its contact force (a few ticks'
        period, about 1 mN; see jacobian) does not mask the progress of the smooth
        part. With A = V Λ V⁻¹ and c = V⁻¹ g, the step is
        δ = −Σ_fast V_i c_i / (z_iᵐ − 1), restricted to the modes faster than
        ``slow_time``: the slow ones, |ln z_i| < T / slow_time, are left alone, for the
        creep of a pad held by Drake's regularized stiction (time constants of minutes,
        z within 10⁻⁵ of 1) would otherwise send the state millimetres away, to where the
        friction has crept to zero, which the loop never reaches in practice. A step is
        halved up to three times until max |g_fast| / m decreases; iteration stops when
        it is below ``tolerance`` or no step reduces it. Returns (x*, the history of
        max |g_fast| / m, max |g_slow| / m: the slow drift per period, scaled)."""
        active, scale = self.active, self.scales()
        period = self.period_ticks * self.T
        m = periods

        def residual(x):
            end, _ = self.simulate(x, tick, m * self.period_ticks)
            return (end[active] - x[active]) / scale

        def decompose(x):
            A, _ = self.jacobian(x, tick)
            z, V = np.linalg.eig(A * (scale[None, :] / scale[:, None]))
            with np.errstate(divide="ignore"):
                return z, V, np.abs(np.log(z.astype(complex))) > period / slow_time

        def fast_part(g, z, V, fast):
            return np.real(V[:, fast] @ np.linalg.solve(V, g)[fast])

        g = residual(x)
        z, V, fast = decompose(x)
        history = [float(np.max(np.abs(fast_part(g, z, V, fast)))) / m]
        for _ in range(max_iterations):
            if history[-1] < tolerance:
                break
            c = np.linalg.solve(V, g)
            delta = -np.real(V[:, fast] @ (c[fast] / (z[fast] ** m - 1)))
            for _ in range(4):
                candidate = x.copy()
                candidate[active] += delta * scale
                g_candidate = residual(candidate)
                size = float(np.max(np.abs(fast_part(g_candidate, z, V, fast)))) / m
                if size < history[-1]:
                    break
                delta = delta / 2
            else:
                break
            x, g = candidate, g_candidate
            history.append(size)
            z, V, fast = decompose(x)
        return x, history, float(np.max(np.abs(g - fast_part(g, z, V, fast)))) / m


def _map_period_ticks(scenario: "Scenario") -> int:
    """Control periods per period of the map: 1, unless the sensor's filter (the only
    other sampled state) runs at a sample period that is a larger whole multiple of T,
    over which the loop is then periodic."""
    T = scenario.controller.control_period
    sensor = scenario.station.force_sensor
    if sensor.filter_time_constant == 0:
        return 1
    ratio = sensor.sample_period / T
    if round(ratio) >= 1 and abs(ratio - round(ratio)) < 1e-9:
        return int(round(ratio))
    if abs(1 / ratio - round(1 / ratio)) < 1e-9:
        return 1
    raise config_error("station.force_sensor.sample_period", sensor.sample_period,
                       f"must be a multiple or a divisor of the control period {T} s "
                       "for a modal analysis (the loop must repeat after a whole number "
                       "of control periods)")


def _static_time(task) -> float:
    """s, after which the CTGM's outputs (desired path, F_d, S) no longer change."""
    ends = [task.waypoints[-1].time, task.selection[-1].start_time, task.force_ramp_time]
    if task.force_breakpoints:
        ends.append(task.force_breakpoints[-1][0])
    return max(ends)


# -- modes ------------------------------------------------------------------------------

#: Names of the augmented task coordinates (end-effector pose, then the additional
#: tasks) for a mode's end-effector motion.
TASK_AXES = AXES + ("Z1", "Z2", "Z3")
#: m: rotations (and additional tasks, rad) count as their arc at this radius (about the
#: pad's half size) when a mode's end-effector motion is split into axes.
CHARACTERISTIC_LENGTH = 0.1


@dc.dataclass
class Mode:
    """One eigenvalue of the linearized one-step map and what takes part in it.

    Attributes:
        z: the eigenvalue (of a complex pair, the one with Im z > 0).
        s: ln(z) / T, 1/s (T the map's period).
        frequency: Hz, |Im s| / 2π (the damped frequency).
        damping_ratio: ζ = −Re s / |s| (1 for a real z in (0, 1) or a trivial mode,
            negative when unstable).
        eigenvector: complex, in the active states' units, scaled so that its scaled
            form w = v / scale has unit norm and its largest entry is real positive.
        shares: |w_j|² per active state (sum 1).
        force_gain: |C v|, N: the mode's amplitude in the sensed normal force per unit
            of scaled amplitude.
        dominant: the largest shares, (label, share), largest first.
        motion: the end-effector's part, (task axis, share), the two largest: J δq (and
            J δv / |s|) split over x y z (m) and α β γ, Z (rad, as arcs at
            CHARACTERISTIC_LENGTH); empty for a mode without arm motion.
        motion_shares: all of them, in TASK_AXES order (empty likewise).
        ringing: N, the mode's amplitude in F_n in the settling transient shortly after
            contact (ModalAnalysis.ringing_mode; nan without contact).
    """

    z: complex
    s: complex
    frequency: float
    damping_ratio: float
    eigenvector: np.ndarray
    shares: np.ndarray
    force_gain: float
    dominant: typing.List[typing.Tuple[str, float]]
    motion: typing.List[typing.Tuple[str, float]] = dc.field(default_factory=list)
    ringing: float = math.nan
    motion_shares: np.ndarray = dc.field(default_factory=lambda: np.zeros(0))

    @property
    def magnitude(self) -> float:
        return abs(self.z)

    @property
    def natural_frequency(self) -> float:
        """Hz, |s| / 2π."""
        return abs(self.s) / (2 * math.pi) if math.isfinite(abs(self.s)) else math.inf

    @property
    def oscillatory(self) -> bool:
        return self.z.imag > 0 or self.z.real < 0

    @property
    def trivial(self) -> bool:
        return abs(self.z) < TRIVIAL_MAGNITUDE


def compute_modes(A: np.ndarray, C: np.ndarray, period: float,
                  states: typing.Sequence[StateInfo], num_dominant: int = 3,
                  J: typing.Optional[np.ndarray] = None,
                  deviation: typing.Optional[np.ndarray] = None) -> typing.List[Mode]:
    """The modes of the linearized map ``A`` (period ``period``, s), least damped first
    (module docstring). With the augmented Jacobian ``J`` (n x n) the modes' end-effector
    motion is filled in; with ``deviation`` (a state minus the equilibrium, active
    states) the modes' amplitudes in F_n in it, |C v_i c_i| (twice that for a complex
    pair), c = V⁻¹ deviation."""
    scale = np.array([s.scale for s in states])
    z_all, V = np.linalg.eig(A)
    coordinates = np.linalg.solve(V, deviation) if deviation is not None else None
    q_rows = [i for i, s in enumerate(states) if s.subsystem == "plant" and s.kind == "q"]
    v_rows = [i for i, s in enumerate(states) if s.subsystem == "plant" and s.kind == "v"]
    modes = []
    for i, (z, v) in enumerate(zip(z_all, V.T)):
        if z.imag < -1e-12 * max(1.0, abs(z)):
            continue  # the conjugate of a kept one
        pair = 2.0 if abs(z.imag) > 1e-12 * max(1.0, abs(z)) else 1.0
        if pair == 1.0:
            z = complex(z.real, 0.0)
        ringing = (pair * abs(C @ v * coordinates[i]) if coordinates is not None
                   else math.nan)
        w = v / scale
        w = w / np.linalg.norm(w)
        biggest = np.argmax(np.abs(w))
        w = w * (abs(w[biggest]) / w[biggest])
        v = w * scale
        if abs(z) < TRIVIAL_MAGNITUDE:
            s, frequency, zeta = complex(-math.inf, 0.0), 0.0, 1.0
        else:
            s = complex(np.log(complex(z))) / period
            frequency = abs(s.imag) / (2 * math.pi)
            zeta = -s.real / abs(s) if abs(s) > 0 else 0.0
        shares = np.abs(w) ** 2
        order = np.argsort(-shares)[:num_dominant]
        motion, motion_shares = [], np.zeros(0)
        if J is not None and len(q_rows) == J.shape[1] and len(v_rows) == J.shape[1]:
            rate = max(abs(s), 1.0 / period) if math.isfinite(abs(s)) else 1.0 / period
            e = np.abs(J @ v[q_rows]) + np.abs(J @ v[v_rows]) / rate
            e[3:] *= CHARACTERISTIC_LENGTH
            total = float(e @ e)
            if total > 0:
                motion_shares = e ** 2 / total
                motion = [(TASK_AXES[k], float(motion_shares[k]))
                          for k in np.argsort(-e)[:2]]
        modes.append(Mode(complex(z), s, frequency, zeta, v, shares,
                          float(abs(C @ v)),
                          [(states[j].label, float(shares[j])) for j in order],
                          motion, float(ringing), motion_shares))
    modes.sort(key=lambda m: (round(m.damping_ratio, 9), -m.frequency, -abs(m.z)))
    return modes


def _match_change(z_a: np.ndarray, z_b: np.ndarray) -> float:
    """max over z_a of the distance to the nearest of z_b (greedy one-to-one)."""
    remaining = list(z_b)
    worst = 0.0
    for z in sorted(z_a, key=lambda z: -abs(z)):
        j = int(np.argmin([abs(z - other) for other in remaining]))
        worst = max(worst, abs(z - remaining.pop(j)))
    return worst


@dc.dataclass
class ForceLoop:
    """The outer force loop's modes (ModalAnalysis.force_loop) as one second-order
    system: natural frequency (Hz) and damping ratio. From a complex pair s, s̄:
    ω_n = |s|, ζ = −Re s / |s|; from two real modes s₁, s₂ (overdamped):
    ω_n = √(s₁ s₂), ζ = −(s₁ + s₂) / (2 ω_n) ≥ 1."""

    natural_frequency: float
    damping_ratio: float
    modes: typing.List[Mode]


@dc.dataclass
class ModalAnalysis:
    """The result of :func:`closed_loop_modes`.

    Attributes:
        scenario: the scenario analysed (noise removed).
        t_equilibrium: s, the tick time of the equilibrium.
        period: s, the map's period (the control period T, or a multiple).
        states: the active states (StateInfo), in A's order.
        x: the equilibrium, full discrete-state vector.
        A: the linearized map over the active states; C: ∂F_n/∂x.
        force: N, F_n at the equilibrium.
        modes: Mode list, least damped first.
        refined: whether Newton's refinement ran (the map is time-invariant there).
        residual: max |f(x) − x| / scale at x after refinement, all modes.
        residual_history: Newton's max |f(x) − x| / scale over the fast modes
            (ClosedLoop.refine), from the settled state on.
        drift: the slow modes' part of the residual at the end (scaled, per period).
        step_check: max |Δz| between the eigenvalues with the steps of KINDS and with
            half of them (matched one to one).
        checks: max |effect| of the states left out (module docstring): "held" (how
            much f moves them) and "output-only" (how much perturbing them moves the
            active states), "abstract" (f from a Context with another time's abstract
            state), all expected 0.
        contact_time: s, first contact in the settling simulation (None if none).
        record: the settling simulation's force record.
        notes: remarks (noise removed, not time-invariant, ...).
        timings: s of wall time per phase.
        closed_loop: the ClosedLoop (to simulate from the equilibrium).
        tick: the equilibrium's tick.
    """

    scenario: object
    t_equilibrium: float
    period: float
    states: typing.List[StateInfo]
    x: np.ndarray
    A: np.ndarray
    C: np.ndarray
    force: float
    modes: typing.List[Mode]
    refined: bool
    residual: float
    residual_history: typing.List[float]
    drift: float
    step_check: float
    checks: typing.Dict[str, float]
    contact_time: typing.Optional[float]
    record: SettleRecord
    notes: typing.List[str]
    timings: typing.Dict[str, float]
    closed_loop: ClosedLoop = dc.field(repr=False)
    tick: int = 0

    def nontrivial(self) -> typing.List[Mode]:
        """The modes with |z| ≥ TRIVIAL_MAGNITUDE (not deadbeat)."""
        return [m for m in self.modes if not m.trivial]

    def least_damped(self) -> Mode:
        """The non-trivial mode of smallest ζ."""
        return min(self.nontrivial(), key=lambda m: m.damping_ratio)

    def share(self, mode: Mode, predicate) -> float:
        """Sum of ``mode``'s shares over the states for which predicate(StateInfo)."""
        return float(sum(share for share, s in zip(mode.shares, self.states)
                         if predicate(s)))

    def force_axis_share(self, mode: Mode) -> float:
        """``mode``'s share in the HICM's Δ, Δ̇ of the force-controlled translational
        axes (S = 0: eq. 1, M_d Ẍ_r + B_d Ẋ_r = F_d − F_e)."""
        S = self.scenario.task.selection[-1].S
        labels = {f"HICM {d}_{AXES[i]}" for d in ("Δ", "Δ̇") for i in range(3)
                  if S[i] < 0.5}
        return self.share(mode, lambda s: s.label in labels)

    def force_loop(self) -> typing.Optional[ForceLoop]:
        """The outer force loop: the non-trivial mode with the largest force-axis share
        (force_axis_share) and, if it is real, the real mode with the next largest (the
        loop is second order, M_d, B_d and the series stiffness of contact and inner
        loop; overdamped it shows as two real modes). None without a force axis."""
        ranked = sorted(self.nontrivial(), key=lambda m: -self.force_axis_share(m))
        if not ranked or self.force_axis_share(ranked[0]) == 0:
            return None
        first = ranked[0]
        if first.z.imag > 0:
            return ForceLoop(first.natural_frequency, first.damping_ratio, [first])
        second = next((m for m in ranked[1:] if m.z.imag == 0 and m.z.real > 0), None)
        if second is None or first.z.real <= 0:
            return ForceLoop(first.natural_frequency, first.damping_ratio, [first])
        s1, s2 = first.s.real, second.s.real
        omega = math.sqrt(s1 * s2) if s1 * s2 > 0 else abs(s1)
        return ForceLoop(omega / (2 * math.pi), -(s1 + s2) / (2 * omega), [first, second])

    def arm_mode(self) -> typing.Optional[Mode]:
        """The arm's mode along the force direction (the inner loop's stiffness
        K_p σ / 2 in series with the contact's): among the oscillatory modes other than
        the force loop's whose end-effector motion is mostly (> 50 %) along the
        force-controlled axes, the one with the largest force gain. None if there is
        none."""
        force_loop = self.force_loop()
        excluded = [id(m) for m in force_loop.modes] if force_loop else []
        S = self.scenario.task.selection[-1].S
        axes = [i for i in range(3) if S[i] < 0.5]
        candidates = [m for m in self.nontrivial()
                      if m.z.imag > 0 and id(m) not in excluded
                      and m.motion_shares.size and m.motion_shares[axes].sum() > 0.5]
        return max(candidates, key=lambda m: m.force_gain) if candidates else None

    def ringing_mode(self) -> typing.Optional[Mode]:
        """The mode that rings in the contact force after touch-down: the oscillatory
        mode with the largest amplitude in F_n (Mode.ringing) in the settling
        simulation's state a little after first contact, decomposed over the modes.
        None without contact."""
        candidates = [m for m in self.nontrivial() if m.z.imag > 0
                      and math.isfinite(m.ringing)]
        return max(candidates, key=lambda m: m.ringing) if candidates else None

    def perturbation(self, mode: Mode, force_amplitude: float) -> np.ndarray:
        """x + δx, δx along Re(v e^{iφ}) with φ chosen so that the mode's initial
        force deviation is ``force_amplitude`` (N): a start that excites ``mode``."""
        v = mode.eigenvector
        gain = self.C @ v
        if abs(gain) == 0:
            raise ValueError("the mode does not show in the force")
        delta = np.real(v * np.exp(-1j * np.angle(gain))) * (force_amplitude / abs(gain))
        x = self.x.copy()
        x[self.closed_loop.active] += delta
        return x

    def table(self, max_rows: typing.Optional[int] = None) -> str:
        """The modes as a text table: frequency, ζ, |z|, force gain, ringing amplitude,
        end-effector motion and dominant states."""
        s = self.scenario
        lines = [
            f"closed-loop modes at t = {self.t_equilibrium:.3f} s "
            f"(first contact {_fmt_time(self.contact_time)}): F_n = {self.force:.4f} N "
            f"(F_d = {s.desired_force:g} N), surface {s.surface.stiffness:g} N/m, "
            f"mu {s.surface.mu_static:g}/{s.surface.mu_dynamic:g}, "
            f"h = {s.plant_config.time_step * 1e3:g} ms, T = "
            f"{s.controller.control_period * 1e3:g} ms"
            + (f", map period {self.period * 1e3:g} ms"
               if self.period != s.controller.control_period else ""),
            f"{len(self.states)} states linearized; fixed-point residual "
            + (f"{self.residual_history[0]:.1e} -> {self.residual_history[-1]:.1e} "
               f"(Newton, {len(self.residual_history) - 1} steps; slow drift "
               f"{self.drift:.1e})" if self.refined else
               f"{self.residual:.1e} (not refined)")
            + f"; eigenvalue change on halving the steps {self.step_check:.1e}",
        ]
        force_loop, arm, ringing = self.force_loop(), self.arm_mode(), self.ringing_mode()
        if force_loop is not None:
            kinds = " + ".join("complex pair" if m.z.imag else "real"
                               for m in force_loop.modes)
            lines.append(f"force loop: f_n = {force_loop.natural_frequency:.2f} Hz, "
                         f"zeta = {force_loop.damping_ratio:.3f} ({kinds})")
        if arm is not None:
            lines.append(f"arm mode along the force axis: {arm.frequency:.2f} Hz, "
                         f"zeta = {arm.damping_ratio:.4f}")
        if ringing is not None:
            lines.append(f"rings after contact: {ringing.frequency:.2f} Hz, zeta = "
                         f"{ringing.damping_ratio:.4f} ({ringing.ringing:.3g} N at "
                         f"{self.record.after_contact.tick * self.closed_loop.T:.2f} s)")
        lines += [f"note: {note}" for note in self.notes]
        lines.append(f"{'#':>3} {'f (Hz)':>8} {'zeta':>8} {'|z|':>9} {'F gain':>8} "
                     f"{'ring N':>8}  {'end-effector':<16} dominant states (share of the "
                     "scaled eigenvector)")
        modes = self.modes if max_rows is None else self.modes[:max_rows]
        for i, m in enumerate(modes, start=1):
            dominant = ", ".join(f"{label} {100 * share:.0f}%" for label, share in m.dominant)
            motion = " ".join(f"{axis} {100 * share:.0f}%" for axis, share in m.motion)
            lines.append(f"{i:>3} {m.frequency:>8.2f} {m.damping_ratio:>8.4f} "
                         f"{m.magnitude:>9.6f} {m.force_gain:>8.3g} {m.ringing:>8.2g}  "
                         f"{motion:<16} {dominant}")
        if max_rows is not None and len(self.modes) > max_rows:
            lines.append(f"    ... {len(self.modes) - max_rows} more, all with zeta >= "
                         f"{self.modes[max_rows].damping_ratio:.3f}")
        return "\n".join(lines)


def _fmt_time(t: typing.Optional[float]) -> str:
    return "none" if t is None else f"{t:.3f} s"


def closed_loop_modes(scenario: "Scenario", t_equilibrium: typing.Optional[float] = None,
                      settle_time: float = 3.0, start: typing.Optional[TickState] = None,
                      equilibrium_guess: typing.Optional[TickState] = None,
                      refine: bool = True, check_steps: bool = True,
                      closed_loop: typing.Optional[ClosedLoop] = None) -> ModalAnalysis:
    """The modes of the sampled closed loop of ``scenario`` about its contact
    equilibrium (module docstring).

    Args:
        scenario: a validated Scenario (load_scenario); its sensor noise is removed.
        t_equilibrium: s, where to take the equilibrium; default ``settle_time`` after
            first contact (or after the task becomes static, if later).
        start: begin the settling simulation from this state instead of the scenario's
            start (e.g. shortly before contact, shared by a sweep).
        equilibrium_guess: skip the settling simulation and refine from this state
            (for a loop that cannot be simulated to its equilibrium because it is
            unstable: e.g. the equilibrium of the same scenario with another plant
            step, whose discrete state has the same layout).
        refine: refine the equilibrium by Newton's method (only where the map is
            time-invariant, t > the task's static time).
        check_steps: linearize a second time with half the steps (step_check).
        closed_loop: a ClosedLoop of this scenario, to reuse.

    Raises:
        ConfigurationError: t_equilibrium is not a positive time.
        AnalysisError: the loop diverged, or never touched the surface.
    """
    timings = {}
    started = time.perf_counter()
    notes = []
    if t_equilibrium is not None and not t_equilibrium > 0:
        raise config_error("t_equilibrium", t_equilibrium, "must be a time > 0 in s")
    if closed_loop is not None:
        scenario = closed_loop.scenario
    if scenario.station.force_sensor.has_noise:
        scenario = without_noise(scenario)
        notes.append("sensor noise removed (the analysis is of the noise-free loop)")
    loop = closed_loop if closed_loop is not None else ClosedLoop(scenario)
    timings["build"] = time.perf_counter() - started

    started = time.perf_counter()
    if equilibrium_guess is None:
        state, record = loop.settle(t_equilibrium, settle_time, start)
    else:
        state, record = equilibrium_guess, SettleRecord(np.zeros(0), np.zeros(0), None)
        if state.x.shape != (len(loop.states),):
            raise config_error("equilibrium_guess", f"{state.x.size} states",
                               f"must have the {len(loop.states)} discrete states of "
                               "this scenario's closed loop")
        notes.append("equilibrium refined from a given guess (no settling simulation)")
    tick, x = state.tick, state.x.copy()
    timings["settle"] = time.perf_counter() - started

    started = time.perf_counter()
    t = tick * loop.T
    time_invariant = t > loop.static_time + loop.T
    history = []
    if not time_invariant:
        notes.append(f"t = {t:.3f} s is before the task is static ({loop.static_time:g} s): "
                     "the map is time-varying there; linearized along the trajectory, "
                     "not refined")
    drift = math.nan
    if refine and time_invariant:
        x, history, drift = loop.refine(x, tick)
    x_next, force = loop.step(x, tick)
    scale = loop.scales()
    residual = float(np.max(np.abs(x_next[loop.active] - x[loop.active]) / scale))
    if history and history[-1] > 1.0:
        raise AnalysisError(
            f"no equilibrium near the state at t = {t:.3f} s (scaled fixed-point residual "
            f"{history[-1]:.1e} after Newton's method): the loop did not settle, it may "
            "be unstable; seed it with another scenario's equilibrium (equilibrium_guess, "
            "--guess_text)")
    if history and history[-1] > 1e-3:
        notes.append(f"the fixed point was not found to better than {history[-1]:.1e} "
                     "(scaled residual): the loop may be on a limit cycle, or chattering "
                     "on a discontinuity; linearized at the last state")
    timings["refine"] = time.perf_counter() - started

    started = time.perf_counter()
    A, C = loop.jacobian(x, tick)
    step_check = math.nan
    if check_steps:
        A_half, _ = loop.jacobian(x, tick, 0.5)
        step_check = _match_change(np.linalg.eigvals(A), np.linalg.eigvals(A_half))
        if step_check > 1e-3:
            notes.append(f"the map is not smooth here: its eigenvalues move by "
                         f"{step_check:.1e} when the steps are halved; the modes are "
                         "unreliable")
    checks = _check_left_out(loop, x, x_next, tick)
    timings["linearize"] = time.perf_counter() - started

    period = loop.period_ticks * loop.T
    states = [loop.states[i] for i in loop.active]
    after = record.after_contact
    deviation = (after.x - x)[loop.active] if after is not None else None
    modes = compute_modes(A, C, period, states, J=loop.augmented_jacobian(x),
                          deviation=deviation)
    return ModalAnalysis(scenario, t, period, states, x, A, C, force, modes,
                         bool(history), residual, history, drift, step_check, checks,
                         record.contact_time, record, notes, timings, loop, tick)


def without_noise(scenario: "Scenario"):
    """``scenario`` with its sensor noise removed (a copy; the same if it has none)."""
    if not scenario.station.force_sensor.has_noise:
        return scenario
    return apply_overrides(scenario, "{station: {force_sensor: {noise_std: "
                                     "[0, 0, 0, 0, 0, 0]}}}")


def _check_left_out(loop: ClosedLoop, x: np.ndarray, x_next: np.ndarray,
                    tick: int) -> typing.Dict[str, float]:
    """The checks of the module docstring (each expected 0)."""
    checks = {}
    if loop.held.size:
        checks["held"] = float(np.max(np.abs(x_next[loop.held] - x[loop.held])))
    if loop.output_only.size:
        perturbed = x.copy()
        perturbed[loop.output_only] += 1.0
        moved = loop.step(perturbed, tick)[0]
        checks["output-only"] = float(np.max(np.abs(moved[loop.active] -
                                                    x_next[loop.active])))
    if loop.derived.size:
        context = loop.diagram.CreateDefaultContext()
        loop.set_state(context, x_next)
        checks["derived"] = float(np.max(np.abs(
            loop.get_state(context)[loop.derived] - x_next[loop.derived])))
    # The map from a Context holding another time's abstract state (the plant's
    # sampled outputs): run one period elsewhere first, then restart at x.
    loop.step(loop.step(x, tick)[0], tick + loop.period_ticks)
    checks["abstract"] = float(np.max(np.abs(loop.step(x, tick)[0] - x_next)))
    return checks


def measure_ringing(t: np.ndarray, signal: np.ndarray, floor: float = 1e-7
                    ) -> typing.Tuple[float, float, int]:
    """Frequency (Hz) and damping ratio of an oscillation ``signal`` (about 0) sampled
    at times ``t``, from its zero crossings and the log decrement of its peaks.

    Zero crossings are located by linear interpolation; f = (crossings − 1) /
    (2 (t_last − t_first)). Between successive crossings the peak |signal| is refined
    by a parabola through the three samples around it; a least-squares line through
    ln|peak| against the peak times gives the decay rate σ, and ζ = σ / √(σ² + ω_d²),
    ω_d = 2π f (for a pure damped sinusoid exactly). Peaks below ``floor`` times the
    largest are ignored (round-off). Returns (f, ζ, number of half cycles used)."""
    t, y = np.asarray(t, dtype=float), np.asarray(signal, dtype=float)
    sign = np.signbit(y)
    idx = np.flatnonzero(sign[1:] != sign[:-1])
    crossings = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    peaks_t, peaks_a = [], []
    for a, b in zip(idx[:-1], idx[1:]):
        segment = np.abs(y[a + 1:b + 1])
        j = a + 1 + int(np.argmax(segment))
        if 0 < j < len(y) - 1:
            y0, y1, y2 = np.abs(y[j - 1:j + 2])
            denom = y0 - 2 * y1 + y2
            shift = 0.5 * (y0 - y2) / denom if denom != 0 else 0.0
            peaks_t.append(t[j] + shift * (t[j + 1] - t[j]))
            peaks_a.append(y1 - 0.25 * (y0 - y2) * shift)
    peaks_t, peaks_a = np.array(peaks_t), np.array(peaks_a)
    if peaks_a.size:
        keep = peaks_a > floor * peaks_a.max()
        last = np.argmin(keep) if not keep.all() else keep.size
        peaks_t, peaks_a = peaks_t[:last], peaks_a[:last]
        crossings = crossings[:last + 1]
    if crossings.size < 3 or peaks_a.size < 2:
        return math.nan, math.nan, int(peaks_a.size)
    frequency = (crossings.size - 1) / (2 * (crossings[-1] - crossings[0]))
    sigma = -np.polyfit(peaks_t, np.log(peaks_a), 1)[0]
    omega = 2 * math.pi * frequency
    return frequency, sigma / math.hypot(sigma, omega), int(peaks_a.size)
