# A long patrol in the cluttered world: the tethered UAV inspects the crates and the shelf, each
# inspection point PLANNED by the planner node (tether-aware OMPL, UGV and UAV together, at most
# 2.8 m of tether): crate A is in reach from the start, crate B and the shelf are not, so the plans
# drive the carrier into the doorway, then into room B. Between inspections the UAV comes back above
# the carrier (plain targets, flown at 0.2 m/s on the localizer's estimate) and the constant-
# tension reel pays in; each plan therefore starts from a short tether (a plan that starts at the
# very edge of its reach is refused by the planner). About 125 s of simulated time.
name: patrol
description: Planned UAV inspections of both crates and the shelf; the plans move the UGV through the door.
world: cluttered
duration: 125.0
seed: 2
localizer:
  method: catenary
ugv:
  max_speed: 0.2
  max_turn_rate: 0.6
uav:
  targets:
    - {t: 0.0, position: [0.6, 0.0, 1.0], frame: reel}
    # back above the carrier after each inspection: the reel pays in
    - {t: 22.0, position: [0.6, 0.0, 1.0], frame: reel}
    - {t: 66.0, position: [0.6, 0.0, 1.0], frame: reel}
    - {t: 108.0, position: [0.6, 0.0, 1.0], frame: reel}
  goals:
    # crate A (room A), from above
    - {t: 2.0, position: [-2.0, 1.5, 1.2], frame: map}
    # crate B (room B): out of reach from room A, the plan drives the carrier to the doorway
    - {t: 34.0, position: [1.8, -1.3, 1.3], frame: map}
    # the shelf by the north-east corner
    - {t: 78.0, position: [2.6, 0.9, 1.5], frame: map}
  max_speed: 0.2
planner:
  planner: RRTConnect
  time_budget: 1.0
  max_tether_length: 2.8
  retries: 2
navigation:
  ki: 0.4
  cruise_speed: 0.2
tether:
  mode: tension
  tension: 0.5
  winch_gain: 0.6
