# Finger 1 pushes the resting box through tau = J^T F plus gravity compensation: the
# measured contact force must match the command, and the push, whose tangential part is
# inside the friction cone, must not slide the box. The other fingers hold clear.
name: finger_press
duration: 1.5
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
  file: ../config/hands/paper_hand.yaml   # the paper's finger design
  fingers:                    # one per vertical face, bases around and above the box
    - {name: f1, base: [0.09, 0, 0.1], yaw_deg: 180, initial_tip: [0.024, 0, 0.035]}  # 1 mm off the face
    - {name: f2, base: [0, 0.09, 0.1], yaw_deg: 270, initial_tip: [0, 0.05, 0.06]}
    - {name: f3, base: [-0.09, 0, 0.1], yaw_deg: 0, initial_tip: [-0.05, 0, 0.06]}
    - {name: f4, base: [0, -0.09, 0.1], yaw_deg: 90, initial_tip: [0, -0.05, 0.06]}
control:
  period: 0.01
  controller: press
  joint_kp: 0.5               # N m/rad
  joint_kd: 0.005             # N m s/rad
  press_force: [-0.3, 0.1, 0] # N on the box: 0.3 into the +x face, 0.1 along it (mu = 1)
  force_ramp: 0.1             # s
timeline:
  - {time: 0.2, event: press, finger: 1}
