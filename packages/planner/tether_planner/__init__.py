"""Tether-aware OMPL planning for a UAV and a UGV-UAV marsupial team, with benchmarking."""
