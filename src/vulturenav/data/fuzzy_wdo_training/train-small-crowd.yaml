name: train-small-crowd
description: "Fuzzy-WDO training scene: small robot, dt 0.1, thin cylinders and discs crossing its way (not a built-in)."
world: {bounds: [0, 0, 8, 5], dt: 0.1, max_steps: 250}
robot: {start: [0.5, 2.5], heading: 0.0, radius: 0.2, speed: 0.5}
sensor: {range: 5.0, fov_deg: 360, beams: 360}
target: {position: [7.5, 2.5], tolerance: 0.2}
obstacles:
  - {type: circle, center: [4.03, 1.42], radius: 0.075}
  - {type: circle, center: [3.26, 1.09], radius: 0.075}
  - {type: circle, center: [5.86, 4.07], radius: 0.075}
  - {type: circle, center: [5.13, 0.94], radius: 0.075}
  - {type: circle, center: [6.00, 0.67], radius: 0.075}
  - {type: circle, center: [3.0, 4.6], radius: 0.15, motion: {type: linear, velocity: [0.0, -0.45], bounce: true}}
  - {type: circle, center: [4.8, 0.4], radius: 0.15, motion: {type: linear, velocity: [0.0, 0.5], bounce: true}}
  - {type: circle, center: [6.5, 4.5], radius: 0.15, motion: {type: linear, velocity: [-0.3, -0.3], bounce: true}}
  - {type: circle, center: [2.2, 0.5], radius: 0.15, motion: {type: linear, velocity: [0.2, 0.35], bounce: true}}
