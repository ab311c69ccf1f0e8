"""Tether-based UAV localization in the reel frame (REP-103, z up).

Three estimators from the tether length, the tether angle at the UAV, the UAV attitude and an
optional reel tension: ``straight`` (the paper's Eq. 1), ``paper`` (the published catenary model,
Eqs. 2-20) and ``catenary`` (a general catenary through the reel point with tension fusion and a
propagated covariance). Pure numpy; no ROS import.

>>> from tether_localizer import estimate
>>> est = estimate("catenary", 3.0, 0.7, 0.2, (0.0, 0.0, 0.0, 1.0))
"""

from tether_localizer.estimate import METHODS, Estimate, estimate
from tether_localizer.paper import paper_correction
from tether_localizer.params import LocalizerParams, SensorNoise
from tether_localizer.status import Status, parse_status_word, status_word, status_words

__all__ = [
    "METHODS",
    "Estimate",
    "LocalizerParams",
    "SensorNoise",
    "Status",
    "estimate",
    "paper_correction",
    "parse_status_word",
    "status_word",
    "status_words",
]
