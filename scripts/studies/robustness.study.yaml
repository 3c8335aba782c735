# The robustness campaign: the main scenario under one fault at a time, pass or fail.
# python3 scripts/study.py scripts/studies/robustness.study.yaml --out out/robustness
# (scripts/robustness.py --write runs it and writes the table into docs/robustness.md.)
#
# Each point is the main scenario (its gains and Table 1's impedance) over a shortened
# but representative window: the pad starts 5 cm above the table, touches down, holds
# F_d = -20 N, slides 0.1 m along y (4-8 s) and holds again (to 10 s).
base:
  scenario_file: ../../diagrams/simulation_surface_cleaning.scenario.yaml
  scenario_name: simulation_surface_cleaning
  overrides:
    initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528, -0.122912115915,
      0.136337851652, 0.015794759354]
    simulation_duration: 10.0
    visualization: {enabled: false}
    task:
      force_ramp_time: 1.0
      waypoints:
      - {time: 0.0}
      - {time: 4.0}
      - time: 8.0
        offset: [0.0, 0.1, 0.0]
    controller:
      hicm: {force_travel_limit: 0.1}
metrics: [force_error_steady_rms_N, force_error_moving_rms_N, position_error_max_m,
          posture_error_max_rad]
time_limit: 300
# The pass criteria, stated once:
#   standard: completed; steady RMS force error <= 1 N (5 % of F_d); RMS while sliding
#     <= 2 N; x, y error <= 20 mm (the paper's experimental bound; while sliding, friction
#     alone displaces the reference by mu F / K_d = 7 mm); |q2| <= 5 mrad.
#   contact (the contact-quality bounds of docs/contact.md): settled (+-5 %) within 2 s
#     of first contact, then within 0.05 N before the slide, 0.2 N RMS while sliding.
#   edge (the pad slides off the table): completed, and bounded: the end-effector
#     stays above 0.10 m below the table top (z = 0.07 m) and within 0.6 m of its start.
criteria:
  standard:
    status: completed
    force_error_steady_rms_N: {max: 1.0}
    force_error_moving_rms_N: {max: 2.0}
    position_error_max_m: {max: 0.02}
    posture_error_max_rad: {max: 0.005}
  contact:
    status: completed
    force_settle_after_contact_s: {max: 2.0}
    force_error_static_max_N: {max: 0.05}
    force_error_moving_rms_N: {max: 0.2}
    position_error_max_m: {max: 0.02}
    posture_error_max_rad: {max: 0.005}
  edge:
    status: completed
    end_effector_z_min_m: {min: -0.03}
    lateral_travel_max_m: {max: 0.6}
# (1 kHz, the default control rate, is the nominal point.)
points:
- name: nominal
  what: "no fault"
  pass_if: standard
- name: mass_0.8
  what: "controller's masses x0.8 (gravity model too light)"
  overrides: {"controller": {"controller_model": {"mass_scale": 0.8}}}
  pass_if: standard
- name: mass_1.2
  what: "controller's masses x1.2 (gravity model too heavy)"
  overrides: {"controller": {"controller_model": {"mass_scale": 1.2}}}
  pass_if: standard
- name: joint_friction
  what: "unmodeled joint friction: Coulomb 2 N·m (joints 1-4), 1 N·m (5-7), viscous 2 N·m·s/rad"
  overrides: {"station": {"joint_friction": {"coulomb": [2, 2, 2, 2, 1, 1, 1], "viscous": [2, 2, 2, 2, 2, 2, 2]}}}
  pass_if: standard
- name: noise
  what: "sensor noise 0.2 N (2 mN·m) std, no filter"
  overrides: {"station": {"force_sensor": {"noise_std": [0.2, 0.2, 0.2, 0.002, 0.002, 0.002]}}}
  pass_if: standard
- name: noise_filtered
  what: "sensor noise 0.2 N std, 10 ms low-pass filter"
  overrides: {"station": {"force_sensor": {"noise_std": [0.2, 0.2, 0.2, 0.002, 0.002, 0.002], "filter_time_constant": 0.01}}}
  pass_if: standard
- name: bias
  what: "sensor bias (0.2, -0.1, 0.5) N, no filter"
  overrides: {"station": {"force_sensor": {"bias": [0.2, -0.1, 0.5, 0.0, 0.0, 0.0]}}}
  pass_if: standard
- name: bias_filtered
  what: "sensor bias (0.2, -0.1, 0.5) N, 10 ms low-pass filter"
  overrides: {"station": {"force_sensor": {"bias": [0.2, -0.1, 0.5, 0.0, 0.0, 0.0], "filter_time_constant": 0.01}}}
  pass_if: standard
