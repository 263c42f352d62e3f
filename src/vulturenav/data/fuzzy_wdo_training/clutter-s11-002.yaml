name: clutter-s11-002
description: 'generated clutter scene (vulturenav generate clutter --seed 11: scene
  2, draw 0)'
tags:
- clutter
world:
  bounds: [0.0, 0.0, 10.0, 6.0]
  dt: 0.1
  max_steps: 1312
robot:
  start: [1.0, 1.7875]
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
  position: [9.0, 3.0991]
  tolerance: 0.25
  motion:
    type: static
obstacles:
- type: circle
  center: [4.363, 0.7964]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.9078, 1.4394]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.1026, 1.4797]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.7085, 1.9484]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.7018, 0.8467]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.9279, 1.7418]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.9569, 2.6136]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.4279, 2.3255]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.1579, 1.1592]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.6224, 3.3414]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.7891, 2.6902]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.2927, 0.8889]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.4849, 1.0144]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.9638, 2.0231]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.5202, 1.5075]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.8, 3.6277]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.0619, 4.5959]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.9827, 5.2698]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.4043, 4.1635]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.2904, 0.7145]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.0844, 3.0409]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.9443, 3.5325]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.1161, 2.1663]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.3368, 5.1274]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.0907, 2.232]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.6749, 1.6975]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.1686, 2.2932]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.5896, 3.0908]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.4358, 3.8974]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [0.8323, 3.1681]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.6181, 4.8396]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.8958, 5.4208]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.2159, 1.3573]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.8352, 4.6733]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.5099, 5.028]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.6882, 4.1848]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [0.9585, 5.4553]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [0.7545, 4.1033]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [9.3964, 1.7484]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [9.2321, 5.2798]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.7736, 0.9983]
  radius: 0.075
  motion:
    type: static
