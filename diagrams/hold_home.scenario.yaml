# REDIESTRO held at its cleaning start posture by gravity compensation alone.
hold_home:
  simulation_duration: 5.0
  directives:
  - add_directives:
      file: package://tjhic_drake/surface_cleaning.dmd.yaml
  station: {robot_model: rediestro}   # the arm's model instance in the directives
  # cleaning_start of models/rediestro/rediestro.yaml: pad 0.45 m above the table, q2 = 0.
  initial_position: [-0.481565886353, 0.0, -0.480193966255, -0.305116068742,
                     -1.281435687097, 1.386055213283, -0.746863407347]
  controller:
    kind: gravity_compensation  # Drake's InverseDynamics, gravity mode: no TJ-HIC
    gains: explicit             # no ATJCM gains to derive
    additional_tasks:           # logged as z: the paper's q2
    - !PostureTask {joint: 2, target: 0.0}
  figures:
  - {kind: position_error, name: drift_position, title: "End-effector drift from the start pose (X, Y)"}
  - {kind: orientation_error, name: drift_orientation, title: "End-effector orientation drift from the start pose"}
  - {kind: posture, name: q2, title: "Joint angle q2"}
