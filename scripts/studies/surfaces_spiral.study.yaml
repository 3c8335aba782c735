# Issue 25's coverage by a spiral (task.path: spiral, docs/surfaces.md): rows 3-5 with a
# spiral instead of a raster, on REDIESTRO and the Panda, in the moving task frame,
# default gains:
#   python3 scripts/study.py scripts/studies/surfaces_spiral.study.yaml --out out/spiral
#
# * sphere R 0.3 m, a disc of radius 0.1 m about its crown (inside row 3's 0.2 x 0.2 m
#   patch), turns 5 cm apart, F_d -15 N, the normal from the model (at 50 mm/s) and
#   from the wrench (at 30 mm/s, as the raster's: docs/surfaces.md);
# * the horizontal cylinder R 0.15 m, a disc of radius 0.115 m in (u, v), v the arc
#   length: 88° of its arc across the disc's diameter, turns 4 cm apart (3 turns,
#   3.8 cm), F_d -15 N, the normal from the model, at 50 mm/s.
#
# The spiral (controller/coverage_path.py) starts at the disc's centre: every axis
# position-controlled, the pad goes 5 cm above it along its normal by 4 s, then F_d ramps
# over 1 s and it comes down the normal, holds until 10 s (the static window), and runs
# the spiral out to the edge and once round it, without stopping. The surface is soft
# itself, 10 kN/m (surface.compliant: surface). Placements as surfaces_curved's.
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    desired_force: -15.0
    visualization: {enabled: false}
    task:
      frame: surface_normal
      path: spiral
      force_ramp_time: 1.0
cases:
- name: rediestro_sphere_model
  tags: {arm: rediestro, surface: sphere, normal_from: model}
  overrides: &rediestro_sphere
    simulation_duration: 38.0
    # the pad 5 cm above the table (scripts/find_start_posture.py)
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    surface: {compliant: surface, shape: sphere, radius: 0.3, crown: [-0.05, 0.0]}
    task: {normal_from: model, spiral: {radius: 0.1, spacing: 0.05, speed: 0.05}}
- name: rediestro_sphere_force
  tags: {arm: rediestro, surface: sphere, normal_from: force}
  overrides:
    <<: *rediestro_sphere
    simulation_duration: 55.0
    task: {normal_from: force, spiral: {radius: 0.1, spacing: 0.05, speed: 0.03}}
- name: rediestro_cylinder_model
  tags: {arm: rediestro, surface: cylinder, normal_from: model}
  overrides:
    simulation_duration: 49.0
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              crown: [-0.05, 0.0]}
    task: {normal_from: model, spiral: {radius: 0.115, spacing: 0.04, speed: 0.05}}
- name: panda_sphere_model
  scenario_name: panda
  tags: {arm: panda, surface: sphere, normal_from: model}
  overrides: &panda_sphere
    simulation_duration: 38.0
    # the Panda's pad starts over the table's centre, 5 cm above the crown
    surface: {compliant: surface, shape: sphere, radius: 0.3, height_offset: 0.1}
    task: {normal_from: model, spiral: {radius: 0.1, spacing: 0.05, speed: 0.05}}
- name: panda_sphere_force
  scenario_name: panda
  tags: {arm: panda, surface: sphere, normal_from: force}
  overrides:
    <<: *panda_sphere
    simulation_duration: 55.0
    task: {normal_from: force, spiral: {radius: 0.1, spacing: 0.05, speed: 0.03}}
- name: panda_cylinder_model
  scenario_name: panda
  tags: {arm: panda, surface: cylinder, normal_from: model}
  overrides:
    simulation_duration: 49.0
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              height_offset: 0.1}
    task: {normal_from: model, spiral: {radius: 0.115, spacing: 0.04, speed: 0.05}}
metrics: [force_error_static_max_N, force_error_moving_rms_N, force_error_moving_max_N,
          coverage_fraction, normal_error_static_max_deg, normal_error_moving_max_deg,
          contact_time_s]
# The issue's targets: the model's normal (rows 3 and 5) and the wrench's (row 4).
pass_if:
  status: completed
criteria:
  model:
    status: completed
    force_error_static_max_N: {max: 0.05}
    force_error_moving_rms_N: {max: 0.3}
    coverage_fraction: {min: 0.95}
    normal_error_moving_max_deg: {max: 2.0}
  force:
    status: completed
    force_error_static_max_N: {max: 0.1}
    force_error_moving_rms_N: {max: 0.5}
    coverage_fraction: {min: 0.90}
    normal_error_moving_max_deg: {max: 5.0}
pass_if_by: [normal_from]
time_limit: 900
