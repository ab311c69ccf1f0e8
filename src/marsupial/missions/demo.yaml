# The default mission (`make demo`): the cluttered world. The UGV drives from room A through the
# 1.2 m doorway into room B while the tethered UAV flies ahead of it, low enough (1.45 m) to pass
# under the 2.1 m lintel with its tether; then the UAV goes to an inspection point beyond the door
# and holds there while the reel pays out; at the end it comes back and the reel pays in.
# About 60 s of simulated time. Schema: see marsupial/mission.py.
name: demo
description: UGV through the doorway, tethered UAV to an inspection point beyond it and back.
world: cluttered
duration: 60.0
seed: 0
localizer:
  method: catenary
ugv:
  max_speed: 0.2
  max_turn_rate: 0.8
  route:
    - {x: -1.0, y: 0.0}
    - {x: 1.0, y: 0.0}
uav:
  targets:
    # ahead of the reel while the carrier drives through the door (moves with the carrier)
    - {t: 0.0, position: [0.8, 0.0, 1.0], frame: reel}
    # inspection point in room B, beyond the door: held; the reel pays out
    - {t: 25.0, position: [2.6, -0.3, 1.5], frame: map}
    # back close to the carrier: the reel pays in
    - {t: 48.0, position: [0.6, 0.0, 0.8], frame: reel}
tether:
  mode: length
  slack: 0.05
