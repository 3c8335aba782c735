# Every control rate a real arm runs at (docs/rates.md): TJ-HIC with the gain rule's
# gains (controller.gains: derived) on REDIESTRO, the Panda and the UR5, at 1, 2, 4 and
# 8 ms, with no transport delay and with one period of it (station.actuation_delay), on
# surfaces of 3 to 100 kN/m, pressing with 10 and 30 N.
#   python3 scripts/study.py scripts/studies/rates.study.yaml --out out/rates
#   python3 scripts/rates_report.py out/rates        # docs/rates.md's table
#
# Each arm runs two cases:
#   main   the paper's main task (diagrams/simulation_surface_cleaning.py): approach
#          along the force axis, touch down, hold F_d with the pose fixed;
#   slide  the sliding task's first slide (diagrams/experiment_surface_cleaning.py),
#          at its speed (5 mm/s) but shorter: approach, touch down (near 2 s) and hold
#          to 7 s, then slide 0.05 m along y in 10 s (the experiment: hold to 20 s,
#          0.15 m in 30 s). docs/rates.md compares the two lengths on REDIESTRO.
# REDIESTRO's sliding scenario carries the paper's experimental gains (gains:
# explicit); here it gets derived gains like everything else.
#
# The log is kept at the plant's step (1 ms), so that a limit cycle at any control
# rate's Nyquist frequency shows in the metrics instead of aliasing into a flat error.
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    logging: {period: 0.001}
    controller: {gains: derived}
cases:
- name: rediestro_main
  tags: {task: main, arm: rediestro}
  overrides: {simulation_duration: 30.0}
- name: panda_main
  scenario_name: panda
  tags: {task: main, arm: panda}
  overrides: {simulation_duration: 15.0}
- name: ur5_main
  scenario_name: ur5
  tags: {task: main, arm: ur5}
  overrides: {simulation_duration: 15.0}
- name: rediestro_slide
  scenario_file: ../../diagrams/experiment_surface_cleaning.scenario.yaml
  scenario_name: experiment_surface_cleaning
  tags: {task: slide, arm: rediestro}
  overrides: &first_slide
    simulation_duration: 17.0
    task:
      waypoints:
      - {time: 0.0}
      - {time: 7.0}
      - {time: 17.0, offset: [0.0, 0.05, 0.0]}
    controller: {gains: derived, atjcm: {K_p: [], sigma: [], K_v: []}}
- name: panda_slide
  scenario_file: ../../diagrams/experiment_surface_cleaning.scenario.yaml
  scenario_name: panda
  tags: {task: slide, arm: panda}
  overrides: *first_slide
- name: ur5_slide
  scenario_file: ../../diagrams/experiment_surface_cleaning.scenario.yaml
  scenario_name: ur5
  tags: {task: slide, arm: ur5}
  overrides: *first_slide
grid:
  controller.control_period: [0.001, 0.002, 0.004, 0.008]
  station.actuation_delay: {of: controller.control_period, times: [0.0, 1.0]}
  surface.stiffness: [3000.0, 10000.0, 30000.0, 100000.0]
  desired_force: [-10.0, -30.0]
metrics: [force_settle_after_contact_s, force_error_steady_max_N, position_error_max_m,
          force_error_moving_rms_N]
time_limit: 900
# The issue's targets, per task and rate (docs/rates.md):
#   main:  settle after contact, steady max |F - F_d|, x, y error over the run;
#   slide: RMS force error while sliding, position error over the run (8 ms: reported,
#          no bound).
pass_if_by: [task, controller.control_period]
pass_if: {status: completed}
criteria:
  main@0.001: &main_fast
    status: completed
    force_settle_after_contact_s: {max: 2.0}
    force_error_steady_max_N: {max: 0.05}
    position_error_max_m: {max: 0.0005}
  main@0.002: *main_fast
  main@0.004:
    status: completed
    force_settle_after_contact_s: {max: 3.0}
    force_error_steady_max_N: {max: 0.1}
    position_error_max_m: {max: 0.001}
  main@0.008:
    status: completed
    force_settle_after_contact_s: {max: 5.0}
    force_error_steady_max_N: {max: 0.2}
    position_error_max_m: {max: 0.002}
  slide@0.001: &slide_fast
    status: completed
    force_error_moving_rms_N: {max: 0.2}
    position_error_max_m: {max: 0.02}
  slide@0.002: *slide_fast
  slide@0.004:
    status: completed
    force_error_moving_rms_N: {max: 0.4}
    position_error_max_m: {max: 0.025}
  slide@0.008:
    status: completed
    force_error_moving_rms_N: {max: 1.0}
