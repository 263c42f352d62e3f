name: clutter-s11-000
description: 'generated clutter scene (vulturenav generate clutter --seed 11: scene
  0, draw 0)'
tags:
- clutter
world:
  bounds: [0.0, 0.0, 10.0, 6.0]
  dt: 0.1
  max_steps: 1291
robot:
  start: [1.0, 3.759]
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
  position: [9.0, 3.9797]
  tolerance: 0.25
  motion:
    type: static
obstacles:
- type: circle
  center: [2.3116, 4.6829]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.022, 4.7304]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.5162, 5.1526]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.0219, 4.8142]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.2861, 5.3049]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.85, 4.5695]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.6564, 3.2585]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.2839, 3.8875]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.9283, 3.417]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.3394, 2.9452]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.2572, 2.6681]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.1874, 4.941]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.0775, 2.1889]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.9727, 2.1065]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.5256, 3.8949]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.4234, 4.0476]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.933, 3.4592]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [3.6331, 1.1848]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [2.1846, 1.5742]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.2028, 4.6442]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.2833, 3.6864]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.7251, 4.2554]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.655, 5.1335]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.009, 2.0234]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [0.5833, 1.4367]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.0568, 2.8525]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.0121, 2.8191]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.7858, 2.081]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [4.8915, 2.1059]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [0.7271, 0.7636]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.5742, 2.8906]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.7844, 3.1262]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.2685, 0.6757]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.6439, 2.1854]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.7054, 3.4783]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [6.2513, 0.7832]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [5.7144, 1.2497]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.6549, 1.0394]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [1.4934, 2.383]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.9492, 1.6504]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.76, 0.8152]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [7.9976, 2.3227]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.6735, 2.4677]
  radius: 0.075
  motion:
    type: static
- type: circle
  center: [8.8363, 1.4838]
  radius: 0.075
  motion:
    type: static
