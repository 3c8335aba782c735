"""Hold REDIESTRO at its start posture with gravity compensation only (no TJ-HIC).

A first look at the station: the arm, the wrist sensor and pad, the table, in Meshcat,
recorded to a self-contained HTML file. Gravity compensation is Drake's InverseDynamics
(gravity mode) on the controller's model of the arm, in the controller's slot of the
station (``controller.kind: gravity_compensation``; tjhic_drake.controller_slot). Like every script it writes
metrics (how far the arm drifts from its start pose), the log, figures and the recording,
under the watchdog.

    python3 diagrams/hold_home.py [--scenario_text "{simulation_duration: 5}"]
"""

from tjhic_drake.run.execute import run_script

if __name__ == "__main__":
    run_script("hold_home", __doc__.splitlines()[0], scenario_name="hold_home")
