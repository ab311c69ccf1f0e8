"""Environment for ROS 2 processes started by the launcher and the tests.

Each run gets a private ``ROS_DOMAIN_ID`` and localhost-only discovery so that missions and test
runs on one machine never see each other's topics. A domain chosen here is *reserved*: an
exclusive ``flock`` on ``$TMPDIR/marsupial-ros-domains/<id>.lock`` held until
:func:`release_domain` (or until the process ends, when the kernel drops the lock), so two runs
on one machine never draw the same domain.
"""

from __future__ import annotations

import fcntl
import os
import random
import tempfile
from pathlib import Path
from typing import IO

#: Domain IDs that are safe on Linux for any participant count (0-101; 0 is left to users).
DOMAIN_RANGE = range(1, 102)
_DOMAIN_RANGE = DOMAIN_RANGE

#: Locks this process holds, by domain ID.
_leases: dict[int, IO[bytes]] = {}


def _lock_dir() -> Path:
    path = Path(tempfile.gettempdir()) / "marsupial-ros-domains"
    path.mkdir(mode=0o777, exist_ok=True)
    return path


#: where Fast DDS keeps its shared-memory ports (``fastrtps_port<N>``); participants of domain ``d``
#: use ports ``7400 + 250 d`` .. ``7400 + 250 d + 249`` (the RTPS port mapping)
SHM_DIR = Path("/dev/shm")


def domains_in_use(shm_dir: Path | None = None) -> set[int]:
    """Domains whose Fast DDS shared-memory ports exist on this machine: participants of another
    run that a reservation cannot see (another user, container or mount namespace with its own
    temporary folder, or a robot's own graph). May include stale ports of crashed processes."""
    folder = SHM_DIR if shm_dir is None else shm_dir
    busy = set()
    try:
        names = [p.name for p in folder.iterdir()]
    except OSError:
        return busy
    for name in names:
        if name.startswith("fastrtps_port"):
            digits = name[len("fastrtps_port"):].split("_", 1)[0]
            if digits.isdigit() and int(digits) >= 7400:
                busy.add((int(digits) - 7400) // 250)
    return busy


def candidate_order(seed: int | None, busy: set[int]) -> list[int]:
    """Domains in the order a reservation tries them: shuffled by ``seed``, ``busy`` ones last."""
    candidates = list(_DOMAIN_RANGE)
    random.Random(seed).shuffle(candidates)
    return [d for d in candidates if d not in busy] + [d for d in candidates if d in busy]


def reserve_domain(seed: int | None = None, shm_dir: Path | None = None) -> int:
    """Reserve a ROS domain ID (1..101) that no other run on this machine holds.

    Domains that already have DDS participants (:func:`domains_in_use`) are taken only when every
    other one is held, so runs that do not share this reservation (another session's temporary
    folder) are not joined.

    Args:
        seed: seed for the order in which candidates are tried (None: random).
        shm_dir: Fast DDS's shared-memory folder (default ``/dev/shm``).

    Raises:
        RuntimeError: every domain is held.
    """
    folder = _lock_dir()
    for domain_id in candidate_order(seed, domains_in_use(shm_dir)):
        if domain_id in _leases:
            continue
        fh = open(folder / f"{domain_id}.lock", "ab")  # noqa: SIM115 - held for the lease
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _leases[domain_id] = fh
        return domain_id
    raise RuntimeError("no free ROS_DOMAIN_ID: all of 1..101 are reserved by other runs")


def release_domain(domain_id: int | str) -> None:
    """Release a domain reserved by :func:`reserve_domain` (no-op when it is not held here)."""
    fh = _leases.pop(int(domain_id), None)
    if fh is not None:
        fh.close()  # closing the descriptor drops the flock


def isolated_ros_env(seed: int | None = None, base: dict[str, str] | None = None,
                     domain_id: int | None = None) -> dict[str, str]:
    """Return a copy of ``base`` (default: ``os.environ``) with an isolated ROS 2 setup.

    Args:
        seed: seed for choosing the domain ID when ``domain_id`` is not given.
        base: environment to start from.
        domain_id: explicit ``ROS_DOMAIN_ID`` (1..101), used as given (not reserved). Without it
            a free domain is reserved; release it with :func:`release_domain` when the run ends.
    """
    env = dict(os.environ if base is None else base)
    if domain_id is None:
        domain_id = reserve_domain(seed)
    if isinstance(domain_id, bool) or not isinstance(domain_id, int) or domain_id not in _DOMAIN_RANGE:
        raise ValueError(f"ROS_DOMAIN_ID must be an integer in 1..101, got {domain_id!r}")
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; conflicts with the range above
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    return env
