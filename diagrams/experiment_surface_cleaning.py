"""The paper's second experiment (§III.2, Figs. 8-10): surface cleaning, approach then slide.

Segment 1: approach the surface along the force-controlled direction to F_d = -20 N with
the position and orientation fixed. Segment 2: slide along a position-controlled
direction while holding the force, with the posture task q2 = 0; about 150 s, with the
experiment's gains.

    python3 diagrams/experiment_surface_cleaning.py [--scenario_text "{...}"]
"""

from tjhic_drake.run.execute import run_script

if __name__ == "__main__":
    run_script("experiment_surface_cleaning", __doc__.splitlines()[0],
               scenario_name="experiment_surface_cleaning")
