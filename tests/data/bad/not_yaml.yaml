# expect: line 5, column 7: not valid YAML: did not find expected ',' or '}' (while parsing a flow mapping that starts on line 4)
name: bad
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5
target: {position: [45, 45], tolerance: 0.5}
