"""The settled chain against the analytic catenary (issue bound: shape <= 0.25 % of the length,
end tangent within 0.5 deg)."""

from __future__ import annotations

from marsupial_sim.validation import catenary_check


def test_settled_chain_matches_the_catenary(client):
    result = catenary_check(client)
    assert result.length_m == 5.0
    assert result.shape_error_pct <= 0.25, result.shape_error_pct
    assert result.tangent_error_deg <= 0.5, result.tangent_error_deg
    # the case is a real catenary, not a nearly straight line
    assert result.catenary_parameter_m < 3.0
    assert result.points.shape == result.reference.shape