- name: stiffness_1000
  what: "surface 1000 N/m"
  overrides: {"surface": {"stiffness": 1000}}
  pass_if: contact
- name: stiffness_3000
  what: "surface 3000 N/m"
  overrides: {"surface": {"stiffness": 3000}}
  pass_if: contact
- name: stiffness_30000
  what: "surface 30000 N/m"
  overrides: {"surface": {"stiffness": 30000}}
  pass_if: contact
- name: stiffness_100000
  what: "surface 100000 N/m"
  overrides: {"surface": {"stiffness": 100000}}
  pass_if: contact
- name: surface_up_1cm
  what: "table 1 cm higher than expected (earlier contact)"
  overrides: {"surface": {"height_offset": 0.01}}
  pass_if: standard
- name: surface_down_1cm
  what: "table 1 cm lower than expected (later contact)"
  overrides: {"surface": {"height_offset": -0.01}}
  pass_if: standard
- name: friction_low
  what: "pad-table friction μ 0.1 while sliding"
  overrides: {"surface": {"mu_static": 0.1, "mu_dynamic": 0.1}}
  pass_if: standard
- name: friction_high
  what: "pad-table friction μ 1.0/0.8 while sliding"
  overrides: {"surface": {"mu_static": 1.0, "mu_dynamic": 0.8}}
  pass_if: standard
- name: stiffness_30000_sap
  what: "surface 30000 N/m, with Drake's SAP contact approximation instead of the default similar"
  overrides: {"surface": {"stiffness": 30000}, "plant_config": {"discrete_contact_approximation": "sap"}}
  pass_if: standard
- name: friction_high_sap
  what: "pad-table friction μ 1.0/0.8, with SAP instead of similar"
  overrides: {"surface": {"mu_static": 1.0, "mu_dynamic": 0.8}, "plant_config": {"discrete_contact_approximation": "sap"}}
  pass_if: standard
- name: edge
  what: "the pad slides off the table's edge (finite box table, 0.5 m slide)"
  overrides: {"directives": [{"add_directives": {"file": "package://tjhic_drake/surface_cleaning_box_table.dmd.yaml"}}], "task": {"force_ramp_time": 1.0, "waypoints": [{"time": 0.0}, {"time": 3.0}, {"time": 8.0, "offset": [0.0, 0.5, 0.0]}]}}
  pass_if: edge
- name: edge_no_limit
  what: "the same, with the paper's unbounded force axis (force_travel_limit 0)"
  overrides: {"directives": [{"add_directives": {"file": "package://tjhic_drake/surface_cleaning_box_table.dmd.yaml"}}], "task": {"force_ramp_time": 1.0, "waypoints": [{"time": 0.0}, {"time": 3.0}, {"time": 8.0, "offset": [0.0, 0.5, 0.0]}]}, "controller": {"hicm": {"force_travel_limit": 0.0}}}
  pass_if: edge
- name: rate_500Hz
  what: "control at 500 Hz (the gains derived for it)"
  overrides: {"controller": {"control_period": 0.002}}
  pass_if: standard
- name: rate_500Hz_delay
  what: "control at 500 Hz with a transport delay of one period (2 ms)"
  overrides: {"controller": {"control_period": 0.002}, "station": {"actuation_delay": 0.002}}
  pass_if: standard
- name: rate_250Hz
  what: "control at 250 Hz (the gains derived for it)"
  overrides: {"controller": {"control_period": 0.004}}
  pass_if: standard
- name: rate_125Hz
  what: "control at 125 Hz (the gains derived for it)"
  overrides: {"controller": {"control_period": 0.008}}
  pass_if: standard
- name: rate_125Hz_delay
  what: "control at 125 Hz with a transport delay of one period (8 ms)"
  overrides: {"controller": {"control_period": 0.008}, "station": {"actuation_delay": 0.008}}
  pass_if: standard
- name: noise_filtered+remedy
  what: "sensor noise 0.2 N std, 10 ms low-pass filter, with a faster filter, 2 ms"
  overrides: {"station": {"force_sensor": {"noise_std": [0.2, 0.2, 0.2, 0.002, 0.002, 0.002], "filter_time_constant": 0.002}}}
  pass_if: standard
- name: bias_filtered+remedy
  what: "sensor bias (0.2, -0.1, 0.5) N, 10 ms low-pass filter, with a faster filter, 2 ms"
  overrides: {"station": {"force_sensor": {"bias": [0.2, -0.1, 0.5, 0.0, 0.0, 0.0], "filter_time_constant": 0.002}}}
  pass_if: standard
