# A long patrol in the cluttered world: the UGV drives a straight route through both rooms
# (no turns) with the tethered UAV riding ahead of it; at three stops the UAV inspects a
# crate or the shelf. Each inspection point is PLANNED by the planner node (tether-aware OMPL,
# `kind: uav`: the UGV parked at its stop, the tether from its reel kept clear of the walls and
# the doorway) and flown on the localizer's estimate; then the UAV comes back above the carrier
# (a target), the constant-tension reel pays in, and the UGV drives on once the UAV is back (it
# parks while a goal is active). About 125 s of simulated time.
#
# Why the planner does not drive the UGV here (`kind: marsupial`, as in the demo): its plans have
# the UGV follow curves through the doorway, and on curves the simulated skid-steer Husky's wheel
# odometry loses 20-30 % of the yaw (measured); with 2-3 m of tether that put the UAV metres off
# in `map`. Straight legs and turns in place keep the odometry within a few degrees.
name: patrol
description: UGV route through both rooms; at each stop the UAV is planned to an inspection point and back.
world: cluttered
duration: 125.0
seed: 2
localizer:
  method: catenary
ugv:
  max_speed: 0.15
  max_turn_rate: 0.6
  route:
    - {x: -1.5, y: 0.0}     # stop 1, room A
    - {x: 0.8, y: 0.0}      # stop 2, through the doorway into room B
    - {x: 1.3, y: 0.0}      # stop 3, room B
uav:
  targets:
    - {t: 0.0, position: [0.6, 0.0, 1.0], frame: reel}
    # back above the carrier after each inspection: the reel pays in, the UGV drives on
    - {t: 26.0, position: [0.6, 0.0, 1.0], frame: reel}
    - {t: 75.0, position: [0.6, 0.0, 1.0], frame: reel}
    - {t: 110.0, position: [0.6, 0.0, 1.0], frame: reel}
  goals:
    # crate A (room A), from above
    - {t: 9.0, position: [-2.0, 1.5, 1.2], frame: map}
    # crate B (room B)
    - {t: 55.0, position: [1.8, -1.3, 1.3], frame: map}
    # the shelf by the north-east corner
    - {t: 92.0, position: [2.6, 0.9, 1.5], frame: map}
  max_speed: 0.2
planner:
  planner: RRTConnect
  kind: uav
  time_budget: 1.0
  max_tether_length: 5.0
  retries: 2
navigation:
  ki: 0.4
  cruise_speed: 0.2
tether:
  mode: tension
  tension: 0.5
  winch_gain: 0.6
