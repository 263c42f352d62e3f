# expect: world.dt: must be >= 1e-09 (got -0.5)
name: bad
world: {bounds: [-5, -5, 50, 50], dt: -0.5}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
