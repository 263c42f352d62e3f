name: train-cross-fast
description: "Fuzzy-WDO training scene: a disc faster than the robot crosses its line from the left (not a built-in)."
world: {bounds: [0, 0, 22, 20], dt: 0.5, max_steps: 160}
robot: {start: [1, 10], radius: 0.5, speed: 1.0}
sensor: {range: 5.0, fov_deg: 360, beams: 180}
target: {position: [21, 10], tolerance: 0.5}
obstacles:
  - {type: circle, center: [8.5, 19], radius: 0.8, motion: {type: linear, velocity: [0, -1.3], bounce: true}}
  - {type: circle, center: [14, 4], radius: 0.6}
