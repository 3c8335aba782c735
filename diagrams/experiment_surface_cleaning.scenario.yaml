# The paper's second experiment (§III.2, Figs. 8-10): segment 1 approaches the table and
# reaches F_d = -20 N with the pose fixed; segment 2 slides the pad along y, a
# position-controlled direction, while holding the force; posture task q2 = 0; 150 s.
experiment_surface_cleaning:
  simulation_duration: 150.0
  desired_force: -20.0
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
    # Segment 1 (0-20 s): hold the start pose while the force loop approaches and
    # presses. Segment 2 (20-140 s): slide +0.15 m, to -0.15 m, and back along y
    # (minimum-jerk segments, peak 9.4 mm/s), then hold.
    waypoints:
    - time: 0.0
    - time: 20.0
    - {time: 50.0, offset: [0.0, 0.15, 0.0]}
    - {time: 110.0, offset: [0.0, -0.15, 0.0]}
    - {time: 140.0, offset: [0.0, 0.0, 0.0]}
    force_ramp_time: 1.0
    selection:
    - start_time: 0.0
      S: [1, 1, 0, 1, 1, 1]
  controller:
    control_period: 0.001
    hicm:
      force_travel_limit: 0.1  # m: X_d is 0.05 m above the table (HicmConfig.force_travel_limit).
    gains: explicit             # the experiment's own gains (§III.2), not derived
    atjcm:
      potential: paper
      K_p: [650, 650, 650, 450, 450, 450, 50]
      sigma: [8, 8, 8, 15, 22, 22, 22]
      K_v: [35, 35, 35, 25, 20, 15, 5]
      joint_damping_compensation: [0.0]  # eq. (12): the model's joint damping stays
    additional_tasks:
    - !PostureTask {joint: 2, target: 0.0}
  figures:
  - {kind: force, name: fig8_force, ylim: [-25, 0], title: "Fig. 8 Force tracking for the surface-cleaning task"}
  - {kind: position_error, name: fig9_position_error, ylim: [-0.02, 0.02], title: "Fig. 9 Position errors during the surface-cleaning task"}
  - {kind: posture, name: fig10_q2, ylim: [-1.0e-3, 1.0e-3], title: "Fig. 10 Joint profile (q2) with posture control"}

# The same experiment on a Franka Emika Panda and a Universal Robots UR5
# (example-robot-data, the "arms" extra; docs/own_arm.md): the same path and force
# profile, the pad starting 0.05 m above the point (0.5, 0, 0) of a table under the arm
# (scripts/find_start_posture.py --point 0.5,0,0.05), gains by the gain rule at that
# posture (scripts/derive_gains.py, the command in its docstring).
panda:
  simulation_duration: 150.0
  desired_force: -20.0
  arm:
    model: panda                # mounted at panda_hand_tcp, fingers locked
  station:
    robot_model: panda
  directives: &table_under_the_arm
  - add_model:
      name: table
      file: package://tjhic_drake/table/table_plane.sdf
  - add_weld:
      parent: world
      child: table::table_top
      X_PC:
        translation: [0.5, 0.0, 0.0]
  initial_position: [0.0, 0.197927580979, 0.0, -2.400922254245, 0.0, 2.598842801722,
                     0.785]
  surface:
    stiffness: 10000.0
  task: &slide_along_y
    waypoints:
    - time: 0.0
    - time: 20.0
    - {time: 50.0, offset: [0.0, 0.15, 0.0]}
    - {time: 110.0, offset: [0.0, -0.15, 0.0]}
    - {time: 140.0, offset: [0.0, 0.0, 0.0]}
    force_ramp_time: 1.0
    selection:
    - start_time: 0.0
      S: [1, 1, 0, 1, 1, 1]
  controller:
    control_period: 0.001
    hicm: &table_1_near
      force_travel_limit: 0.1  # m: X_d is 0.05 m above the table
    # The ATJCM's gains: the gain rule's (controller.gains: derived, docs/rates.md).
    # Joint 3 held where it starts: the elbow's swivel (diagrams/
    # simulation_surface_cleaning.scenario.yaml [panda] says why).
    additional_tasks:
    - !PostureTask {joint: 3, target: 0.0}
  visualization: &light_recording
    publish_period: 0.0625      # 16 frames/s: the Panda's meshes are heavy (28.5 MB at 32)
  figures: &arm_figures
  - {kind: force, name: force, ylim: [-25, 0], title: "Force tracking while sliding"}
  - {kind: position_error, name: position_error, ylim: [-0.02, 0.02], title: "Position errors while sliding"}

ur5:
  simulation_duration: 150.0
  desired_force: -20.0
  arm:
    model: ur5                  # mounted at tool0, the ISO flange
  station:
    robot_model: ur5
  directives: *table_under_the_arm
  initial_position: [-0.220072107092, -1.278334340768, 2.087261453879, -2.379713968424,
                     -1.570796352546, 0.0]
  surface:
    stiffness: 10000.0
  task: *slide_along_y
  visualization: *light_recording
  controller:
    control_period: 0.001
    hicm: *table_1_near
    # The ATJCM's gains: the gain rule's (controller.gains: derived, docs/rates.md).
    additional_tasks: []
  figures: *arm_figures
