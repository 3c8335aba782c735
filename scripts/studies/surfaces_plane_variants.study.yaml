# Variants of surfaces_plane.study.yaml at stiffnesses and forces it does not hold, and on
# a third arm, the UR5 (docs/surfaces.md): the same task and pass_if.
#   python3 scripts/study.py scripts/studies/surfaces_plane_variants.study.yaml --out out/plane_variants
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    simulation_duration: 14.0
    visualization: {enabled: false}
    surface: {compliant: surface}
    task:
      force_ramp_time: 1.0
      waypoints: [{time: 0.0}, {time: 8.0}, {time: 12.0, offset: [0.0, 0.1, 0.0]}]
cases:
- name: rediestro
  tags: {arm: rediestro}
  overrides:
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
- name: panda
  scenario_name: panda
  tags: {arm: panda}
  overrides:
    surface: {compliant: surface, height_offset: 0.1}
- name: ur5
  scenario_name: ur5
  tags: {arm: ur5}
  overrides:
    surface: {compliant: surface, height_offset: 0.1}
grid:
  surface.stiffness: [1000.0, 1500.0, 5000.0, 70000.0]
  desired_force: [-12.0, -33.0, -40.0]
metrics: [force_error_static_max_N, force_error_moving_rms_N, force_error_moving_max_N,
          contact_time_s]
pass_if:
  status: completed
  force_error_static_max_N: {max: 0.05}
  force_error_moving_rms_N: {max: 0.2}
time_limit: 600
