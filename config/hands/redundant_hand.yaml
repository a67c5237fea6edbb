# The paper's hand with a fourth joint in every finger: its distal link splits in two at
# 7 cm from the knuckle. Each finger then has four joints for a fingertip's three
# coordinates, and the grasp controller's null-space rule holds the extra freedom
# (docs/simulated-hand.md). For a scene, `hand: {file: ../config/hands/redundant_hand.yaml}`,
# or `--set hand.file=...` from the command line.
finger:                     # finger frame: x toward the object, z up, origin at joint 1
  joints:
    - {anchor: [0, 0, 0], axis: [0, 0, 1], limits_deg: [-60, 60], torque_limit: 0.5}
    - {anchor: [0, 0, 0], axis: [0, 1, 0], limits_deg: [-90, 120], torque_limit: 0.5}
    - {anchor: [0.05, 0, 0], axis: [0, 1, 0], limits_deg: [-10, 170], torque_limit: 0.5}
    - {anchor: [0.07, 0, 0], axis: [0, 1, 0], limits_deg: [-30, 90], torque_limit: 0.5}
  links:                    # moved by joints 1 to 4
    - {from: [0, 0, 0], to: [0, 0, 0], radius: 0.008, mass: 0.01}
    - {from: [0, 0, 0], to: [0.05, 0, 0], radius: 0.006, mass: 0.02}
    - {from: [0.05, 0, 0], to: [0.07, 0, 0], radius: 0.006, mass: 0.008}
    - {from: [0.07, 0, 0], to: [0.092, 0, 0], radius: 0.006, mass: 0.008}
  tip: {position: [0.1, 0, 0], radius: 0.008, mass: 0.005}
  ik_start_deg: [0, -17, 80, 20]   # initial_tip is solved from here: elbow up and out
  knuckle: auto
fingers:                    # as the paper's hand: one per vertical face of the box
  - {name: f1, base: [0.09, 0, 0.1], yaw_deg: 180, initial_tip: [0.05, 0, 0.06]}
  - {name: f2, base: [0, 0.09, 0.1], yaw_deg: 270, initial_tip: [0, 0.05, 0.06]}
  - {name: f3, base: [-0.09, 0, 0.1], yaw_deg: 0, initial_tip: [-0.05, 0, 0.06]}
  - {name: f4, base: [0, -0.09, 0.1], yaw_deg: 90, initial_tip: [0, -0.05, 0.06]}
