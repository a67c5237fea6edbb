# The box settles on its support while the four fingers hold their pose clear of it.
# Proves the world before any grasp: the support force equals the box's weight, no drift.
name: box_on_table
duration: 1.0
physics:
  time_step: 0.001
  gravity: 9.81
  contact_stiffness: 2000     # N/m
  contact_damping: 20         # N s/m
  stepper: step
support: {size: [0.2, 0.2, 0.017], position: [0, 0, 0.0085], friction: 1.0}
object:                       # the paper's box: 3 x 3 x 6 cm, 0.1 kg, centre at 4.7 cm
  size: [0.03, 0.03, 0.06]
  mass: 0.1
  position: [0, 0, 0.047]
  friction: 1.0
hand:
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
    knuckle: auto             # joints 1 and 2 as one universal joint where they cross (README)
  fingers:                    # one per vertical face, bases around and above the box
    - {name: f1, base: [0.09, 0, 0.1], yaw_deg: 180, initial_tip: [0.05, 0, 0.06]}
    - {name: f2, base: [0, 0.09, 0.1], yaw_deg: 270, initial_tip: [0, 0.05, 0.06]}
    - {name: f3, base: [-0.09, 0, 0.1], yaw_deg: 0, initial_tip: [-0.05, 0, 0.06]}
    - {name: f4, base: [0, -0.09, 0.1], yaw_deg: 90, initial_tip: [0, -0.05, 0.06]}
control:
  period: 0.01
  controller: hold
  joint_kp: 0.5               # N m/rad
  joint_kd: 0.005             # N m s/rad
