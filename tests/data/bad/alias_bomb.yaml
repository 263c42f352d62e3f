# expect: line 7, column 18: not valid YAML: more than 250,000 values (counting aliases expanded)
a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
a1: &a1 [*a0,*a0,*a0,*a0,*a0,*a0,*a0,*a0,*a0]
a2: &a2 [*a1,*a1,*a1,*a1,*a1,*a1,*a1,*a1,*a1]
a3: &a3 [*a2,*a2,*a2,*a2,*a2,*a2,*a2,*a2,*a2]
a4: &a4 [*a3,*a3,*a3,*a3,*a3,*a3,*a3,*a3,*a3]
a5: &a5 [*a4,*a4,*a4,*a4,*a4,*a4,*a4,*a4,*a4]
a6: &a6 [*a5,*a5,*a5,*a5,*a5,*a5,*a5,*a5,*a5]
a7: &a7 [*a6,*a6,*a6,*a6,*a6,*a6,*a6,*a6,*a6]
a8: &a8 [*a7,*a7,*a7,*a7,*a7,*a7,*a7,*a7,*a7]
name: *a8
world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}
robot: {start: [0, 0], radius: 0.5, speed: 1.0}
target: {position: [45, 45], tolerance: 0.5}
