# The xArm7 of docs/own_arm.md (steps 2 and 3: its scenario and the start posture
# scripts/find_start_posture.py found for it), for rates_variants.study.yaml.
xarm7:
  simulation_duration: 15.0
  desired_force: -20.0
  arm:
    model: package://example-robot-data/robots/xarm_description/urdf/xarm7.urdf
    base_link: link_base
    mount_link: link_eef
  station:
    robot_model: xarm7
  directives:
  - add_model:
      name: table
      file: package://tjhic_drake/table/table_plane.sdf
  - add_weld:
      parent: world
      child: table::table_top
      X_PC:
        translation: [0.4, 0.0, 0.0]
  initial_position: [-0.000003435187, 0.025672086374, -0.000004418271, 0.653913643099,
                     -0.000010315040, 0.628248556049, 0.0]
  task:
    force_ramp_time: 1.0
  controller:
    hicm:
      force_travel_limit: 0.2
    additional_tasks:
    - !PostureTask {joint: 3, target: 0.0}
