"""Default settings of the paper-grid experiment (plain constants: the CLI reads them without
importing numpy or the sim, so ``marsupial --help`` stays fast)."""

#: Reel tension of the main run [N], constant-tension reel: the paper's regime, a light tether that
#: visibly sags; the straight localizer is off by 0.5-0.7 m at 3-3.4 m of tether.
DEFAULT_TENSION_N = 0.5
#: Reel tensions of the sweep [N] (at 4 N the UAV cannot hold position against the pull; at 0.25 N
#: the far, low tethers dip close to the floor).
DEFAULT_SWEEP_N = (0.35, 0.5, 1.0, 2.0, 3.0)
#: Integral gain of the set-point correction on the estimate [1/s] (0.8 couples with the swing of a
#: 3 m tether).
DEFAULT_KI = 0.4
#: Speed limit of the set point between targets [m/s] (a jump yanks the tether).
DEFAULT_MAX_RATE_M_S = 0.3
