name: train-cross-slow
description: "Fuzzy-WDO training scene: a large slow disc crosses from the right, a second one obliquely (not a built-in)."
world: {bounds: [0, 0, 22, 20], dt: 0.5, max_steps: 160}
robot: {start: [1, 10], radius: 0.5, speed: 1.0}
sensor: {range: 5.0, fov_deg: 360, beams: 180}
target: {position: [21, 10], tolerance: 0.5}
obstacles:
  - {type: circle, center: [8, 4.5], radius: 1.2, motion: {type: linear, velocity: [0, 0.6], bounce: true}}
  - {type: circle, center: [19, 16], radius: 0.8, motion: {type: linear, velocity: [-0.5, -0.5], bounce: true}}
