name: clutter-s11-001
description: 'generated clutter scene (vulturenav generate clutter --seed 11: scene
  1, draw 0)'
tags:
- clutter
world:
  bounds: [0.0, 0.0, 10.0, 6.0]
  dt: 0.1
  max_steps: 1291
robot:
  start: [1.0, 3.1355]
  heading: null
  radius: 0.2
  speed: 0.5
  max_turn_rate: null
sensor:
  range: 5.0
  fov_deg: 360.0
  beams: 720
  noise_std: 0.0
target:
  position: [9.0, 2.6121]
  tolerance: 0.25
  motion:
    type: static
obstacles:
- type: circle
  center: [7.7696, 4.19]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.4232, 4.5864]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.407, 3.0918]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.7584, 5.1806]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.2335, 3.91]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.2166, 4.8065]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.7746, 5.4766]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.4348, 4.0418]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.4921, 2.1718]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [9.4192, 4.0204]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.3096, 1.4073]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.7741, 1.8756]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.9034, 0.8948]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.9771, 2.4719]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.9898, 1.4914]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.7717, 0.7544]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.6746, 0.5806]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.7604, 3.5915]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.8298, 0.6957]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.4214, 4.1044]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.6523, 4.7512]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.8648, 3.6076]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.8443, 1.5087]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.84, 3.1868]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.1396, 5.3995]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.1778, 2.1149]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.5048, 2.624]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.936, 0.9958]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.5397, 1.5015]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.0534, 2.1057]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.3458, 2.3942]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.779, 2.9328]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.9959, 1.1841]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.426, 3.8911]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.3097, 3.7145]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.9341, 3.0035]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.989, 4.7562]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.9914, 5.1983]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.6704, 4.5016]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.3276, 1.6346]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.0151, 4.6435]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.2182, 0.644]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.9135, 1.1817]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.4378, 5.3591]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.0118, 4.0446]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.6216, 5.0627]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.7251, 1.8135]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.1664, 1.4882]
  radius: 0.075
  motion:
    type: static
