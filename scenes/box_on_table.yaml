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
hand: {file: ../config/hands/paper_hand.yaml}   # the paper's four fingers
control:
  period: 0.01
  controller: hold
  joint_kp: 0.5               # N m/rad
  joint_kd: 0.005             # N m s/rad
