"""Start, watch and stop a set of child processes without ever leaving orphans.

Each child runs in its own session and process group (so a Ctrl-C in the terminal reaches only the
launcher, which then stops the children in a chosen order, and so a child's own helpers are
stopped with it). Stopping escalates per group: SIGINT, wait, SIGTERM, wait, SIGKILL, wait, each
wait bounded. Children started through :func:`python_target` also die when the launcher dies,
even by SIGKILL (``PR_SET_PDEATHSIG``, see :mod:`marsupial.child`).

A child that is alive but no longer produces (stopped by SIGSTOP, hung, starved of CPU or of
input) is the :class:`Watchdog`'s: it is told when each node's output arrives (the launcher feeds
it from the ROS graph) and names the node, the output and the reason once an output stops for
longer than its bound while the node's input still flows. :meth:`Child.state` reads the kernel's
view of the process (``stopped``, ``zombie``...) for the reason.

No ROS here: the supervisor is plain ``subprocess`` and is unit-tested with tiny stand-in children.
"""

from __future__ import annotations

import logging
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class StopTimeouts:
    """Bounded waits [s] after SIGINT, after SIGTERM and after SIGKILL."""

    sigint: float = 8.0
    sigterm: float = 4.0
    sigkill: float = 2.0


def python_target(target: str, *args: str, parent: int | None = None) -> list[str]:
    """Command line that runs ``MODULE:FUNCTION`` via :mod:`marsupial.child` in this interpreter."""
    return [sys.executable, "-m", "marsupial.child", "--parent", str(os.getpid() if parent is None else parent),
            "--", target, *args]


@dataclass
class Child:
    """A started child: its name, process, log file and how it ended."""

    name: str
    argv: list[str]
    process: subprocess.Popen
    log_path: Path | None = None
    started: float = field(default_factory=time.monotonic)
    stop_signal: str = ""          # the strongest signal we had to send ("" = exited on its own)
    _log_file: IO[bytes] | None = None

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def returncode(self) -> int | None:
        return self.process.poll()

    def alive(self) -> bool:
        return self.process.poll() is None

    def state(self) -> str:
        """The kernel's process state (Linux ``/proc/PID/stat``): ``running``, ``sleeping``,
        ``disk-wait``, ``stopped`` (SIGSTOP / SIGTSTP), ``traced``, ``zombie``, ``dead``, or
        ``unknown`` (not Linux, or gone)."""
        try:
            stat = Path(f"/proc/{self.pid}/stat").read_text()
        except OSError:
            return "unknown"
        code = stat.rsplit(")", 1)[-1].split()[0] if ")" in stat else "?"
        return {"R": "running", "S": "sleeping", "D": "disk-wait", "T": "stopped", "t": "traced",
                "Z": "zombie", "X": "dead", "I": "idle"}.get(code, "unknown")

    def log_tail(self, n_bytes: int = 2000) -> str:
        """Last bytes of the child's log (for error messages)."""
        if self.log_path is None or not self.log_path.exists():
            return ""
        data = self.log_path.read_bytes()[-n_bytes:]
        return data.decode(errors="replace")


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover
        return True
    return True


