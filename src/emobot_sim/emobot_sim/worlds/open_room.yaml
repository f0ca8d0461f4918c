# An empty 4 m x 3 m room with one free-standing square pillar, for orbit and
# positioning tests; one food light in the south wall and a home spot.
name: open_room
description: 4 x 3 m room with a single 0.4 m square pillar in the middle
size: [4.0, 3.0]
wall_thickness: 0.02
floor_friction: 0.8
wall_friction: 0.3
ambient_lux: 20.0
walls:
  - id: outer
    closed: true
    points: [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]
  - id: pillar
    closed: true
    movable: true
    points: [[1.8, 1.3], [2.2, 1.3], [2.2, 1.7], [1.8, 1.7]]
lights:
  - {id: food_south, x: 3.0, y: 0.0, facing: 90, intensity: 10.0}
home: {x: 0.8, y: 2.3, rx: 0.35, ry: 0.25, angle: 0, lux: 400.0, falloff: 0.15}
start: {x: 1.0, y: 1.5, yaw: 0}
