# The paper's simulation (§III.1, Table 1, Figs. 2-4).
simulation_surface_cleaning: &main
  simulation_duration: 150.0
  desired_force: -20.0          # N along the surface normal; negative presses down
  directives:
  - add_directives:
      file: package://tjhic_drake/surface_cleaning.dmd.yaml
  station: {robot_model: rediestro}   # the arm's model instance in the directives
  # cleaning_start (models/rediestro/rediestro.yaml): pad down, 0.45 m above the table,
  # q2 = 0, the posture task's home.
  initial_position: [-0.481565886353, 0.0, -0.480193966255, -0.305116068742,
                     -1.281435687097, 1.386055213283, -0.746863407347]
  surface:
    stiffness: 10000.0          # N/m, Table 1's "surface K"
  task:
    # Hold the start pose: x, y and the orientation are position-controlled and fixed;
    # z is force-controlled, so the HICM's reference approaches at F_d / B_d (eq. 2).
    waypoints:
    - time: 0.0
    # F_d rises from 0 to -20 N over the first second: a step would accelerate the
    # reference at F_d / M_d = 4 m/s² from rest, a jolt the inner loop turns into 0.7 mm
    # of lateral error. Contact then comes at about 10.7 s.
    force_ramp_time: 1.0
    selection:
    - start_time: 0.0
      S: [1, 1, 0, 1, 1, 1]
  controller: &main_controller
    control_period: 0.001
    hicm:                        # Table 1
      M_position: [477, 477, 477, 477, 477, 477]
      B_position: [1100, 1100, 1100, 1100, 1100, 1100]
      K_position: [1100, 1100, 1100, 1100, 1100, 1100]
      M_force: [5, 5, 5, 5, 5, 5]
      B_force: [450, 450, 450, 450, 450, 450]
      force_travel_limit: 0.5  # m: X_d is 0.45 m above the table; if contact is lost the reference stops
      # 5 cm below the table top (not in the paper; HicmConfig.force_travel_limit).
      force_damping_below: 8000.0  # N/m: on a surface the HICM measures softer than this,
      # B_force on the normal is lowered in proportion once in contact (not in the paper;
      # HicmConfig.force_damping_below, docs/rates.md); 0 keeps Table 1's B_force always.
    # The paper gives no ATJCM gains for its simulation. These are derived by the gain
    # rule (controller.gains: derived, the default; tjhic_drake/controller/gain_rule.py,
    # docs/rates.md) for this arm, the control period and the station's transport delay:
    # its targets are a small-error stiffness K_p σ / 2 of 100 kN/m (position),
    # 27 kN·m/rad (orientation) and 20 kN·m/rad (posture), lowered where the sampled
    # loop could not damp them, with Rayleigh task damping. Change control_period alone
    # and they follow; the run's gains.yaml has what was used.
    atjcm:
      # The paper's eq. (12): REDIESTRO's own joint damping (0.5 N·m·s/rad in its
      # model) is not given back (AtjcmConfig.joint_damping_compensation).
      joint_damping_compensation: [0.0]
    additional_tasks:
    - !PostureTask {joint: 2, target: 0.0}
  figures:
  - {kind: force, name: fig2_force, ylim: [-25, 0], title: "Fig. 2 Force trajectories with posture control as the additional task"}
  - {kind: position_error, name: fig3_position_error, ylim: [-2.0e-4, 2.0e-4], title: "Fig. 3 Position errors (X and Y directions) with posture control"}
  - {kind: posture, name: fig4_q2, ylim: [-1.0e-3, 1.0e-3], title: "Fig. 4 Joint angle (q2) profile with posture control"}

# The same task on a Franka Emika Panda (example-robot-data's panda.urdf: the "arms"
# extra, pip install -e ".[arms]"); docs/own_arm.md. The arm stands on the table's
# plane; the pad, mounted at the hand's tool centre point, starts 0.15 m above the point
# (0.5, 0, 0) (scripts/find_start_posture.py --point 0.5,0,0.15); 30 s.
panda:
  simulation_duration: 30.0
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
  initial_position: [0.0, -0.008946830895, 0.0, -2.353458794663, 0.0, 2.344501931300,
                     0.785]
  surface:
    stiffness: 10000.0
  task: &hold_and_press
    waypoints:
    - time: 0.0
    force_ramp_time: 1.0
    selection:
    - start_time: 0.0
      S: [1, 1, 0, 1, 1, 1]
  controller:
    control_period: 0.001
    hicm: &table_1
      M_position: [477, 477, 477, 477, 477, 477]
      B_position: [1100, 1100, 1100, 1100, 1100, 1100]
      K_position: [1100, 1100, 1100, 1100, 1100, 1100]
      M_force: [5, 5, 5, 5, 5, 5]
      B_force: [450, 450, 450, 450, 450, 450]
      force_travel_limit: 0.2   # m: X_d is 0.15 m above the table
    # The ATJCM's gains: the gain rule's (controller.gains: derived, docs/rates.md).
    # The additional task: joint 3, the upper arm's rotation, held where it starts.
    # On the Panda it is the elbow's swivel about the shoulder-wrist line (the arm's
    # self-motion at this posture), so holding it keeps the elbow up, over the base,
    # with the augmented Jacobian well conditioned (σ_min 0.20 at the start).
    additional_tasks:
    - !PostureTask {joint: 3, target: 0.0}
  figures: &arm_figures
  - {kind: force, name: force, ylim: [-25, 0], title: "Force"}
  - {kind: position_error, name: position_error, ylim: [-5.0e-4, 5.0e-4], title: "Position errors (X and Y directions)"}

# The same task on a Universal Robots UR5 (example-robot-data's ur5_robot.urdf): six
# joints, so no additional task (r = 0: the augmented Jacobian is J_e).
ur5:
  simulation_duration: 30.0
  desired_force: -20.0
  arm:
    model: ur5                  # mounted at tool0, the ISO flange
  station:
    robot_model: ur5
  directives: *table_under_the_arm
  initial_position: [-0.220071567032, -1.441351297336, 1.971371436162, -2.100805403330,
                     -1.570797976154, 0.0]
  surface:
    stiffness: 10000.0
  task: *hold_and_press
  controller:
    control_period: 0.001
    hicm: *table_1
    # The ATJCM's gains: the gain rule's (controller.gains: derived, docs/rates.md).
    additional_tasks: []
  figures: *arm_figures

# The main task over LCM, the station and the controller in two processes
# (scripts/serve_station.py, scripts/run_controller.py; docs/hardware.md): 60 s (contact
# at about 10.7 s), the Franka's driver messages, a transport delay of one control
# period (the link's: a command is applied at the driver's tick after the status it
# answers), for which the gains are derived.
hardware:
  <<: *main
  simulation_duration: 60.0
  station: {robot_model: rediestro, actuation_delay: 0.001}

# The same at 500 Hz (a UR e-series' rate, or an iiwa's through FRI), its gains derived
# for 2 ms and a delay of 2 ms.
hardware_500hz:
  <<: *main
  simulation_duration: 60.0
  station: {robot_model: rediestro, actuation_delay: 0.002}
  controller:
    <<: *main_controller
    control_period: 0.002
