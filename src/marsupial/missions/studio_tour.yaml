# A longer mission in the paper's studio: the UGV drives an L-shaped route while the UAV visits
# three set points relative to the reel, then one fixed point in the map. About 60 s sim time.
name: studio_tour
description: UGV drives an L, UAV visits reel-relative targets then a map-fixed point.
world: studio
duration: 60.0
seed: 1
localizer:
  method: catenary
ugv:
  max_speed: 0.15
  route:
    - {x: 0.5, y: 0.0}
    - {x: 0.5, y: 0.5}
uav:
  targets:
    - {t: 0.0, position: [0.5, 0.0, 1.0], frame: reel}
    - {t: 15.0, position: [0.3, 0.5, 1.4], frame: reel}
    - {t: 30.0, position: [-0.4, -0.3, 0.8], frame: reel}
    - {t: 45.0, position: [0.0, -0.5, 1.5], frame: map}
tether:
  mode: length
  slack: 0.0
