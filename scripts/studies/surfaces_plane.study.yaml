# Issue 25's first row (docs/surfaces.md): a plane of unknown stiffness, 1 to 100 kN/m,
# pressed with 5 to 40 N, with the default settings (the contact damping schedule, which
# estimates the surface's stiffness online: docs/contact.md), on REDIESTRO and the Panda.
#   python3 scripts/study.py scripts/studies/surfaces_plane.study.yaml --out out/plane
#
# The surface is soft itself (surface.compliant: surface: a compliant layer 0.2 m thick,
# under a much stiffer pad), so that 40 N on 1 kN/m, 40 mm deep, is a surface the model
# carries.
# The task: approach from 5 cm above at |F_d| / B_d (4.5 s at 5 N), hold to 8 s, slide
# 0.1 m along y over 8-12 s (minimum jerk, peak 47 mm/s), hold to 14 s. The static
# window is the hold after the force has settled (metrics: force_error_static_max_N),
# the moving one the slide in contact.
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
    # the pad 5 cm above the table (scripts/find_start_posture.py)
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
- name: panda
  scenario_name: panda
  tags: {arm: panda}
  overrides:
    surface: {compliant: surface, height_offset: 0.1}   # the pad 5 cm above it
grid:
  surface.stiffness: [1000.0, 3000.0, 10000.0, 30000.0, 100000.0]
  desired_force: [-5.0, -20.0, -40.0]
metrics: [force_error_static_max_N, force_error_moving_rms_N, force_error_steady_max_N,
          contact_time_s, contact_stiffness_estimate_N_per_m]
pass_if:
  status: completed
  force_error_static_max_N: {max: 0.05}
  force_error_moving_rms_N: {max: 0.2}
time_limit: 600
