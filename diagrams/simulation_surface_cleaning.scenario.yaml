# The paper's simulation (§III.1, Table 1, Figs. 2-4).
simulation_surface_cleaning:
  simulation_duration: 150.0
  desired_force: -20.0          # N along the surface normal; negative presses down
  directives:
  - add_directives:
      file: package://tjhic_drake/surface_cleaning.dmd.yaml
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
  controller:
    control_period: 0.001
    hicm:                        # Table 1
      M_position: [477, 477, 477, 477, 477, 477]
      B_position: [1100, 1100, 1100, 1100, 1100, 1100]
      K_position: [1100, 1100, 1100, 1100, 1100, 1100]
      M_force: [5, 5, 5, 5, 5, 5]
      B_force: [450, 450, 450, 450, 450, 450]
      force_travel_limit: 0.5  # m: X_d is 0.45 m above the table; if contact is lost the reference stops
      # 5 cm below the table top (not in the paper; HicmConfig.force_travel_limit).
    # The paper gives no ATJCM gains for its simulation; these are ours: small-error
    # stiffness K_p σ / 2 = 100 kN/m (position), 27 kN·m/rad (orientation), 20 kN·m/rad
    # (posture); light joint damping, which on this arm couples the descent into x, y;
    # and the task damping of the gain rule (tjhic_drake/controller/gain_rule.py, not in
    # the paper), which damps the arm about its reference on surfaces up to 100 kN/m:
    # scripts/derive_gains.py on this file at the contact posture, ζ = 0.5 on the force
    # axis and 0.15 elsewhere. docs/contact.md has the closed loop's modes.
    atjcm:
      potential: paper
      K_p: [4000, 4000, 4000, 900, 900, 900, 400]
      sigma: [50, 50, 50, 60, 60, 60, 100]
      K_v: [10, 10, 10, 6, 5, 4, 1.5]
      task_damping: [325, 530, 1336, 42, 48, 12, 43]
    additional_tasks:
    - !PostureTask {joint: 2, target: 0.0}
  figures:
  - {kind: force, name: fig2_force, ylim: [-25, 0], title: "Fig. 2 Force trajectories with posture control as the additional task"}
  - {kind: position_error, name: fig3_position_error, ylim: [-2.0e-4, 2.0e-4], title: "Fig. 3 Position errors (X and Y directions) with posture control"}
  - {kind: posture, name: fig4_q2, ylim: [-1.0e-3, 1.0e-3], title: "Fig. 4 Joint angle (q2) profile with posture control"}
