"""Marsupial UGV-UAV framework: the umbrella distribution and the ``marsupial`` command."""

__version__ = "0.1.0"
