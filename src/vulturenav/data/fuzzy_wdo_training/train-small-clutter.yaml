name: train-small-clutter
description: "Fuzzy-WDO training scene: small robot, dt 0.1, dense thin cylinders (r 0.075 m) (not a built-in)."
world: {bounds: [0, 0, 8, 5], dt: 0.1, max_steps: 250}
robot: {start: [0.5, 2.5], heading: 0.0, radius: 0.2, speed: 0.5}
sensor: {range: 5.0, fov_deg: 360, beams: 360}
target: {position: [7.5, 2.5], tolerance: 0.2}
obstacles:
  - {type: circle, center: [3.21, 0.76], radius: 0.075}
  - {type: circle, center: [4.89, 0.65], radius: 0.075}
  - {type: circle, center: [3.43, 2.34], radius: 0.075}
  - {type: circle, center: [2.93, 3.78], radius: 0.075}
  - {type: circle, center: [5.01, 3.67], radius: 0.075}
  - {type: circle, center: [5.67, 2.44], radius: 0.075}
  - {type: circle, center: [1.62, 0.52], radius: 0.075}
  - {type: circle, center: [6.11, 3.13], radius: 0.075}
  - {type: circle, center: [5.91, 1.52], radius: 0.075}
  - {type: circle, center: [5.26, 1.73], radius: 0.075}
  - {type: circle, center: [5.91, 3.89], radius: 0.075}
  - {type: circle, center: [3.51, 4.61], radius: 0.075}
  - {type: circle, center: [2.20, 1.41], radius: 0.075}
  - {type: circle, center: [1.51, 1.88], radius: 0.075}
  - {type: circle, center: [4.52, 2.24], radius: 0.075}
  - {type: circle, center: [5.59, 4.47], radius: 0.075}
  - {type: circle, center: [2.29, 0.67], radius: 0.075}
  - {type: circle, center: [4.11, 0.34], radius: 0.075}
  - {type: circle, center: [2.01, 4.12], radius: 0.075}
  - {type: circle, center: [4.79, 4.47], radius: 0.075}
  - {type: circle, center: [5.80, 0.61], radius: 0.075}
  - {type: circle, center: [6.45, 0.37], radius: 0.075}
  - {type: circle, center: [4.13, 1.19], radius: 0.075}
  - {type: circle, center: [2.97, 1.67], radius: 0.075}
  - {type: circle, center: [2.35, 3.59], radius: 0.075}
  - {type: circle, center: [4.40, 3.12], radius: 0.075}
