# Example 2 of the IROS 2005 paper: four soft fingers (elliptic cone) on a plate.
# The paper does not state its alpha; it reports convergence for any friction.
model: soft
mass: 1.0                      # kg
wrench: [5, 0, 9.81, 2, 0, 0]  # N, N m
friction: 0.5
torsional_friction: 0.5
contacts:
  - {position: [-1, 2, 0], normal: [1, 0, 0]}
  - {position: [-1, -2, 0], normal: [1, 0, 0]}
  - {position: [1, 1, 0], normal: [-1, 0, 0]}
  - {position: [1, -1, 0], normal: [-1, 0, 0]}
solver: {alpha: 0.9, dead_band: 0.7, max_iterations: 10000}
