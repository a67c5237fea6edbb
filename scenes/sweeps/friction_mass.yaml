# Over which friction and mass does the paper's screwing task hold? The screwing scenario
# at 10 x 10 points: the fingertips' friction coefficient against the box's mass, every
# criterion of tools/screwing_report.py per point (docs/sweeps.md).
#   handsim sweep scenes/sweeps/friction_mass.yaml --out runs/friction_mass
scenario: ../screwing.yaml
grid:
  object.friction: {from: 0.3, to: 1.2, num: 10}
  object.mass: {from: 0.05, to: 0.5, num: 10}
plot: {value: ok}
