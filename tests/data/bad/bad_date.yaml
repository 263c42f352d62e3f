# expect: line 3, column 14: not valid YAML: cannot read this value: month must be in 1..12
name: bad
description: 2021-13-45
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
