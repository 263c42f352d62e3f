name: crowd-s11-000
description: 'generated crowd scene (vulturenav generate crowd --seed 11: scene 0,
  draw 0)'
tags:
- crowd
world:
  bounds: [-2.0, -5.0, 12.4517, 5.0]
  dt: 0.1
  max_steps: 1673
robot:
  start: [0.0, 0.0]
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
  position: [10.4517, 0.0]
  tolerance: 0.25
  motion:
    type: static
obstacles:
- type: circle
  center: [2.5984, 0.5294]
  radius: 0.2414
  motion:
    type: waypoints
    points:
    - [1.368, 1.7869]
    - [4.8648, -1.7869]
    speed: 0.7031
    loop: true
- type: circle
  center: [7.1101, 1.448]
  radius: 0.2837
  motion:
    type: waypoints
    points:
    - [4.2411, -1.8978]
    - [7.4958, 1.8978]
    speed: 0.1529
    loop: true
- type: circle
  center: [4.6821, -1.4923]
  radius: 0.218
  motion:
    type: linear
    velocity: [-0.0552, 0.1489]
    bounce: true
- type: circle
  center: [8.565, -3.0093]
  radius: 0.2335
  motion:
    type: linear
    velocity: [-0.1384, 0.2071]
    bounce: true
- type: circle
  center: [4.7117, -3.5999]
  radius: 0.3186
  motion:
    type: linear
    velocity: [-0.1416, -0.7158]
    bounce: true
- type: circle
  center: [9.411, -2.0657]
  radius: 0.2723
  motion:
    type: linear
    velocity: [-0.148, 0.154]
    bounce: true
- type: circle
  center: [8.3575, -0.5731]
  radius: 0.3142
  motion:
    type: waypoints
    points:
    - [9.3933, -2.044]
    - [6.5143, 2.044]
    speed: 0.6262
    loop: true
- type: circle
  center: [6.0223, -1.1821]
  radius: 0.2222
  motion:
    type: linear
    velocity: [-0.1006, 0.1126]
    bounce: true
