"""Domain reservation: two runs on one machine never draw the same ROS_DOMAIN_ID."""

from __future__ import annotations

import subprocess
import sys

from marsupial.ros_env import isolated_ros_env, release_domain, reserve_domain

#: reserve domains until none is left; print them and whether the reservation ran out cleanly
HOLDS = ("from marsupial.ros_env import reserve_domain\n"
         "ids = []\n"
         "try:\n"
         "    while True:\n"
         "        ids.append(reserve_domain())\n"
         "except RuntimeError as exc:\n"
         "    print(' '.join(map(str, ids)))\n"
         "    print('ran out:', exc)\n")


def test_reserved_domains_are_distinct_and_exclusive_across_processes() -> None:
    mine = [reserve_domain(seed=0) for _ in range(50)]
    try:
        assert len(set(mine)) == 50
        # another process takes what is left (all the rest, unless another run on this machine
        # holds some at the moment: a mission of an earlier test still shutting down) but none
        # of ours, and then gets a clear error, not a shared domain
        proc = subprocess.run([sys.executable, "-c", HOLDS], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, proc.stderr
        ids_line, end_line = proc.stdout.splitlines()[:2]
        theirs = [int(v) for v in ids_line.split()]
        assert len(set(theirs)) == len(theirs) and not set(theirs) & set(mine)
        assert 40 <= len(theirs) <= 51 and "no free ROS_DOMAIN_ID" in end_line, proc.stdout
    finally:
        for d in mine:
            release_domain(d)


def test_a_released_domain_can_be_reserved_again_and_env_is_isolated() -> None:
    env = isolated_ros_env(seed=1)
    d = int(env["ROS_DOMAIN_ID"])
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST" and "ROS_LOCALHOST_ONLY" not in env
    release_domain(d)
    assert reserve_domain(seed=1) == d
    release_domain(d)


def test_domains_with_dds_participants_are_taken_last(tmp_path) -> None:
    from marsupial.ros_env import candidate_order, domains_in_use

    for port in (7400 + 250 * 5 + 11, 7400 + 250 * 5 + 13, 7400 + 250 * 9 + 10):
        (tmp_path / f"fastrtps_port{port}").touch()
    (tmp_path / f"fastrtps_port{7400 + 250 * 9 + 10}_el").touch()
    (tmp_path / "fastrtps_4983db6762671951").touch()
    assert domains_in_use(tmp_path) == {5, 9}
    order = candidate_order(3, {5, 9})
    assert sorted(order) == list(range(1, 102)) and set(order[-2:]) == {5, 9}
    assert [d for d in order if d not in (5, 9)] == [d for d in candidate_order(3, set()) if d not in (5, 9)]
    d = reserve_domain(seed=3, shm_dir=tmp_path)
    try:
        assert d not in (5, 9)
    finally:
        release_domain(d)
