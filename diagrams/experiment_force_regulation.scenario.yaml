# The paper's first experiment (§III.2, Figs. 6-7): approach, then hold F_d = -10 N with
# the position and orientation fixed in the position-controlled directions, 80 s.
experiment_force_regulation:
  simulation_duration: 80.0
  desired_force: -10.0
  directives:
  - add_directives:
      file: package://tjhic_drake/surface_cleaning.dmd.yaml
  station: {robot_model: rediestro}   # the arm's model instance in the directives
  # Pad down 0.05 m above the table (contact point (0.30, 0, 0.07) m), q2 = 0.
  initial_position: [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                     -0.122912115915, 0.136337851652, 0.015794759354]
  surface:
    stiffness: 10000.0
  task:
    waypoints:
    - time: 0.0
    # F_d rises from 0 to -10 N over 10 s ("reach the desired force in 10 s", §III.1):
    # the pad touches down at 15 mm/s instead of 22 mm/s, and the lateral lag that
    # friction then locks in stays under 1 mm with the experiment's gains.
    force_ramp_time: 10.0
    selection:
    - start_time: 0.0
      S: [1, 1, 0, 1, 1, 1]
  controller:
    control_period: 0.001
    hicm:
      force_travel_limit: 0.1  # m: X_d is 0.05 m above the table (HicmConfig.force_travel_limit).
    # The experiment's gains (§III.2): K_p, K_d (here K_v) and σ; Table 1's impedance.
    gains: explicit
    atjcm:
      potential: paper
      K_p: [650, 650, 650, 450, 450, 450, 50]
      sigma: [8, 8, 8, 15, 22, 22, 22]
      K_v: [35, 35, 35, 25, 20, 15, 5]
      joint_damping_compensation: [0.0]  # eq. (12): the model's joint damping stays
    additional_tasks:
    - !PostureTask {joint: 2, target: 0.0}
  figures:
  - {kind: force, name: fig6_force, ylim: [-12, 0], title: "Fig. 6 Force tracking without moving on the surface"}
  - {kind: position_error, name: fig7a_position_error, ylim: [-0.01, 0.01], title: "Fig. 7(a) Position errors without moving on the surface"}
  - {kind: orientation_error, name: fig7b_orientation_error, ylim: [-0.05, 0.05], title: "Fig. 7(b) Orientation errors without moving on the surface"}
