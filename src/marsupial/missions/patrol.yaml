# A long patrol in the cluttered world: the UGV drives a route through both rooms while the
# tethered UAV visits several inspection points (debris crates, the shelf) and rides along with
# the carrier in between, tight to it for the doorway. About 120 s of simulated time.
name: patrol
description: UGV patrol through both rooms; the UAV inspects the crates and the shelf on the way.
world: cluttered
duration: 120.0
seed: 2
localizer:
  method: catenary
ugv:
  max_speed: 0.1
  max_turn_rate: 0.6
  route:
    - {x: -1.5, y: 0.8}
    - {x: -1.0, y: 0.0}
    - {x: 1.0, y: 0.0}
    - {x: 2.6, y: -0.2}
    - {x: 1.0, y: 0.3}
uav:
  targets:
    - {t: 0.0, position: [0.6, 0.0, 1.0], frame: reel}
    # crate A (room A), from above
    - {t: 5.0, position: [-2.0, 1.5, 1.2], frame: map}
    # ride along with the carrier through the doorway, under the lintel
    - {t: 25.0, position: [0.8, 0.0, 1.0], frame: reel}
    # crate B (room B)
    - {t: 50.0, position: [1.8, -1.3, 1.3], frame: map}
    # the shelf by the north-east corner
    - {t: 75.0, position: [2.6, 0.9, 1.5], frame: map}
    # back to the carrier
    - {t: 100.0, position: [0.6, 0.0, 1.0], frame: reel}
tether:
  mode: length
  slack: 0.05
