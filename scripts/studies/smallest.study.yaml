# The smallest study: the main scenario shortened to 5 s, over two forces and two
# surfaces (4 points).   python3 scripts/study.py scripts/studies/smallest.study.yaml --out out/smallest
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides: {simulation_duration: 5.0}
grid:
  desired_force: [-10.0, -20.0]
  surface.stiffness: [5000.0, 20000.0]
