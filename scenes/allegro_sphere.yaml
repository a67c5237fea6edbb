# A hand of four four-joint fingers of Allegro-like proportions, from a URDF
# (config/hands/allegro_like.urdf), lifts a ball of 5 cm to 8 cm while turning it by 30
# degrees about the vertical; finger 1 lets go at 1.5 s and the other three carry on.
# The fingertips hold it on its equator, where friction alone carries its weight.
name: allegro_sphere
duration: 3.0
physics:
  time_step: 0.001
  gravity: 9.81
  contact_stiffness: 2000     # N/m
  contact_damping: 20         # N s/m
  stepper: step
support: {size: [0.2, 0.2, 0.017], position: [0, 0, 0.0085], friction: 1.0}
object:
  shape: sphere
  radius: 0.025               # m
  mass: 0.1                   # kg: a rubber ball
  position: [0, 0, 0.042]     # resting on the support
  friction: 1.0
hand:                         # config/hands/allegro_like.urdf: four 4-joint fingers
  urdf: ../config/hands/allegro_like.urdf
  position: [0, 0, 0.13]      # the palm, 13 cm above the support's base
  fingers:
    - {name: f1, tip_link: f1_tip, tip: {position: [0.008, 0, 0], radius: 0.009, mass: 0.006}, ik_start_deg: [0, -20, 60, 40], initial_tip: [0.06, 0, 0.075]}
    - {name: f2, tip_link: f2_tip, tip: {position: [0.008, 0, 0], radius: 0.009, mass: 0.006}, ik_start_deg: [0, -20, 60, 40], initial_tip: [0, 0.06, 0.075]}
    - {name: f3, tip_link: f3_tip, tip: {position: [0.008, 0, 0], radius: 0.009, mass: 0.006}, ik_start_deg: [0, -20, 60, 40], initial_tip: [-0.06, 0, 0.075]}
    - {name: f4, tip_link: f4_tip, tip: {position: [0.008, 0, 0], radius: 0.009, mass: 0.006}, ik_start_deg: [0, -20, 60, 40], initial_tip: [0, -0.06, 0.075]}
control:
  period: 0.01
  controller: grasp
  joint_kp: 0.5               # N m/rad: position control out of contact
  joint_kd: 0.005             # N m s/rad
  grasp:
    target_position: [0, 0, 0.08]   # m
    target_yaw_deg: 30                          # deg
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
    solver: sigma_exact             # sigma: the paper's method alone
timeline:
  - {time: 0.5, event: grasp}
  - {time: 0.8, event: lift}
  - {time: 1.5, event: break, finger: 1}
render:
  fps: 30                       # frames per simulated second
  snapshots: [0.4, 1.2, 2.0, 2.9]   # before the grasp, lifting, turned, after the break
  cameras:                      # the first also gives snapshots.png and run.mp4
    - {name: main, position: [0.2, -0.24, 0.17], target: [0, 0, 0.075], fov_deg: 32, width: 640, height: 480}
    - {name: top, position: [0.001, 0, 0.3], target: [0, 0, 0.06], fov_deg: 30, width: 320, height: 240}
