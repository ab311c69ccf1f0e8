"""The sim bridge's loop bookkeeping (pure): output schedule, pause_at, duration, command timeout."""

from __future__ import annotations

import pytest

from marsupial_sim.bridge_loop import BridgeLoop


def test_outputs_are_due_on_their_step_counts() -> None:
    loop = BridgeLoop(sensor_every=2, shape_every=3, diag_every=4, speed=2.0)
    loop.start_run(wall=10.0, sim_time=0.0)
    due = [loop.after_step(k / 60.0, 10.0 + k / 120.0) for k in range(1, 13)]
    assert [d.sensors for d in due].count(True) == 6
    assert [d.shape for d in due].count(True) == 4
    rtfs = [d.rtf for d in due if d.rtf is not None]
    assert len(rtfs) == 3 and rtfs[0] == pytest.approx(2.0)
    assert loop.wall_deadline(1.0) == pytest.approx(10.5)
    assert BridgeLoop(1, 1, 1, speed=0.0).wall_deadline(1.0) is None


def test_pause_at_then_duration() -> None:
    loop = BridgeLoop(1, 1, 100, pause_at=0.5, duration=1.0)
    assert not loop.after_step(0.4, 0.0).pause
    d = loop.after_step(0.5, 0.0)
    assert d.pause and loop.paused and not d.finished
    loop.paused = False
    assert loop.after_step(1.0, 0.0).finished


def test_ugv_command_timeout_fires_once() -> None:
    loop = BridgeLoop(1, 1, 1, cmd_timeout=0.5)
    assert not loop.ugv_cmd_timed_out(10.0)          # never commanded
    loop.on_ugv_cmd(1.0)
    assert not loop.ugv_cmd_timed_out(1.4)
    assert loop.ugv_cmd_timed_out(1.6)
    assert not loop.ugv_cmd_timed_out(2.0)
