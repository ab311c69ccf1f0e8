# Station keeping from a moving carrier: the UAV holds one point fixed in `odom` while the UGV
# drives a loop around room A, so the tether's length, elevation and azimuth all change under it
# and the UAV's pose is the odometry composed with the reel-frame estimate. The position loop is
# closed on that estimate (/uav/pose, by the navigation node), not on ground truth, and the reel
# holds a constant 0.5 N so the tether stays airborne and the catenary fix well conditioned.
# About 70 s.
name: station_keeping
description: UAV holds a point in odom while the carrier drives a loop around it.
world: cluttered
duration: 70.0
seed: 3
localizer:
  method: catenary
ugv:
  max_speed: 0.15
  max_turn_rate: 0.6
  route:
    - {x: -2.0, y: 0.2}
    - {x: -2.0, y: 0.6}
    - {x: -3.0, y: 0.6}
    - {x: -3.0, y: 0.0}
uav:
  targets:
    # odom starts at the carrier's start pose (-2.5, 0, yaw 0): this is map (-1.5, -1.2, 1.4)
    - {t: 0.0, position: [1.0, -1.2, 1.4], frame: odom}
  closed_loop: true
  max_speed: 0.2
tether:
  mode: tension
  tension: 0.5
  winch_gain: 0.6
