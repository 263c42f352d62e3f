# expect: world.max_steps: must be <= 1000000 (got 10000000000); see Limits in docs/scenarios.md
name: bad
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 10000000000}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
