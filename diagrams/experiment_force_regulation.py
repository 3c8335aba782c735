"""The paper's first experiment (§III.2, Figs. 6-7): force regulation at F_d = -10 N.

The arm approaches the surface along the force-controlled direction and then holds
F_d = -10 N for 80 s, with the position and orientation fixed in the position-controlled
directions; the experiment's gains K_p, K_v, σ.

    python3 diagrams/experiment_force_regulation.py [--scenario_text "{...}"]
"""

from tjhic_drake.run.execute import run_script

if __name__ == "__main__":
    run_script("experiment_force_regulation", __doc__.splitlines()[0],
               scenario_name="experiment_force_regulation")
