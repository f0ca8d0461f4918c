# The testing environment of the paper's real-valued simulation (paper §6.2, Fig. 7), in its
# spirit: a room with several arbitrarily shaped obstacles and a Home position, for the
# five-sensor robot (robot `five_sensor`). The figure gives no dimensions; the room is
# 5 m x 4 m, the obstacles are a triangle, an L, a pentagon, a slanted bar, a small octagon and
# a wedge standing out of the east wall, each at least 0.7 m from the next (the robot is 0.45 m
# long). Three food lights in the walls are the "special sensory pattern" that lowers Joy
# (docs/ivs.md); the home spot is in the north-west corner (docs/sim.md, "Worlds").
name: obstacles
description: 5 x 4 m room with six arbitrarily shaped obstacles and a home spot (paper Fig. 7)
size: [5.0, 4.0]
wall_thickness: 0.02
floor_friction: 0.8
wall_friction: 0.3
ambient_lux: 20.0
walls:
  - id: outer
    closed: true
    points: [[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]]
  - id: triangle
    closed: true
    points: [[1.2, 0.9], [2.0, 0.8], [1.5, 1.6]]
  - id: ell
    closed: true
    points: [[3.0, 0.7], [3.9, 0.7], [3.9, 0.95], [3.3, 0.95], [3.3, 1.7], [3.0, 1.7]]
  - id: pentagon
    closed: true
    points: [[2.3, 2.3], [2.75, 2.15], [3.05, 2.5], [2.8, 2.95], [2.35, 2.85]]
  - id: bar
    closed: true
    points: [[0.9, 2.2], [1.1, 2.05], [1.65, 2.75], [1.45, 2.9]]
  - id: octagon
    closed: true
    points: [[4.0, 2.6], [4.15, 2.45], [4.35, 2.45], [4.5, 2.6], [4.5, 2.8], [4.35, 2.95], [4.15, 2.95],
             [4.0, 2.8]]
  - id: wedge
    closed: true
    points: [[5.0, 1.5], [4.4, 1.8], [5.0, 2.0]]
lights:
  - {id: food_south, x: 2.5, y: 0.0, facing: 90, intensity: 10.0}
  - {id: food_north, x: 3.5, y: 4.0, facing: -90, intensity: 10.0}
  - {id: food_west, x: 0.0, y: 1.8, facing: 0, intensity: 10.0}
home: {x: 0.6, y: 3.4, rx: 0.35, ry: 0.35, angle: 0, lux: 400.0, falloff: 0.15}
start: {x: 0.7, y: 0.6, yaw: 90}
