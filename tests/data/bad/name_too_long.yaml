# expect: name: too long: at most 200 characters (got 201); see Limits in docs/scenarios.md
name: nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
