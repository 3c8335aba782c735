"""Runs the TJ-HIC controller (or the scenario's controller.kind) against an arm's
driver over LCM: drake-franka-driver's torque messages, drake-iiwa-driver's, or
scripts/serve_station.py standing in for the arm (tjhic_drake/hardware/
controller_client.py; docs/hardware.md).

    python3 scripts/run_controller.py [--scenario_file F] [--scenario_name N]
        [--scenario_text YAML] [--out DIR] [--lcm URL] [--debug]

One control tick per status message, behind the safety layer (hardware.safety). It
refuses to engage until the status and the sensor's messages come and while the arm is
away from initial_position (one line, exit 2, nothing commanded); it stops, with a zero
command and every output kept, when a limit is breached, a message stops coming, or a
signal comes (exit 1). It writes what a simulation run writes (log, metrics with the
loop's timing, figures, recording of the measured posture, scenario, gains) to --out.
"""

from tjhic_drake.hardware.cli import hardware_script
from tjhic_drake.hardware.controller_client import run_controller

if __name__ == "__main__":
    hardware_script("run_controller", __doc__, run_controller)
