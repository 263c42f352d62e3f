name: train-oncoming
description: "Fuzzy-WDO training scene: a disc comes towards the robot at an angle past a static block (not a built-in)."
world: {bounds: [0, 0, 22, 20], dt: 0.5, max_steps: 160}
robot: {start: [1, 6], radius: 0.5, speed: 1.0}
sensor: {range: 5.0, fov_deg: 360, beams: 180}
target: {position: [20, 14], tolerance: 0.5}
obstacles:
  - {type: circle, center: [19, 13], radius: 0.7, motion: {type: linear, velocity: [-0.8, -0.3], bounce: true}}
  - {type: polygon, points: [[9, 8], [11, 8], [11, 10], [9, 10]]}
