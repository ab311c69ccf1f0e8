"""The paper's experiment (Xiao et al., SSRR 2018, Sec. V) reproduced in simulation, in-process.

``marsupial experiment paper-grid`` (see ``cli.py``); the pipeline: ``grid`` (targets),
``runner`` (trial loop on any :class:`~marsupial.paper_experiment.runner.SimHandle`),
``experiment`` (closed loop per method, offline comparison, tension sweep), ``stats``, ``plots``,
``report``; ``sim_adapter`` connects the PyBullet simulator.
"""
