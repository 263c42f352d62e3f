# expect: obstacles[0].region: no room for a disc of radius 0.5 in [-1.0, -1.0, 1.0, 1.0]: every centre there is within 2.5 of the start or the target (radius + robot.radius + 1 m + target.tolerance)
name: bad
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
obstacles:
  - {type: random_circles, count: 1, radius: [0.5, 0.6], region: [-1, -1, 1, 1]}
