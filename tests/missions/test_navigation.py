"""Navigation cores without ROS: PID, Eq. 21 navigator, position mode, path followers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial.navigation import (PID, PIDGains, PurePursuit, PurePursuitParams, SetpointCorrector,
                                  SetpointCorrectorParams, TetherNavigator, TetherNavParams,
                                  UavPathTracker, desired_arc_length, general_arc_length,
                                  paper_arc_length, point_from_spherical, spherical_from_point)


def test_pid_proportional_and_limits():
    pid = PID(PIDGains(kp=2.0, out_min=-1.0, out_max=1.0))
    assert pid.update(0.25, 0.0) == pytest.approx(0.5)
    assert pid.update(5.0, 0.1) == 1.0
    assert pid.saturated
    assert pid.update(-5.0, 0.2) == -1.0


def test_pid_integral_uses_stamp_difference():
    pid = PID(PIDGains(kp=0.0, ki=1.0))
    pid.update(1.0, 10.0)          # first call: no dt yet
    assert pid.update(1.0, 10.25) == pytest.approx(0.25)
    assert pid.update(1.0, 10.75) == pytest.approx(0.75)


def test_pid_anti_windup_recovers_immediately():
    pid = PID(PIDGains(kp=0.0, ki=1.0, out_min=-0.5, out_max=0.5))
    t = 0.0
    for _ in range(1000):           # long saturation
        t += 0.1
        pid.update(1.0, t)
    assert pid.integral <= 0.5 + 1e-12
    t += 0.1
    out = pid.update(-1.0, t)       # reversal acts at once, no wound-up integral to unwind
    assert out < 0.5


def test_pid_bad_samples_hold_output():
    pid = PID(PIDGains(kp=1.0, ki=1.0))
    pid.update(1.0, 0.0)
    out = pid.update(1.0, 0.1)
    assert pid.update(math.nan, 0.2) == out and "non-finite" in pid.last_status
    assert pid.update(1.0, 0.05) == out and "stamp" in pid.last_status
    pid.update(1.0, 100.0)          # a gap integrates at most max_dt
    assert pid.integral <= 0.1 + 0.5 + 1e-9


def test_pid_rejects_bad_gains():
    with pytest.raises(ValueError, match="kp"):
        PIDGains(kp=-1.0)
    with pytest.raises(ValueError, match="out_min"):
        PIDGains(out_min=1.0, out_max=0.0)


def test_spherical_roundtrip_rep103():
    p = np.array([1.0, -1.0, 1.0])
    r, th, ph = spherical_from_point(p)
    assert ph == pytest.approx(-math.pi / 4)          # −45° azimuth: +x toward −y
    assert th == pytest.approx(math.asin(1 / math.sqrt(3)))
    np.testing.assert_allclose(point_from_spherical(r, th, ph), p, atol=1e-12)
    assert spherical_from_point(np.zeros(3)) == (0.0, 0.0, 0.0)


def test_arc_lengths():
    assert general_arc_length(3.0, 4.0, math.inf) == pytest.approx(5.0)
    assert general_arc_length(3.0, 4.0, 1e12) == pytest.approx(5.0, abs=1e-12)
    s = general_arc_length(3.0, 1.0, 5.0)
    # independent: catenary through (0,0) and (3,1) with a = 5, numeric integration
    x0 = None
    # find x0 such that a(cosh((3-x0)/a) - cosh(-x0/a)) = 1
    lo, hi = -50.0, 50.0
    for _ in range(200):
        mid = (lo + hi) / 2
        if 5 * (math.cosh((3 - mid) / 5) - math.cosh(-mid / 5)) > 1:
            lo = mid
        else:
            hi = mid
    x0 = (lo + hi) / 2
    s_ref = 5 * (math.sinh((3 - x0) / 5) - math.sinh(-x0 / 5))
    assert s == pytest.approx(s_ref, rel=1e-9)
    # paper model: vertex at the reel
    sp = paper_arc_length(2.0, 1.0)
    assert sp > math.hypot(2.0, 1.0)
    assert paper_arc_length(2.0, 0.0) == pytest.approx(2.0)       # not describable: chord
    assert desired_arc_length(np.array([1.0, 0, 1.0]), "straight") == pytest.approx(math.sqrt(2))
    with pytest.raises(ValueError):
        desired_arc_length(np.ones(3), "bogus")


def test_tether_navigator_drives_biased_estimate_to_target():
    # The "localizer" reads the UAV 0.3 m high and 0.1 rad off in azimuth (a sagging tether).
    nav = TetherNavigator(TetherNavParams(horizontal_tension=1.0))
    target = np.array([1.5, -1.5, 1.0])
    truth = np.zeros(3) + np.array([0.3, 0.0, 0.5])
    dt = 0.02
    for k in range(2000):
        r, th, ph = spherical_from_point(truth)
        est = point_from_spherical(r * 1.05, th + 0.15, ph + 0.1)
        cmd = nav.update(k * dt, target, est)
        truth += (cmd.setpoint_reel - truth) * min(1.0, dt / 0.3)   # first-order position control
    r, th, ph = spherical_from_point(truth)
    est = point_from_spherical(r * 1.05, th + 0.15, ph + 0.1)
    np.testing.assert_allclose(est, target, atol=5e-3)
    assert cmd.reel_length_cmd > np.linalg.norm(cmd.setpoint_reel)   # sag needs more than the chord
    held = nav.update(2000 * dt, target, np.full(3, np.nan))
    assert "held" in held.status and np.all(np.isfinite(held.setpoint_reel))


def test_setpoint_corrector_closes_on_estimate_and_clamps():
    params = SetpointCorrectorParams(ki=1.0, bounds_min=(-1.25, -1.25, 0.0), bounds_max=(1.25, 1.25, 2.5))
    ctl = SetpointCorrector(params)
    target = np.array([0.5, -0.5, 1.5])
    truth = np.array([0.0, 0.0, 0.5])
    bias = np.array([0.0, 0.05, 0.3])     # estimate reads high
    dt = 0.02
    for k in range(1500):
        cmd = ctl.update(k * dt, target, truth + bias)
        truth += (cmd.setpoint - truth) * min(1.0, dt / 0.3)
    np.testing.assert_allclose(truth + bias, target, atol=1e-3)
    np.testing.assert_allclose(truth, target - bias, atol=1e-3)
    # a diverging estimate: set point stays inside the bounds minus margin
    ctl.reset()
    for k in range(500):
        cmd = ctl.update(k * dt, target, np.array([0.5, -0.5, -50.0 - k]))
    assert cmd.clamped and cmd.setpoint[2] <= 2.5 - params.margin + 1e-12
    held = ctl.update(501 * dt, target, np.array([np.nan, 0, 0]))
    assert "held" in held.status and np.all(np.isfinite(held.setpoint))


def _drive(pp: PurePursuit, x, y, yaw, steps=3000, dt=0.05):
    for _ in range(steps):
        cmd = pp.update(x, y, yaw)
        if cmd.done:
            return x, y, True
        x += cmd.linear * math.cos(yaw) * dt
        y += cmd.linear * math.sin(yaw) * dt
        yaw += cmd.angular * dt
    return x, y, False


def test_pure_pursuit_follows_an_l_path():
    pp = PurePursuit(PurePursuitParams(lookahead=0.4, max_linear=0.5))
    assert pp.update(0, 0, 0).status == "no path"
    pp.set_path(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 0.0], [2.0, 2.0]]))
    x, y, done = _drive(pp, 0.0, 0.0, 0.0)
    assert done and math.hypot(x - 2.0, y - 2.0) < 0.2
    assert pp.update(math.nan, 0, 0).status.startswith("invalid")
    with pytest.raises(ValueError):
        pp.set_path(np.array([[0.0, math.nan]]))


def test_pure_pursuit_stops_past_the_goal_instead_of_turning_round():
    pp = PurePursuit(PurePursuitParams(lookahead=0.4, goal_tolerance=0.15, pass_tolerance=0.5))
    pp.set_path(np.array([[0.0, 0.0], [2.0, 0.0]]))
    assert not pp.update(1.0, 0.0, 0.0).done
    cmd = pp.update(2.3, 0.05, 0.0)            # 0.3 m past the end, the goal behind
    assert cmd.done and cmd.status == "goal passed" and cmd.linear == 0.0 and cmd.angular == 0.0
    far = PurePursuit(PurePursuitParams(lookahead=0.4, pass_tolerance=0.5))
    far.set_path(np.array([[0.0, 0.0], [2.0, 0.0]]))
    far.update(1.0, 0.0, 0.0)
    cmd = far.update(3.0, 0.0, 0.0)            # 1 m past: too far, turn back
    assert not cmd.done and cmd.status == "turning in place"


def test_uav_path_tracker_with_length_schedule():
    tr = UavPathTracker()
    path = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.5]])
    tr.set_path(path, lengths=np.array([1.0, 1.6, 2.2]))
    uav = path[0].copy()
    dt = 0.05
    done = False
    for k in range(400):
        cmd = tr.update(k * dt, uav)
        uav += (cmd.setpoint - uav) * min(1.0, dt / 0.3)
        assert cmd.length_cmd == pytest.approx(cmd.length_cmd)  # finite
        assert 1.0 - 1e-9 <= cmd.length_cmd <= 2.2 + 1e-9
        if cmd.done:
            done = True
            break
    assert done and cmd.length_cmd == pytest.approx(2.2)
    with pytest.raises(ValueError, match="schedule"):
        tr.set_path(path, lengths=np.array([1.0]))


def test_navigation_controller_position_mode_with_paths():
    from marsupial.navigation.controller import NavControllerParams, NavigationController

    ctl = NavigationController(NavControllerParams(mode="position"))
    assert ctl.step(0.0).status["uav"] == "no goal"
    ctl.on_odom(0.0, 0.0, 0.0, 0.0)
    ctl.on_goal([1.0, 0.5, 1.2], "odom")
    uav = np.array([0.5, 0.0, 1.0])
    bias = np.array([0.0, 0.0, 0.2])
    dt = 0.05
    for k in range(800):
        t = k * dt
        ctl.on_odom(t, 0.0, 0.0, 0.0)
        ctl.on_uav_pose(t, uav + bias)
        out = ctl.step(t)
        uav += (out.uav_setpoint - uav) * min(1.0, dt / 0.3)
    np.testing.assert_allclose(uav + bias, [1.0, 0.5, 1.2], atol=1e-3)
    assert out.length_cmd > np.linalg.norm(np.array([1.0, 0.5, 1.2 - 0.45]))
    # a stale estimate: the set point is held and a warning raised
    out = ctl.step(800 * dt + 5.0)
    assert out.level == 1 and "held" in out.status["uav"]
    # a planned path with a length schedule, and a UGV path
    ctl.on_uav_path(np.array([[1.0, 0.5, 1.2], [1.5, 0.5, 1.2]]), lengths=[1.3, 1.8])
    ctl.on_ugv_path(np.array([[0.0, 0.0], [1.0, 0.0]]))
    x = 0.0
    t0 = 800 * dt
    for k in range(400):
        t = t0 + k * dt
        ctl.on_odom(t, x, 0.0, 0.0)
        ctl.on_uav_pose(t, uav + bias)
        out = ctl.step(t)
        if out.ugv_cmd is not None:
            x += out.ugv_cmd[0] * dt
        uav += (out.uav_setpoint - uav) * min(1.0, dt / 0.3)
    assert out.length_cmd == pytest.approx(1.8)
    np.testing.assert_allclose(uav + bias, [1.5, 0.5, 1.2], atol=0.02)
    assert x == pytest.approx(1.0, abs=0.2)


def test_navigation_controller_leaves_out_an_estimate_that_does_not_know():
    """An estimate whose position sd exceeds max_estimate_sigma (a slack tether, a UAV that is not
    hovering) is not followed: the loop holds as if it had not come, and counts it."""
    from marsupial.navigation.controller import NavControllerParams, NavigationController

    ctl = NavigationController(NavControllerParams(mode="position", max_estimate_sigma=0.3))
    ctl.on_odom(0.0, 0.0, 0.0, 0.0)
    ctl.on_goal([1.0, 0.0, 1.2], "odom")
    good = np.diag([0.01, 0.01, 0.01])           # sd 0.17 m
    vague = np.zeros((6, 6))
    vague[:3, :3] = np.diag([0.3, 0.01, 0.3])    # sd 0.78 m, as the message carries it
    ctl.on_uav_pose(0.0, [1.0, 0.0, 1.2], good)
    first = ctl.step(0.0)
    assert "held" not in first.status["uav"]
    for k in range(1, 40):                       # 2 s of a confidently wrong-looking, vague fix
        ctl.on_uav_pose(0.05 * k, [1.0, 0.0, -0.3], vague.reshape(-1))
        out = ctl.step(0.05 * k)
    assert "held" in out.status["uav"] and out.status["untrusted_estimates"] == "39"
    np.testing.assert_allclose(out.uav_setpoint, first.uav_setpoint, atol=1e-9)
    # NaN covariance counts as not knowing; no covariance at all is trusted as before
    ctl.on_uav_pose(2.0, [1.0, 0.0, 1.2], np.full((3, 3), np.nan))
    assert ctl.untrusted_estimates == 40
    ctl.on_uav_pose(2.0, [1.0, 0.0, 1.2])
    assert "held" not in ctl.step(2.0).status["uav"]


def test_navigation_controller_tether_mode_and_reel_goal():
    from marsupial.navigation.controller import NavControllerParams, NavigationController

    ctl = NavigationController(NavControllerParams(mode="tether"))
    with pytest.raises(ValueError, match="odometry"):
        ctl.on_goal([1.0, 0.0, 1.0], "reel")
    ctl.on_odom(0.0, 1.0, 0.0, math.pi / 2)       # carrier at x=1 heading +y
    ctl.on_goal([1.0, 0.0, 1.0], "reel")           # 1 m ahead of the reel: odom (1, 1, 1.45)
    np.testing.assert_allclose(ctl.goal_odom, [1.0, 1.0, 1.45], atol=1e-12)
    reel_p, R = ctl.reel_pose_odom()
    uav = np.array([1.0, 0.6, 1.0])
    dt = 0.05
    for k in range(1500):
        t = k * dt
        ctl.on_odom(t, 1.0, 0.0, math.pi / 2)
        r, th, ph = spherical_from_point(R.T @ (uav - reel_p))
        ctl.on_uav_pose_reel(t, point_from_spherical(r, th + 0.1, ph))   # reads 0.1 rad high
        out = ctl.step(t)
        uav += (out.uav_setpoint - uav) * min(1.0, dt / 0.3)
    r, th, ph = spherical_from_point(R.T @ (uav - reel_p))
    np.testing.assert_allclose(point_from_spherical(r, th + 0.1, ph), [1.0, 0.0, 1.0], atol=5e-3)
    assert out.length_cmd >= 1.0


def test_navigation_controller_catenary_length_source_holds_the_design_tension():
    """length_source 'catenary': along a planned path the reel length is the general catenary's arc
    to the carrot's attachment point at the design tension, not the planner's schedule, so a
    length-mode reel holds about that horizontal tension wherever the UAV is sent."""
    from marsupial.navigation.controller import NavControllerParams, NavigationController
    from marsupial.navigation.tether_nav import catenary_parameter, general_arc_length

    offset = (0.0, 0.0, -0.05)
    ctl = NavigationController(NavControllerParams(mode="position", length_source="catenary",
                                                   horizontal_tension=0.5, length_slack=0.0,
                                                   tether_offset=offset))
    ctl.on_odom(0.0, 0.0, 0.0, 0.0)
    ctl.on_goal([1.5, 0.5, 1.2], "odom")
    ctl.on_uav_path(np.array([[1.0, 0.5, 1.2], [1.5, 0.5, 1.2]]), lengths=[1.3, 1.8])
    uav = np.array([1.0, 0.5, 1.2])
    dt = 0.05
    for k in range(400):
        t = k * dt
        ctl.on_odom(t, 0.0, 0.0, 0.0)
        ctl.on_uav_pose(t, uav)
        out = ctl.step(t)
        uav += (out.uav_setpoint - uav) * min(1.0, dt / 0.3)
    end = np.array([1.5, 0.5, 1.2]) + np.array(offset) - np.array([0.0, 0.0, 0.45])   # in the reel frame
    want = general_arc_length(math.hypot(end[0], end[1]), end[2], catenary_parameter(0.5, 0.0061, 9.81))
    assert out.length_cmd == pytest.approx(want, abs=1e-6) and out.length_cmd != pytest.approx(1.8)
    assert np.linalg.norm(end) < out.length_cmd < np.linalg.norm(end) * 1.01   # a light sag
    with pytest.raises(ValueError, match="length_source"):
        NavControllerParams(length_source="bogus")
    with pytest.raises(ValueError, match="horizontal_tension"):
        NavControllerParams(length_source="catenary", horizontal_tension=0.0)


def test_catenary_reel_tension_balances_the_tether_weight():
    """The design catenary's reel tension: horizontal part H, and the vertical parts at the two
    ends differ by the weight of the arc between them (V_end - V_reel = rho g S)."""
    from marsupial.navigation.tether_nav import catenary_reel_tension, desired_arc_length

    rho, g, h = 0.0061, 9.81, 0.5
    for end in ([0.8, 0.0, 0.95], [2.2, -0.3, 1.0], [1.5, 0.0, -0.3], [0.3, 0.2, 2.0]):
        end = np.array(end)
        t_reel = catenary_reel_tension(end, h, rho, g)
        s = desired_arc_length(end, "general", h, rho, g)
        # the same curve seen from its other end: the reel at -end
        t_end = catenary_reel_tension(-end, h, rho, g)
        v_reel = math.copysign(math.sqrt(t_reel ** 2 - h ** 2), 1.0)
        v_end = math.sqrt(t_end ** 2 - h ** 2)
        # the reel end is below the vertex's far side when the slope there is negative; the sum of
        # |V| at both ends of a dipping tether, or the difference of a rising one, is the weight
        assert min(abs(v_end - v_reel), v_end + v_reel) == pytest.approx(rho * g * s, rel=1e-9)
    straight = catenary_reel_tension(np.array([1.0, 0.0, 1.0]), 1e9, rho, g)
    assert straight == pytest.approx(1e9 * math.sqrt(2.0), rel=1e-6)
    assert math.isnan(catenary_reel_tension(np.array([0.0, 0.0, 1.0]), h))
    assert math.isnan(catenary_reel_tension(np.array([1.0, 0.0, 1.0]), 0.0))


def test_tension_trim_takes_up_slack_and_gives_it_back():
    """Below the reference tension the trim reels in (negative, at most max_in); above it the
    trim returns toward zero and never pays out beyond the arc (max_out 0); a stale or missing
    reading, or a reference that is not finite, holds it."""
    from marsupial.navigation.tether_nav import TensionTrim, TensionTrimParams

    trim = TensionTrim(TensionTrimParams(gain=0.02, max_in=0.1, filter_tau=0.0))
    assert trim.update(0.0, 0.75) == 0.0                       # no reading yet
    t = 0.0
    for _ in range(20):                                        # 1 s of a slack tether
        t += 0.05
        trim.on_tension(t, 0.05)
        trim.update(t, 0.75)
    assert trim.trim == pytest.approx(0.02 * math.log(0.05 / 0.75) * 1.0, rel=1e-6)   # 1 s since the first update
    for _ in range(400):                                       # long enough to saturate
        t += 0.05
        trim.on_tension(t, 0.0)
        trim.update(t, 0.75)
    assert trim.trim == pytest.approx(-0.1)
    held = trim.trim
    assert trim.update(t + 0.6, 0.75) == held                  # reading 0.6 s old: stale
    trim.on_tension(t + 0.6, 5.0)
    assert trim.update(t + 0.65, math.nan) == held             # no reference
    for _ in range(400):                                       # a heavy tether: back to the arc, no further
        t += 0.05
        trim.on_tension(t + 0.6, 5.0)
        trim.update(t + 0.6, 0.75)
    assert trim.trim == 0.0
    trim.on_tension(t, math.nan)                               # ignored
    with pytest.raises(ValueError):
        TensionTrimParams(gain=-1.0)


def test_navigation_controller_trims_the_catenary_length_from_the_load_cell():
    """length_source 'catenary' with a tension trim: a slack reel reading shortens the command
    below the design arc, and the diagnostics show the trim."""
    from marsupial.navigation.controller import NavControllerParams, NavigationController
    from marsupial.navigation.tether_nav import TensionTrimParams, catenary_reel_length

    params = NavControllerParams(mode="position", length_source="catenary", horizontal_tension=0.5,
                                 length_slack=0.0, tension_trim=TensionTrimParams(gain=0.05, max_in=0.1))
    ctl = NavigationController(params)
    ctl.on_goal([1.0, 0.0, 1.4], "odom")
    arc = catenary_reel_length(np.array([1.0, 0.0, 1.4 - 0.45]), 0.5)
    out = None
    for k in range(60):
        t = k * 0.05
        ctl.on_odom(t, 0.0, 0.0, 0.0)
        ctl.on_uav_pose(t, [1.0, 0.0, 1.4])
        ctl.on_reel_tension(t, 0.02)
        out = ctl.step(t)
    assert out.length_cmd < arc - 0.05
    assert float(out.status["tension_trim_m"]) == pytest.approx(out.length_cmd - arc, abs=1e-3)
    off = NavigationController(NavControllerParams(mode="position", length_source="catenary",
                                                   horizontal_tension=0.5, length_slack=0.0))
    off.on_goal([1.0, 0.0, 1.4], "odom")
    off.on_odom(0.0, 0.0, 0.0, 0.0)
    off.on_uav_pose(0.0, [1.0, 0.0, 1.4])
    off.on_reel_tension(0.0, 0.02)
    assert off.step(0.0).length_cmd == pytest.approx(arc)      # gain 0 (the default): no trim
