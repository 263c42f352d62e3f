name: crowd-s11-001
description: 'generated crowd scene (vulturenav generate crowd --seed 11: scene 1,
  draw 0)'
tags:
- crowd
world:
  bounds: [-2.0, -5.0, 11.6783, 5.0]
  dt: 0.1
  max_steps: 1549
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
  position: [9.6783, 0.0]
  tolerance: 0.25
  motion:
    type: static
obstacles:
- type: circle
  center: [1.3491, -2.2367]
  radius: 0.3788
  motion:
    type: linear
    velocity: [0.2593, 0.332]
    bounce: true
- type: circle
  center: [6.8635, 1.7022]
  radius: 0.3468
  motion:
    type: waypoints
    points:
    - [4.7464, -2.1971]
    - [7.1321, 2.1971]
    speed: 0.198
    loop: true
- type: circle
  center: [3.3844, -3.4816]
  radius: 0.2687
  motion:
    type: linear
    velocity: [0.0454, -0.6651]
    bounce: true
- type: circle
  center: [3.5671, 1.1679]
  radius: 0.3
  motion:
    type: waypoints
    points:
    - [3.5069, 2.4974]
    - [3.7328, -2.4974]
    speed: 0.6545
    loop: true
- type: circle
  center: [5.3579, -1.5497]
  radius: 0.2863
  motion:
    type: waypoints
    points:
    - [8.2131, 1.9334]
    - [5.0433, -1.9334]
    speed: 0.2308
    loop: true
- type: circle
  center: [3.5504, 1.4347]
  radius: 0.2462
  motion:
    type: linear
    velocity: [0.0862, -0.1585]
    bounce: true
