# Issue 25's second row (docs/surfaces.md): two materials side by side, 3 and 30 kN/m,
# the seam crossed while sliding, with the default settings, on REDIESTRO and the Panda,
# soft to stiff and stiff to soft, pressing with 5, 20 and 40 N.
#   python3 scripts/study.py scripts/studies/surfaces_seam.study.yaml --out out/seam
#
# The surface (surface.compliant: surface) is in two strips along its y axis, the seam at
# y = 0.1 m of the table frame; the pad (0.15 m along y) starts at y = 0, 2.5 cm clear of
# it, holds to 8 s, then slides 0.2 m along y over 8-16 s (minimum jerk, peak 47 mm/s)
# and ends on the other strip, 2.5 cm past the seam; it holds to 18 s. The pad covers the
# seam for about 2.4 s of the slide. force_error_moving_max_N is the slide's peak error.
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    simulation_duration: 18.0
    visualization: {enabled: false}
    task:
      force_ramp_time: 1.0
      waypoints: [{time: 0.0}, {time: 8.0}, {time: 16.0, offset: [0.0, 0.2, 0.0]}]
cases:
- name: rediestro_soft_to_stiff
  tags: {arm: rediestro, crossing: soft_to_stiff}
  overrides: &rediestro
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    surface: &soft_to_stiff
      compliant: surface
      stiffness: 3000.0
      materials: [{start: 0.1, stiffness: 30000.0}]
- name: rediestro_stiff_to_soft
  tags: {arm: rediestro, crossing: stiff_to_soft}
  overrides:
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    surface: &stiff_to_soft
      compliant: surface
      stiffness: 30000.0
      materials: [{start: 0.1, stiffness: 3000.0}]
- name: panda_soft_to_stiff
  scenario_name: panda
  tags: {arm: panda, crossing: soft_to_stiff}
  overrides:
    surface: {<<: *soft_to_stiff, height_offset: 0.1}
- name: panda_stiff_to_soft
  scenario_name: panda
  tags: {arm: panda, crossing: stiff_to_soft}
  overrides:
    surface: {<<: *stiff_to_soft, height_offset: 0.1}
grid:
  desired_force: [-5.0, -20.0, -40.0]
metrics: [force_error_moving_rms_N, force_error_moving_max_N, force_error_static_max_N,
          contact_time_s, contact_losses]
pass_if:
  status: completed
  force_error_moving_rms_N: {max: 0.5}
  force_error_moving_max_N: {max: 2.0}
time_limit: 600
