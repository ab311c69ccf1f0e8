# An open hall with room for the full 5 m tether: the speed benchmark's world.
name: hall
description: Open 12 x 12 x 4 m hall, no obstacles; room for a 5 m tether in any direction.
bounds:
  min: [-6.0, -6.0, 0.0]
  max: [6.0, 6.0, 4.0]
ground: true
ugv_start: {x: 0.0, y: 0.0, yaw: 0.0}
obstacles: []
