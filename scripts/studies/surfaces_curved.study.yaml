# Issue 25's rows 3-5 (docs/surfaces.md): curved surfaces cleaned with a raster in the
# moving task frame (task.frame: surface_normal), on REDIESTRO and the Panda, default
# gains:
#   python3 scripts/study.py scripts/studies/surfaces_curved.study.yaml --out out/curved
#
# * sphere R 0.3 m, a 0.2 x 0.2 m patch about its crown, F_d -15 N, lanes 5 cm apart,
#   the normal from the model (row 3, at 50 mm/s) and from the wrench (row 4, at
#   30 mm/s: at 50 mm/s the estimate's lag, 1.6°, let the turns between lanes ring the
#   pressed wrist, docs/surfaces.md);
# * a horizontal cylinder R 0.15 m, lanes along its axis over 90° of its arc (v, the
#   arc length, ±0.118 m), 4 cm apart, F_d -15 N, the normal from the model (row 5, at
#   50 mm/s).
#
# The raster (controller/coverage_path.py): every axis position-controlled, the pad
# goes 5 cm above the first lane's start along its normal by 4 s; then F_d ramps over
# 1 s and it comes down the normal at F_d / B_d, holds until 10 s (the static window),
# and runs the lanes and the half circles between them without stopping. The surface
# is soft itself, 10 kN/m (surface.compliant: surface, the shape's secant at 20 N).
# REDIESTRO's sphere is 0.1 m further from its base than its start (crown x -0.05):
# nearer, at the patch's edge facing the base, its wrist passes within 0.03 of σ_min
# and the force rang to 2.8 N at a turn.
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    desired_force: -15.0
    visualization: {enabled: false}
    task:
      frame: surface_normal
      path: raster
      force_ramp_time: 1.0
cases:
- name: rediestro_sphere_model
  tags: {arm: rediestro, surface: sphere, normal_from: model}
  overrides: &rediestro_sphere
    simulation_duration: 40.0
    # the pad 5 cm above the table (scripts/find_start_posture.py)
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    surface: {compliant: surface, shape: sphere, radius: 0.3, crown: [-0.05, 0.0]}
    task: {normal_from: model, raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.05}}
- name: rediestro_sphere_force
  tags: {arm: rediestro, surface: sphere, normal_from: force}
  overrides:
    <<: *rediestro_sphere
    simulation_duration: 52.0
    task: {normal_from: force, raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.03}}
- name: rediestro_cylinder_model
  tags: {arm: rediestro, surface: cylinder, normal_from: model}
  overrides:
    simulation_duration: 50.0
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              crown: [-0.05, 0.0]}
    task: {normal_from: model, raster: {size: [0.2, 0.2356], spacing: 0.04,
                                        speed: 0.05}}
- name: panda_sphere_model
  scenario_name: panda
  tags: {arm: panda, surface: sphere, normal_from: model}
  overrides: &panda_sphere
    simulation_duration: 40.0
    # the Panda's pad starts over the table's centre, 5 cm above the crown
    surface: {compliant: surface, shape: sphere, radius: 0.3, height_offset: 0.1}
    task: {normal_from: model, raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.05}}
- name: panda_sphere_force
  scenario_name: panda
  tags: {arm: panda, surface: sphere, normal_from: force}
  overrides:
    <<: *panda_sphere
    simulation_duration: 52.0
    task: {normal_from: force, raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.03}}
- name: panda_cylinder_model
  scenario_name: panda
  tags: {arm: panda, surface: cylinder, normal_from: model}
  overrides:
    simulation_duration: 50.0
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              height_offset: 0.1}
    task: {normal_from: model, raster: {size: [0.2, 0.2356], spacing: 0.04,
                                        speed: 0.05}}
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
