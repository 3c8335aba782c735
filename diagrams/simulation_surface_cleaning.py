"""The paper's simulation (§III.1, Table 1, Figs. 2-4): surface cleaning with posture control.

REDIESTRO approaches the table along the force-controlled direction z at F_d / B_d,
touches it, and holds F_d = -20 N for the rest of the 150 s run while x, y and the
orientation are held (Table 1's impedance, surface stiffness 10000 N/m) and the posture
task keeps q2 = 0.

    python3 diagrams/simulation_surface_cleaning.py [--scenario_text "{desired_force: -10}"]
"""

from tjhic_drake.run.execute import run_script

if __name__ == "__main__":
    run_script("simulation_surface_cleaning", __doc__.splitlines()[0],
               scenario_name="simulation_surface_cleaning")
