# The default mission (`make demo`): the cluttered world. The tethered UAV starts riding 0.8 m ahead
# of the carrier in room A; at t = 2 s it is given an inspection point in room B, beyond the 1.2 m
# doorway. The planner node plans it (tether-aware OMPL, UGV and UAV together): with at most 2.5 m
# of tether the inspection point cannot be reached from room A, so the plan drives the UGV through
# the doorway. The navigation node follows the plan (UGV: pure pursuit on /ugv/path; UAV: along
# /uav/path, its position loop closed on /uav/pose, the localizer's estimate) and the UAV holds
# the point; the reel pays out on the way there and in on the way back (at t = 45 s
# the UAV comes straight back above the carrier: a plain target, flown at 0.2 m/s -- a second
# planned goal would start at the very edge of the 2.5 m reach the plan parked the UGV at, and the
# planner refuses a start whose tether is a few centimetres over it).
#
# The reel is in length mode, driven as the paper's navigation drives its reel: the navigation node
# pays out the arc of the general catenary through the reel and the UAV's current target at
# tether.design_tension (0.5 N of horizontal tension), and the reel's load cell trims it
# (tether.tension_trim): it reels in while the tether is lighter than that catenary, since a
# centimetre between the target and where the UAV hovers leaves a near-taut tether slack (0.03-0.05 N
# without the trim, and catenary errors up to 1.3 m). The trim only takes up slack: it never pays out
# beyond the arc, so where the UAV hovers a few millimetres beyond the arc the tether stays taut
# (measured 0.8-6 N at the reel; README, "The default mission").
# About 70 s of simulated time. Schema: see marsupial/mission.py.
name: demo
description: UGV through the doorway, tethered UAV planned to an inspection point beyond it and back.
world: cluttered
duration: 70.0
seed: 0
localizer:
  method: catenary
ugv:
  max_speed: 0.2
  max_turn_rate: 0.6
uav:
  targets:
    # riding ahead of the reel in room A (moves with the carrier)
    - {t: 0.0, position: [0.8, 0.0, 1.0], frame: reel}
    # back close above the carrier: the reel pays in
    - {t: 45.0, position: [0.6, 0.0, 0.8], frame: reel}
  goals:
    # inspection point in room B, beyond the door: planned, flown, held
    - {t: 2.0, position: [2.6, -0.3, 1.5], frame: map}
  max_speed: 0.2
planner:
  planner: RRTConnect
  time_budget: 1.0
  max_tether_length: 2.5
navigation:
  ki: 0.4
  cruise_speed: 0.2
tether:
  mode: length
  design_tension: 0.5
