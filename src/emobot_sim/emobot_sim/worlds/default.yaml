# The arena of the paper's Fig. 9, approximated (paper §6.3, paper-readings §5).
# 4 m x 3 m; schema in docs/sim.md. Walking the boundary of the free space with the
# free space on the left, the turns are 13 x +90°, 3 x -180° (the tips of the three
# walls that stand into the room), 1 x -90° (the notch at the north-east) and
# 4 x -45° (the bevelled top corners of the bay on the south wall). The bevels are
# not in the paper: its counts alone cannot close a loop (see docs/sim.md).
name: default
description: Fig. 9 arena, 4 x 3 m, three walls into the room (one movable), four food lights, one home spot
size: [4.0, 3.0]
wall_thickness: 0.02
floor_friction: 0.8
wall_friction: 0.3
ambient_lux: 20.0
walls:
  - id: outer
    closed: true
    points: [[0.0, 0.0], [1.6, 0.0], [1.6, 0.4], [1.7, 0.5], [2.3, 0.5], [2.4, 0.4], [2.4, 0.0],
             [4.0, 0.0], [4.0, 2.3], [3.4, 2.3], [3.4, 3.0], [0.0, 3.0]]
  - id: wall_west
    points: [[0.0, 1.5], [1.2, 1.5]]
  - id: wooden_wall
    movable: true
    points: [[2.0, 3.0], [2.0, 1.8]]
  - id: wall_east
    points: [[4.0, 1.2], [2.9, 1.2]]
lights:
  - {id: food_south, x: 0.8, y: 0.0, facing: 90, intensity: 10.0}
  - {id: food_west, x: 0.0, y: 2.4, facing: 0, intensity: 10.0}
  - {id: food_north, x: 2.8, y: 3.0, facing: -90, intensity: 10.0}
  - {id: food_east, x: 4.0, y: 0.6, facing: 180, intensity: 10.0}
home: {x: 0.5, y: 2.5, rx: 0.45, ry: 0.45, angle: 0, lux: 400.0, falloff: 0.15}
start: {x: 0.6, y: 0.75, yaw: 0}
