# An office floor as an occupancy grid (ROS map_server YAML + PGM in maps/, drawn by
# scripts/make_office_floor.py): nine rooms off a corridor, 1 m doors, desks, shelves, a round table.
# The robot starts in the south-west room and must reach the north-east room through two doors.
name: office-floor
description: "Office floor (occupancy grid, 600x400 cells at 5 cm): south-west room -> north-east room through the corridor"
world: {bounds: [0, 0, 30, 20], dt: 0.5, max_steps: 600}
robot: {start: [3.0, 3.0], heading: null, radius: 0.25, speed: 1.0, max_turn_rate: null}
sensor: {range: 4.0, fov_deg: 360, beams: 180, noise_std: 0.0}
target: {position: [27.0, 16.0], tolerance: 0.4}
obstacles:
  - {type: occupancy_grid, file: maps/office-floor.yaml}
