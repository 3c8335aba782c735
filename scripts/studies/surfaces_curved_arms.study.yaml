# Issue 25's rows 3-5 on the other arms, at other forces and stiffnesses
# (docs/surfaces.md, "The range checked"): the Panda and the UR5, default gains, the
# moving task frame, rasters and spirals as in surfaces_curved and surfaces_spiral.
#   python3 scripts/study.py scripts/studies/surfaces_curved_arms.study.yaml --out out/curved_arms
#
# Both arms start with the pad over the table's centre, 0.15 m up; the shapes' crowns
# are there, 0.1 m up (surface.height_offset), so the pad starts 5 cm above them.
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: panda
  overrides:
    visualization: {enabled: false}
    task: {frame: surface_normal, force_ramp_time: 1.0}
cases:
- name: panda_sphere_model_25N
  tags: {arm: panda, surface: sphere, normal_from: model}
  overrides:
    simulation_duration: 40.0
    desired_force: -25.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, height_offset: 0.1}
    task: {normal_from: model, path: raster,
           raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.05}}
- name: panda_sphere_force_10N_5kNm
  tags: {arm: panda, surface: sphere, normal_from: force}
  overrides:
    simulation_duration: 52.0
    desired_force: -10.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, height_offset: 0.1,
              stiffness: 5000.0}
    task: {normal_from: force, path: raster,
           raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.03}}
- name: panda_cylinder_spiral_30N
  tags: {arm: panda, surface: cylinder, normal_from: model}
  overrides:
    simulation_duration: 49.0
    desired_force: -30.0
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              height_offset: 0.1}
    task: {normal_from: model, path: spiral,
           spiral: {radius: 0.115, spacing: 0.04, speed: 0.05}}
- name: ur5_sphere_model
  scenario_name: ur5
  tags: {arm: ur5, surface: sphere, normal_from: model}
  overrides:
    simulation_duration: 40.0
    desired_force: -15.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, height_offset: 0.1}
    task: {normal_from: model, path: raster,
           raster: {size: [0.2, 0.2], spacing: 0.05, speed: 0.05}}
- name: ur5_sphere_force_spiral
  scenario_name: ur5
  tags: {arm: ur5, surface: sphere, normal_from: force}
  overrides:
    simulation_duration: 55.0
    desired_force: -15.0
    surface: {compliant: surface, shape: sphere, radius: 0.3, height_offset: 0.1}
    task: {normal_from: force, path: spiral,
           spiral: {radius: 0.1, spacing: 0.05, speed: 0.03}}
- name: ur5_cylinder_model_20kNm
  scenario_name: ur5
  tags: {arm: ur5, surface: cylinder, normal_from: model}
  overrides:
    simulation_duration: 56.0
    desired_force: -15.0
    surface: {compliant: surface, shape: cylinder, radius: 0.15, cylinder_axis: x,
              height_offset: 0.1, stiffness: 20000.0}
    # the pad presses a strip 31 mm wide at 15 N on 20 kN/m (44 mm on 10 kN/m): lanes
    # 4 cm apart left 92 % covered; 2.6 cm apart (spacing 0.028, 10 lanes)
    task: {normal_from: model, path: raster,
           raster: {size: [0.2, 0.2356], spacing: 0.028, speed: 0.05}}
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
