# Issue 25's rows 3-5 on forces and stiffnesses the main curved study does not use
# (surfaces_curved.study.yaml, its base and targets): REDIESTRO, default gains.
#   python3 scripts/study.py scripts/studies/surfaces_curved_variants.study.yaml --out out/cv
#
# The lanes' spacing must stay within the patch the pad presses: 2 √(2 R δ) on a sphere
# (δ the depth at F_d: the secant surface.stiffness at 20 N, F ∝ δ²), 62 mm at 15 N on
# 10 kN/m, 37 mm at 15 N on 30 kN/m; so the stiff sphere's raster is 3 cm apart (and
# its spiral's turns 2.5 cm).
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    visualization: {enabled: false}
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    task: {frame: surface_normal, path: raster, force_ramp_time: 1.0}
points:
- name: sphere_model_25N_10kNm
  overrides:
    simulation_duration: 40.0
    desired_force: -25.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, crown: [-0.05, 0.0]}
    task: {normal_from: model, raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.05}}
  pass_if: model
- name: sphere_force_10N_5kNm
  overrides:
    simulation_duration: 52.0
    desired_force: -10.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, crown: [-0.05, 0.0],
              stiffness: 5000.0}
    task: {normal_from: force, raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.03}}
  pass_if: force
- name: sphere_model_15N_30kNm
  overrides:
    simulation_duration: 52.0
    desired_force: -15.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, crown: [-0.05, 0.0],
              stiffness: 30000.0}
    task: {normal_from: model, raster: {size: [0.2, 0.2], spacing: 0.03, speed: 0.05}}
  pass_if: model
- name: sphere_model_15N_30kNm_spiral
  overrides:
    simulation_duration: 50.0
    desired_force: -15.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, crown: [-0.05, 0.0],
              stiffness: 30000.0}
    task: {normal_from: model, path: spiral,
           spiral: {radius: 0.1, spacing: 0.03, speed: 0.05}}
  pass_if: model
- name: cylinder_model_30N
  overrides:
    simulation_duration: 50.0
    desired_force: -30.0
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              crown: [-0.05, 0.0]}
    task: {normal_from: model, raster: {size: [0.2, 0.2356], spacing: 0.04,
                                        speed: 0.05}}
  pass_if: model
metrics: [force_error_static_max_N, force_error_moving_rms_N, force_error_moving_max_N,
          coverage_fraction, normal_error_moving_max_deg]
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
time_limit: 900
