# Example 1 of the IROS 2005 paper: four point contacts with friction on a cube.
# The paper prints the moment as about z, but its published forces give a moment about y
# (see shared/reference/grasp-force-method.md): Q = (0, 0, 9.81, 0, 2, 0).
# Published: 32 iterations, sqrt(F^T F) = 19.57.
model: point
mass: 1.0                      # kg
wrench: [0, 0, 9.81, 0, 2, 0]  # N, N m
friction: 0.6
contacts:
  - {position: [-0.5, -0.5, -1], normal: [0, 0, 1]}
  - {position: [0, -1, -0.5], normal: [0, 1, 0]}
  - {position: [1, -0.5, 0], normal: [-1, 0, 0]}
  - {position: [-1, 0.5, 0.5], normal: [1, 0, 0]}
solver: {alpha: 0.9, dead_band: 0.7, max_iterations: 10000}
