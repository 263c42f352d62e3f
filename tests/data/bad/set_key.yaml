# expect: line 3, column 3: not valid YAML: a set (!!set) is not accepted here: its order is not kept; write a list [a, b]
name: bad
? !!set {a, b}
: c
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
