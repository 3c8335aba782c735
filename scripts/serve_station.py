"""Serves the simulated station behind a driver's LCM messages, in real time, for
scripts/run_controller.py or any controller that speaks drake-franka-driver's (or
drake-iiwa-driver's) torque messages (tjhic_drake/hardware/station_server.py;
docs/hardware.md).

    python3 scripts/serve_station.py [--scenario_file F] [--scenario_name N]
        [--scenario_text YAML] [--out DIR] [--lcm URL] [--debug]

It publishes the wrist sensor (lcmt_force_torque) and the driver's status every control
period, applies each torque command from the driver's next tick (one period after the
status it answers), holds the arm on its brakes until the first command, and stops it
(brakes) when commands stop coming (hardware.command_timeout). It serves until a signal
(SIGINT, SIGTERM) or until its watchdog has stopped the arm after a session, then
writes its log, metrics (from the true contact force), recording of the true scene and
scenario to --out. Default scenario: the main file's ``hardware`` (the main task, a
transport delay of one period); the controller's fields (its gains) are for the
controller, the station uses its period. Exit status: 0 completed, 1 stopped by a
signal or an error, 2 bad input.
"""

from tjhic_drake.hardware.cli import hardware_script
from tjhic_drake.hardware.station_server import serve_station

if __name__ == "__main__":
    hardware_script("serve_station", __doc__, serve_station)
