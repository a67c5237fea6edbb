# The paper's hand: four identical three-joint fingers, one per vertical face of the box,
# bases around and above it. A scene names it with `hand: {file: ../config/hands/paper_hand.yaml}`
# and may give any key of it itself (its own keys win, `fingers` as a whole list).
finger:                     # finger frame: x toward the object, z up, origin at joint 1
  joints:
    - {anchor: [0, 0, 0], axis: [0, 0, 1], limits_deg: [-60, 60], torque_limit: 0.5}
    - {anchor: [0, 0, 0], axis: [0, 1, 0], limits_deg: [-90, 120], torque_limit: 0.5}
    - {anchor: [0.05, 0, 0], axis: [0, 1, 0], limits_deg: [-10, 170], torque_limit: 0.5}
  links:                    # moved by joints 1, 2, 3
    - {from: [0, 0, 0], to: [0, 0, 0], radius: 0.008, mass: 0.01}
    - {from: [0, 0, 0], to: [0.05, 0, 0], radius: 0.006, mass: 0.02}
    - {from: [0.05, 0, 0], to: [0.092, 0, 0], radius: 0.006, mass: 0.015}
  tip: {position: [0.1, 0, 0], radius: 0.008, mass: 0.005}
  # initial_tip is solved from here, elbow up and out: (0, -0.3, 1.8) rad
  ik_start_deg: [0, -17.188733853924695, 103.13240312354819]
  knuckle: auto             # joints 1 and 2 as one universal joint where they cross
fingers:                    # one per vertical face, bases around and above the box
  - {name: f1, base: [0.09, 0, 0.1], yaw_deg: 180, initial_tip: [0.05, 0, 0.06]}
  - {name: f2, base: [0, 0.09, 0.1], yaw_deg: 270, initial_tip: [0, 0.05, 0.06]}
  - {name: f3, base: [-0.09, 0, 0.1], yaw_deg: 0, initial_tip: [-0.05, 0, 0.06]}
  - {name: f4, base: [0, -0.09, 0.1], yaw_deg: 90, initial_tip: [0, -0.05, 0.06]}
