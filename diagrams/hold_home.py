"""Hold REDIESTRO at its start posture with gravity compensation only (no TJ-HIC).

A first look at the station: the arm, the wrist sensor and pad, the table, in Meshcat,
recorded to a self-contained HTML file. Gravity compensation is Drake's InverseDynamics
(gravity mode) on the controller's model of the arm, in the controller's slot of the
station.

    python3 diagrams/hold_home.py [--scenario_text "{simulation_duration: 5}"]
"""

from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder

from tjhic_drake.controller import make_arm_model
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.cli import make_argument_parser, prepare_output_dir, run_main
from tjhic_drake.run.outputs import write_graphviz, write_scenario
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.simulate import run_simulation
from tjhic_drake.run.visualization import add_visualization
from tjhic_drake.station import make_station


def main(args) -> int:
    scenario = load_scenario(args.scenario_file, args.scenario_name, args.scenario_text)
    out = prepare_output_dir(args.out)
    arm = make_arm_model(scenario.directives, scenario.station.end_effector_frame,
                         scenario.controller.controller_model)
    check_scenario_against_arm(scenario, arm)
    builder = DiagramBuilder()
    station = builder.AddSystem(make_station(scenario))
    gravity = builder.AddNamedSystem("gravity_compensation", InverseDynamics(
        arm.plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation, arm.context))
    robot = scenario.station.robot_model
    builder.Connect(station.GetOutputPort(f"{robot}.state_estimated"),
                    gravity.get_input_port_estimated_state())
    builder.Connect(gravity.get_output_port_generalized_force(),
                    station.GetInputPort(f"{robot}.actuation"))
    visualization = add_visualization(builder, station, scenario.visualization)
    diagram = builder.Build()
    write_scenario(scenario, out)
    write_graphviz(diagram, out, "diagram")
    status, _ = run_simulation(
        diagram, scenario.simulation_duration,
        before_start=lambda _: visualization and visualization.start_recording())
    print(f"{status.status}{': ' + status.reason if status.reason else ''}: "
          f"{status.sim_time_s:.2f} s simulated in {status.wall_time_s:.2f} s")
    if visualization is not None:
        print(f"recording: {visualization.write_html(out / 'recording.html')}")
    return 0 if status.status == "completed" else 1


if __name__ == "__main__":
    run_main(main, make_argument_parser(
        "hold_home", __doc__.splitlines()[0], scenario_name="hold_home"))
