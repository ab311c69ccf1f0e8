# Two rooms joined by a doorway, with debris: the default mission's world.
# Room A: x in [-4, 0], room B: x in [0, 4]; y in [-2.5, 2.5]; ceiling 3 m.
name: cluttered
description: Two rooms joined by a 1.2 m doorway in a dividing wall, with debris on the floor.
bounds:
  min: [-4.0, -2.5, 0.0]
  max: [4.0, 2.5, 3.0]
ground: true
ugv_start: {x: -2.5, y: 0.0, yaw: 0.0}
obstacles:
  - {name: wall_south, kind: wall, center: [0.0, -2.55, 1.5], size: [8.2, 0.1, 3.0]}
  - {name: wall_north, kind: wall, center: [0.0, 2.55, 1.5], size: [8.2, 0.1, 3.0]}
  - {name: wall_west, kind: wall, center: [-4.05, 0.0, 1.5], size: [0.1, 5.0, 3.0]}
  - {name: wall_east, kind: wall, center: [4.05, 0.0, 1.5], size: [0.1, 5.0, 3.0]}
  # dividing wall at x = 0 with a doorway 1.2 m wide (y in [-0.6, 0.6]) and 2.1 m high
  - {name: divider_south, kind: wall, center: [0.0, -1.55, 1.5], size: [0.15, 1.9, 3.0]}
  - {name: divider_north, kind: wall, center: [0.0, 1.55, 1.5], size: [0.15, 1.9, 3.0]}
  - {name: door_lintel, kind: doorframe, center: [0.0, 0.0, 2.55], size: [0.15, 1.2, 0.9]}
  # debris
  - {name: crate_a, kind: debris, center: [-2.0, 1.6, 0.25], size: [0.6, 0.6, 0.5], yaw: 0.3}
  - {name: crate_b, kind: debris, center: [1.8, -1.4, 0.3], size: [0.8, 0.5, 0.6], yaw: -0.5}
  - {name: beam, kind: debris, center: [2.4, 1.0, 0.15], size: [1.5, 0.2, 0.3], yaw: 0.8}
  - {name: shelf, kind: box, center: [3.3, 1.8, 0.9], size: [0.5, 1.2, 1.8]}
  - {name: rubble, kind: debris, center: [-1.0, -1.8, 0.2], size: [0.7, 0.7, 0.4], yaw: 0.6}
