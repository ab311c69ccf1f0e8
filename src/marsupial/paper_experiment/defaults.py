"""Default settings of the paper-grid experiment (plain constants: the CLI reads them without
importing numpy or the sim, so ``marsupial --help`` stays fast)."""

#: The setups: ``ground_station`` (the paper's: reel fixed on the floor, length mode, Eq. 21
#: navigation) and ``ugv`` (the reel on the parked UGV 0.45 m above the floor, constant tension).
SETUPS = ("ground_station", "ugv")
#: Default setup: the paper's experiment as the paper ran it.
DEFAULT_SETUP = "ground_station"
#: Reel tension of the UGV setup's main run [N], constant-tension reel. Not "the paper's regime":
#: the tension that makes the published model exact (vertex-at-reel catenary through the target)
#: is 0.01-5.4 N on the UGV grid (median 0.14 N) and 0.009-0.54 N on the ground station's (median
#: 0.084 N); 0.5 N is a light tether that visibly sags (straight off by 0.5-0.7 m at 3-3.4 m).
DEFAULT_TENSION_N = 0.5
#: Reel tensions of the sweep [N] (UAV flown on ground truth, constant-tension reel, both setups):
#: down to 0.05 N, where the tether lies on the floor for most targets; at 4 N the UAV cannot hold
#: position against the pull.
DEFAULT_SWEEP_N = (0.05, 0.1, 0.2, 0.25, 0.35, 0.5, 1.0, 2.0, 3.0)
#: Integral gain of the set-point correction on the estimate [1/s] (0.8 couples with the swing of a
#: 3 m tether).
DEFAULT_KI = 0.4
#: Speed limit of the set point between targets [m/s] (a jump yanks the tether).
DEFAULT_MAX_RATE_M_S = 0.3
#: Horizontal tension [N] of the catenary whose arc the ``catenary`` localizer's length-mode reel pays
#: out in the ground-station setup (the general catenary through reel and target). Our choice, like
#: the UGV setup's 0.5 N: a light tether that sags visibly but stays off the floor. The
#: vertex-at-reel arc (the paper's rule applied to the target) leaves 0.009-0.54 N, where neither
#: figure of the tension holds still enough for the loops to settle (see the README).
DEFAULT_NAV_TENSION_N = 0.5
