# CI-sized mission: the UGV drives 0.4 m forward while the UAV hovers tethered above and ahead
# of the reel, the reel holding a constant 0.5 N. About 12 s of simulated time.
# Schema: see marsupial/mission.py.
name: short_hover
description: UGV drives 0.4 m while the tethered UAV hovers 0.6 m ahead of and 1.0 m above the reel.
world: studio
duration: 12.0
seed: 0
localizer:
  method: catenary
ugv:
  max_speed: 0.1
  route:
    - {x: 0.4, y: 0.0}
uav:
  targets:
    - {t: 0.0, position: [0.6, 0.0, 1.0], frame: reel}
tether:
  mode: tension       # constant-tension winch, as on the paper's Fotokite
  tension: 0.5
