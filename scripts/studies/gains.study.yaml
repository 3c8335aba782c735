# A gains study: the ATJCM's stiffness and joint damping scaled from the main
# scenario's (K_p σ / 2 = 100 kN/m), 3 x 4 points, the force error as the result.
#   python3 scripts/study.py scripts/studies/gains.study.yaml --out out/gains
# The window is the robustness campaign's: the pad starts 5 cm above the table,
# touches down, holds F_d = -20 N, slides 0.1 m along y (4-8 s), holds (to 10 s).
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                       -0.122912115915, 0.136337851652, 0.015794759354]
    simulation_duration: 10.0
    task:
      force_ramp_time: 1.0
      waypoints: [{time: 0.0}, {time: 4.0}, {time: 8.0, offset: [0.0, 0.1, 0.0]}]
    # The main scenario's 1 kHz gains of the hand design that preceded the gain rule,
    # written out (gains: explicit), so that the factors scale known numbers; its
    # derived gains follow the rate instead (docs/rates.md).
    controller:
      hicm: {force_travel_limit: 0.1}
      gains: explicit
      atjcm: {K_p: [4000, 4000, 4000, 900, 900, 900, 400], sigma: [50, 50, 50, 60, 60, 60, 100],
              K_v: [10, 10, 10, 6, 5, 4, 1.5], task_damping: [325, 530, 1336, 42, 48, 12, 43]}
grid:
  controller.atjcm.K_p: {scale: [0.25, 1.0, 4.0]}
  controller.atjcm.K_v: {scale: [0.5, 1.0, 4.0, 16.0]}
metrics: [force_error_static_max_N, force_error_moving_rms_N, position_error_max_m,
          force_settle_after_contact_s]
pass_if:
  status: completed
  force_error_static_max_N: {max: 0.05}
  force_error_moving_rms_N: {max: 0.2}
time_limit: 300
