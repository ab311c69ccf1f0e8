"""The paper's experiment (Xiao et al., SSRR 2018, Sec. V) reproduced in simulation, in-process.

``marsupial experiment paper-grid`` (see ``cli.py``) in two setups: ``ground_station`` (default,
the paper's: the reel fixed on the floor, LENGTH mode driven to each localizer's own model arc
length, the Eq. 21 navigation; ``reel_length.py``) and ``ugv`` (the reel on the parked UGV 0.45 m
above the floor, constant tension). Table I's metric is the TRACKING error (true hover position
against the target), reported beside the localization error (estimate against truth).

The pipeline: ``grid`` (targets), ``runner`` (trial loop on any
:class:`~marsupial.paper_experiment.runner.SimHandle`; the estimator is given the floor,
``floor_z``), ``experiment`` (closed loop per method, offline
comparison, tension sweep), ``stats``, ``plots``, ``report``; ``sim_adapter`` connects the
PyBullet simulator.

Measured (deterministic for the seed; see ``src/marsupial/navigation/README.md``, "Measured
(Table I)", for the tables):

    marsupial experiment paper-grid --out /tmp/pg-gs --json               # ground station
    marsupial experiment paper-grid --setup ugv --out /tmp/pg-ugv --json  # UGV

Ground station, tracking error mean (today's estimators, no floor_z): straight 0.265 m, paper
1.238 m (24/24 failed), catenary 0.572 m (17/24 failed); the paper: 0.5335 / 0.3675 m (-31.12 %).
UGV at 0.5 N: straight 0.252 m, paper 0.699 m, catenary 0.011 m (localization 0.259 / 21.5 /
0.008 m). The tension that makes the published model exact: 0.0089-0.543 N (median 0.084 N) on
the ground-station grid, 0.010-5.39 N (median 0.142 N) on the UGV grid.
"""
