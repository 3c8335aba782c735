# Rates off the grid of rates.study.yaml (docs/rates.md, "Variants not in the grid"):
# periods that are not a power of two, a delay that is not a whole period, a softer
# surface and a larger force than the grid's, and an arm the grid does not have (the
# xArm7 of docs/own_arm.md). Each case is one point, judged by the targets (its tag
# target) of the grid's row at or above its period (3 ms by the 4 ms row, 6 ms by the
# 8 ms row; a delay longer than the period by the next row).
#   python3 scripts/study.py scripts/studies/rates_variants.study.yaml --out out/rates_variants
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    logging: {period: 0.001}
    controller: {gains: derived}
    simulation_duration: 30.0
cases:
- name: rediestro_3ms_delay_1ms
  overrides:
    controller: {control_period: 0.003}
    station: {actuation_delay: 0.001}
    surface: {stiffness: 10000.0}
    desired_force: -20.0
  tags: {target: main@0.004}
- name: rediestro_6ms_delay_6ms
  overrides:
    controller: {control_period: 0.006}
    station: {actuation_delay: 0.006}
    surface: {stiffness: 30000.0}
    desired_force: -20.0
  tags: {target: main@0.008}
- name: rediestro_2ms_delay_2ms_1kN
  overrides:
    controller: {control_period: 0.002}
    station: {actuation_delay: 0.002}
    surface: {stiffness: 1000.0}
    desired_force: -10.0
  tags: {target: main@0.002}
- name: rediestro_5ms_delay_5ms_50kN_40N
  overrides:
    controller: {control_period: 0.005}
    station: {actuation_delay: 0.005}
    surface: {stiffness: 50000.0}
    desired_force: -40.0
  tags: {target: main@0.008}
- name: panda_4ms_delay_4ms_40N
  scenario_name: panda
  overrides:
    simulation_duration: 15.0
    controller: {control_period: 0.004}
    station: {actuation_delay: 0.004}
    surface: {stiffness: 100000.0}
    desired_force: -40.0
  tags: {target: main@0.004}
- name: ur5_2ms_delay_4ms
  scenario_name: ur5
  overrides:
    simulation_duration: 15.0
    controller: {control_period: 0.002}
    station: {actuation_delay: 0.004}
    surface: {stiffness: 20000.0}
    desired_force: -25.0
  tags: {target: main@0.004}
- name: xarm7_4ms_delay_4ms
  scenario_file: rates_variants_xarm7.scenario.yaml
  scenario_name: xarm7
  overrides:
    simulation_duration: 15.0
    controller: {control_period: 0.004}
    station: {actuation_delay: 0.004}
    surface: {stiffness: 10000.0}
    desired_force: -20.0
  tags: {target: main@0.004}
- name: xarm7_2ms_delay_2ms_30N
  scenario_file: rates_variants_xarm7.scenario.yaml
  scenario_name: xarm7
  overrides:
    simulation_duration: 15.0
    controller: {control_period: 0.002}
    station: {actuation_delay: 0.002}
    surface: {stiffness: 30000.0}
    desired_force: -30.0
  tags: {target: main@0.002}
- name: rediestro_slide_3ms_delay_1ms
  scenario_file: ../../diagrams/experiment_surface_cleaning.scenario.yaml
  scenario_name: experiment_surface_cleaning
  overrides:
    simulation_duration: 17.0
    task:
      waypoints:
      - {time: 0.0}
      - {time: 7.0}
      - {time: 17.0, offset: [0.0, 0.05, 0.0]}
    controller: {gains: derived, atjcm: {K_p: [], sigma: [], K_v: []},
                 control_period: 0.003}
    station: {actuation_delay: 0.001}
    surface: {stiffness: 10000.0}
    desired_force: -20.0
  tags: {target: slide@0.004}
pass_if_by: [target]
metrics: [force_settle_after_contact_s, force_error_steady_max_N, position_error_max_m,
          force_error_moving_rms_N]
time_limit: 1800
# rates.study.yaml's targets for the main task.
criteria:
  main@0.002:
    status: completed
    force_settle_after_contact_s: {max: 2.0}
    force_error_steady_max_N: {max: 0.05}
    position_error_max_m: {max: 0.0005}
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
  slide@0.004:
    status: completed
    force_error_moving_rms_N: {max: 0.4}
    position_error_max_m: {max: 0.025}
