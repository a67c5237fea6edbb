# In-hand rotation by finger gaiting: the paper's four fingers grasp the box at 0.5 s,
# lift it to 8 cm, then turn it by 90 degrees about the vertical in steps. After each
# step every finger in turn lets go, moves round to where its own direction meets the
# box now, and grasps again while the other three hold. The planner
# (control.grasp.gait) writes the turn and regrasp events into the resolved
# scenario.yaml.
name: gaiting
duration: 13.0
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
  controller: grasp
  joint_kp: 0.5               # N m/rad: position control out of contact
  joint_kd: 0.005             # N m s/rad
  grasp:
    target_position: [0, 0, 0.08]   # m
    target_yaw_deg: 90              # reached by the gait's turns, not during the lift
    lift_duration: 1.5              # s, minimum jerk
    kp: 900                         # 1/s^2: object position loop, 30 rad/s
    kv: 60                          # 1/s: critically damped
    ki: 8000                        # 1/s^3: integral, for a wrong model mass
    kr: 900                         # 1/s^2: orientation loop
    kw: 60                          # 1/s
    friction_margin: 0.8            # the solver plans with 0.8 mu
    alpha: 0.95                     # the paper's
    dead_band: 0.7
    warm_start: true
    solver: sigma_exact
    sigma_min_normal_force: 0.1     # N: no contact left light while another finger moves
    gait:
      plan: true                    # the turn and regrasp events below the lift
      max_step_deg: 22.5            # the largest turn on one grasp (the screwing task's)
      turn_duration: 1.0            # s per turn
      move_duration: 0.45           # s: a regrasping finger's way round the box
      settle: 0.15                  # s after each turn and each regrasp
timeline:
  - {time: 0.5, event: grasp}
  - {time: 0.8, event: lift}
render:
  fps: 30                       # frames per simulated second
  snapshots: [2.2, 5.0, 8.0, 12.9]    # lifted, turned by 45 degrees and regrasping, 90 degrees
  cameras:                      # the first also gives snapshots.png and run.mp4
    - {name: main, position: [0.2, -0.24, 0.17], target: [0, 0, 0.075], fov_deg: 32, width: 640, height: 480}
    - {name: top, position: [0.001, 0, 0.3], target: [0, 0, 0.06], fov_deg: 30, width: 320, height: 240}
