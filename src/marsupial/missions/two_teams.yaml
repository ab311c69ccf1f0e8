# Two marsupial teams in the cluttered world (issue #11): team1's UGV starts at the west end of
# room A, team2's at the east end of room B, facing each other. Both drive toward the doorway,
# park beside it, and each UAV then flies through the one doorway into the OTHER room to inspect
# a crate there and comes back. Their tethers would cross in the doorway if nobody planned for it:
# here the plan is explicit (no planner): team1 passes the doorway low on its south side
# (y = -0.25 m, z = 1.2 m), team2 high on its north side (y = +0.3 m, z = 1.7 m), and team2 goes
# through only once team1's UAV is past, so the tethers stay apart (about 0.6 m sideways and 0.5 m
# up in the doorway). Topics live under /team1 and /team2, frames are team1/... and team2/...
# About 50 s of simulated time. The measured numbers are in src/marsupial/README_ros.md.
name: two_teams
description: Two teams from opposite ends of the cluttered world; each UAV inspects the other room through the one doorway.
world: cluttered
duration: 50.0
seed: 3
teams:
  - name: team1
    ugv:
      start: [-3.2, 0.2, 0.0]
      max_speed: 0.2
      route:
        - {x: -1.3, y: 0.2}    # parked west of the doorway
    uav:
      max_speed: 0.3
      targets:
        - {t: 0.0, position: [0.6, 0.0, 1.0], frame: reel}
        - {t: 12.0, position: [-0.6, -0.25, 1.2], frame: map}   # doorway, room A side, low south
        - {t: 16.0, position: [0.6, -0.25, 1.2], frame: map}    # doorway, room B side
        - {t: 21.0, position: [1.5, -0.9, 1.3], frame: map}     # above crate B (room B)
        - {t: 29.0, position: [0.6, -0.25, 1.2], frame: map}
        - {t: 33.0, position: [-0.6, -0.25, 1.2], frame: map}
        - {t: 37.0, position: [0.6, 0.0, 1.0], frame: reel}     # back above its carrier
    tether:
      mode: tension     # the constant-tension winch keeps the tether taut (what the catenary needs)
      tension: 0.5
      winch_gain: 0.6
  - name: team2
    ugv:
      start: [3.2, -0.2, 3.14159]
      max_speed: 0.2
      route:
        - {x: 1.3, y: -0.2}    # parked east of the doorway
    uav:
      max_speed: 0.3
      targets:
        - {t: 0.0, position: [0.6, 0.0, 1.0], frame: reel}
        - {t: 18.0, position: [0.6, 0.3, 1.7], frame: map}      # doorway, room B side, high north
        - {t: 22.0, position: [-0.6, 0.3, 1.7], frame: map}     # doorway, room A side
        - {t: 27.0, position: [-1.6, 1.1, 1.5], frame: map}     # above crate A (room A)
        - {t: 35.0, position: [-0.6, 0.3, 1.7], frame: map}
        - {t: 39.0, position: [0.6, 0.3, 1.7], frame: map}
        - {t: 43.0, position: [0.6, 0.0, 1.0], frame: reel}     # back above its carrier
    tether:
      mode: tension     # the constant-tension winch keeps the tether taut (what the catenary needs)
      tension: 0.5
      winch_gain: 0.6
