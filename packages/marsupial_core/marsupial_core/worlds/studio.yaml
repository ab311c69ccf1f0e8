# The paper's motion-capture studio: a 2.5 m cube, reel at the origin, nothing inside.
name: studio
description: Open 2.5 x 2.5 x 2.5 m studio like the paper's motion-capture room (Sec. V).
bounds:
  min: [-1.25, -1.25, 0.0]
  max: [1.25, 1.25, 2.5]
ground: true
ugv_start: {x: 0.0, y: 0.0, yaw: 0.0}
obstacles: []
