# expect: line 3, column 3: not valid YAML: a key must be a plain value, not a list
name: bad
? [a, b]
: c
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