def _signal_group(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        pass


class Supervisor:
    """Owns the children of one run. Use as a context manager: leaving it stops everything.

    Args:
        log_dir: folder for one ``NAME.log`` per child (stdout and stderr); None = inherit.
        timeouts: the bounded waits of the stop escalation.
    """

    def __init__(self, log_dir: Path | None = None, timeouts: StopTimeouts | None = None) -> None:
        self.log_dir = Path(log_dir) if log_dir is not None else None
        self.timeouts = timeouts or StopTimeouts()
        self.children: dict[str, Child] = {}

    # ----------------------------------------------------------------------------- starting

    def start(self, name: str, argv: Sequence[str], env: dict[str, str] | None = None,
              cwd: str | Path | None = None) -> Child:
        """Start ``argv`` as child ``name`` in a new session (its own process group)."""
        if name in self.children and self.children[name].alive():
            raise ValueError(f"child {name!r} is already running")
        log_file = None
        log_path = None
        if self.log_dir is not None:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            log_path = self.log_dir / f"{name}.log"
            log_file = log_path.open("ab")
        proc = subprocess.Popen(list(argv), env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                                stdout=log_file if log_file else None,
                                stderr=subprocess.STDOUT if log_file else None,
                                start_new_session=True)
        child = Child(name=name, argv=list(argv), process=proc, log_path=log_path, _log_file=log_file)
        self.children[name] = child
        log.debug("started %s (pid %d): %s", name, proc.pid, " ".join(argv))
        return child

    # ----------------------------------------------------------------------------- watching

    def exited(self) -> list[Child]:
        """Children that have exited (whatever the reason)."""
        return [c for c in self.children.values() if not c.alive()]

    def wait_until(self, predicate: Callable[[], bool], timeout: float, poll: float = 0.05,
                   watch: Iterable[str] | None = None) -> bool:
        """Wait (bounded) until ``predicate()``; False on timeout.

        Raises:
            ChildExited: a watched child (default: all) exited while waiting.
        """
        deadline = time.monotonic() + timeout
        names = list(self.children) if watch is None else list(watch)
        while True:
            if predicate():
                return True
            for n in names:
                child = self.children.get(n)
                if child is not None and not child.alive():
                    raise ChildExited(child)
            if time.monotonic() >= deadline:
                return False
            time.sleep(poll)

    # ----------------------------------------------------------------------------- stopping

    def stop(self, names: Iterable[str] | None = None) -> dict[str, int | None]:
        """Stop the named children (default: all, newest first), one after another.

        Each child's process group gets SIGINT, then SIGTERM, then SIGKILL, each followed by a
        bounded wait. Returns ``{name: returncode}``.
        """
        order = list(reversed(list(self.children))) if names is None else list(names)
        result: dict[str, int | None] = {}
        for name in order:
            child = self.children.get(name)
            if child is None:
                continue
            result[name] = self._stop_one(child)
        return result

    def _stop_one(self, child: Child) -> int | None:
        pgid = child.pid  # start_new_session: the child leads its own group
        steps = ((signal.SIGINT, self.timeouts.sigint), (signal.SIGTERM, self.timeouts.sigterm),
                 (signal.SIGKILL, self.timeouts.sigkill))
        for sig, wait in steps:
            if child.process.poll() is not None and not _group_alive(pgid):
                break
            child.stop_signal = sig.name
            _signal_group(pgid, sig)
            if sig != signal.SIGKILL:  # a stopped (SIGSTOP'd) group handles its signal only when continued
                _signal_group(pgid, signal.SIGCONT)
            deadline = time.monotonic() + wait
            while time.monotonic() < deadline:
                if child.process.poll() is not None and not _group_alive(pgid):
                    break
                time.sleep(0.02)
            else:
                log.warning("%s (pid %d) still running %.1f s after %s", child.name, child.pid, wait,
                            sig.name)
                continue
            break
        try:
            child.process.wait(timeout=self.timeouts.sigkill)
        except subprocess.TimeoutExpired:  # pragma: no cover - unkillable (D state)
            log.error("%s (pid %d) did not exit even after SIGKILL", child.name, child.pid)
        if child._log_file is not None:
            child._log_file.close()
            child._log_file = None
        return child.process.poll()

    def __enter__(self) -> "Supervisor":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


class ChildExited(RuntimeError):
    """A child exited while the supervisor was waiting for something else."""

    def __init__(self, child: Child) -> None:
        super().__init__(f"{child.name} exited with code {child.returncode}")
        self.child = child


@dataclass
class WatchRule:
    """``node`` must keep producing ``output`` (a topic, or any name the feeder uses): it is
    stalled when ``output`` has not been seen for ``stall_wall`` wall seconds **and**
    ``stall_sim`` sim seconds (None: wall time only) while ``input`` (None: always) was seen
    within the last ``stall_wall`` wall seconds. ``what`` describes the output in the message."""

    node: str
    output: str
    input: str | None = None
    stall_wall: float = 5.0
    stall_sim: float | None = 3.0
    what: str = ""


class Watchdog:
    """Output watch of running nodes (pure: the caller feeds it and asks it).

    ``saw(name, sim_now, wall_now)`` records an arrival (an output or an input of a rule);
    ``start(sim_now, wall_now)`` arms the rules (grace: an output counts as seen at the start);
    ``stalled(sim_now, wall_now)`` gives ``(node, reason)`` for every stalled rule.
    """

    def __init__(self, rules: Iterable[WatchRule]) -> None:
        self.rules = list(rules)
        self.last: dict[str, tuple[float, float]] = {}   # name -> (sim, wall) of the last arrival
        self.counts: dict[str, int] = {}
        self.armed: tuple[float, float] | None = None

    def start(self, sim_now: float, wall_now: float) -> None:
        self.armed = (sim_now, wall_now)

    def saw(self, name: str, sim_now: float, wall_now: float) -> None:
        self.last[name] = (sim_now, wall_now)
        self.counts[name] = self.counts.get(name, 0) + 1

    def stalled(self, sim_now: float, wall_now: float) -> list[tuple[str, str]]:
        if self.armed is None:
            return []
        out = []
        for r in self.rules:
            if r.input is not None:
                seen = self.last.get(r.input)
                if seen is None or wall_now - seen[1] > r.stall_wall:
                    continue   # no input flowing: nothing to produce from (another rule's fault)
            last = self.last.get(r.output)
            since_sim = sim_now - max(self.armed[0], last[0] if last else -math.inf)
            since_wall = wall_now - max(self.armed[1], last[1] if last else -math.inf)
            if since_wall <= r.stall_wall or (r.stall_sim is not None and since_sim <= r.stall_sim):
                continue
            what = r.what or r.output
            age = (f"{since_sim:.1f} s of sim time ({since_wall:.1f} s wall)" if r.stall_sim is not None
                   else f"{since_wall:.1f} s wall")
            never = "" if last else " (none since the start)"
            cause = f" while {r.input} arrives" if r.input else ""
            out.append((r.node, f"{r.node} stopped producing {what}: nothing for {age}{never}{cause}"))
        return out
