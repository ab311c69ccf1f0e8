"""Run many independent tasks serially or on Dask (``dask.distributed``), one vocabulary for every
batch command (``bench planners``, ``experiment paper-grid``, ``mission batch``).

:class:`TaskRunner` is a context manager:

- ``TaskRunner()`` (no workers, no scheduler): the tasks run in this process, in order;
- ``TaskRunner(workers=N)``: an embedded ``dask.distributed.LocalCluster`` with N worker
  *processes* of one thread each (PyBullet and OMPL keep global state per process);
- ``TaskRunner(scheduler="tcp://host:8786")``: the same tasks on an existing cluster (a
  ``dask scheduler`` with ``dask worker`` processes, dask-jobqueue, Kubernetes ...).

Nothing here schedules, retries or moves results: Dask does. A worker process that dies in the
middle of a task is replaced by its nanny and the scheduler runs the task again elsewhere (up to
Dask's ``distributed.scheduler.allowed-failures``, then the task fails with ``KilledWorker``); each
task's result is gathered once, by its key, so nothing is lost or counted twice. A task that raises
is not retried (the tasks are seeded, it would raise again): it comes back as a
:class:`TaskFailure` naming its inputs, and the other tasks go on.

``dask[distributed]`` is imported only when workers or a scheduler are asked for.
"""

from __future__ import annotations

import logging
import math
import time
import traceback as tb_module
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

LOG = logging.getLogger(__name__)


class DistributedSetupError(RuntimeError):
    """The cluster could not be started or reached (message says why, in one line)."""


@dataclass(frozen=True)
class TaskFailure:
    """A task that raised: its key, a description of its inputs, the error and its traceback."""

    key: str
    inputs: Any
    error: str
    traceback: str = ""

    def line(self) -> str:
        """One line for the terminal: ``key (inputs): error``."""
        return f"task {self.key} ({self.inputs}) failed: {self.error}"


@dataclass
class TaskOutcome:
    """What came back for one task: ``value`` or ``failure`` (exactly one is set)."""

    key: str
    value: Any = None
    failure: TaskFailure | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None


@dataclass
class BatchResult:
    """Outcomes in the order the tasks were given, and the batch's wall time [s]."""

    outcomes: list[TaskOutcome]
    wall_time_s: float
    where: str = "serial"
    failures: list[TaskFailure] = field(default_factory=list)

    @property
    def values(self) -> list[Any]:
        """Values of the tasks that succeeded, in task order."""
        return [o.value for o in self.outcomes if o.ok]


ProgressFn = Callable[[int, int, str], None]

#: Dask settings for workers that run GIL-bound Python (OMPL's validity callbacks, the sim loop): the
#: worker's statistical profiler (a thread waking every 10 ms), its 20 ms event-loop tick and its GIL
#: monitor each take the GIL; on a loaded machine every hand-over waits for the OS to schedule the
#: other thread, which doubled the wall time of planner tasks here. Off, and a 1 s tick. Applied to
#: the embedded cluster; for ``dask worker`` processes set them in the environment, e.g.
#: ``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL=1s``
#: (and the others, README "Distributed runs"). The system monitor (psutil every 500 ms) and the memory
#: monitor (every 100 ms) polled less often: with them, planner tasks took 1.3-1.7x the CPU time here.
EMBEDDED_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    # the scheduler gives a one-thread worker one task at a time (Dask's default, 1.1, gives it two)
    # and keeps the rest queued: the next task goes to the first worker that frees up, so none waits
    # behind a long one while another worker sits idle (``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION``
    # in a ``dask scheduler``'s environment). Queued means a batch of more than twice the cluster's
    # threads in one task group: ``map`` submits each batch so.
    "distributed.scheduler.worker-saturation": 1.0,
}


def validate_options(workers: int | None, scheduler: str | None) -> None:
    """Raise ``ValueError`` (one line) for ``--workers``/``--scheduler`` values that cannot work."""
    if workers is not None and scheduler is not None:
        raise ValueError("--workers and --scheduler exclude each other (the scheduler's cluster has its own workers)")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ValueError(f"--workers: expected an integer >= 1, got {workers!r}")
    if scheduler is not None and not str(scheduler).strip():
        raise ValueError("--scheduler: expected an address such as tcp://127.0.0.1:8786")


class TaskRunner:
    """Serial, embedded ``LocalCluster`` or existing cluster, behind one ``map``.

    Args:
        workers: worker processes of an embedded ``LocalCluster`` (None: serial unless ``scheduler``).
        scheduler: address of an existing Dask scheduler.
        name: prefix of the task keys (shows on a cluster's dashboard).
        worker_env: environment variables set in the embedded cluster's worker processes.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None, name: str = "marsupial",
                 worker_env: dict[str, str] | None = None) -> None:
        validate_options(workers, scheduler)
        self.workers = workers
        self.scheduler = scheduler
        self.name = name
        self.worker_env = dict(worker_env or {})
        self.client = None
        self.cluster = None

    @property
    def distributed(self) -> bool:
        return self.workers is not None or self.scheduler is not None

    @property
    def where(self) -> str:
        if self.scheduler is not None:
            return f"scheduler {self.scheduler}"
        if self.workers is not None:
            return f"LocalCluster of {self.workers} worker process(es)"
        return "serial"

    def __enter__(self) -> "TaskRunner":
        if not self.distributed:
            return self
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - dask is a dependency of the project
            raise DistributedSetupError(f"--workers/--scheduler need dask[distributed] ({exc})") from None
        dlog = logging.getLogger("distributed")
        if not logging.getLogger().isEnabledFor(logging.DEBUG):
            dlog.setLevel(logging.WARNING)   # Dask's INFO chatter (workers joining, closing) off the terminal
        try:
            if self.scheduler is not None:
                self.client = Client(self.scheduler, timeout="20s")
            else:
                import dask

                # the workers inherit this process's environment, plus ``worker_env`` (the nannies'
                # ``env``), and the Dask configuration in force here (the nannies pass it on)
                with dask.config.set(EMBEDDED_CLUSTER_CONFIG):
                    self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                                dashboard_address=None, silence_logs=logging.CRITICAL,
                                                env=self.worker_env)
                self.client = Client(self.cluster)
            self._set_up_workers()
        except (OSError, TimeoutError) as exc:
            self.close()
            raise DistributedSetupError(f"could not reach the Dask cluster at {self.where}: {exc}") from None
        return self

    def _set_up_workers(self) -> None:
        """Register :class:`~marsupial_core.dask_worker_setup.FreezeStartupObjects` on every worker
        (now and later ones); a cluster that refuses it (say, workers without this package) runs the
        tasks all the same, only slower, and says so."""
        try:
            from marsupial_core.dask_worker_setup import FreezeStartupObjects

            self.client.register_plugin(FreezeStartupObjects())
        except Exception as exc:  # an optional speed-up: never the reason a run fails
            LOG.warning("Dask worker set-up skipped (%s: %s): the tasks run without it", type(exc).__name__, exc)

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Close the client and the embedded cluster (an external cluster keeps running)."""
        if self.client is not None:
            try:
                self.client.close()
            except Exception:  # closing is best effort
                pass
            self.client = None
        if self.cluster is not None:
            try:
                self.cluster.close()
            except Exception:
                pass
            self.cluster = None

    def map(self, fn: Callable[..., Any], items: Sequence[Any], keys: Sequence[str] | None = None,
            describe: Callable[[Any], Any] | None = None, progress: ProgressFn | None = None,
            extra_args: tuple = (), costs: Sequence[float] | None = None) -> BatchResult:
        """Run ``fn(item, *extra_args)`` for every item; never raises for one task.

        On a cluster, tasks with ``costs`` start the most expensive first (longest processing time
        first): a long task submitted last would leave the other workers idle at the end. The
        costs only order the work; results, keys and their order do not depend on them.

        Args:
            fn: a module-level function (it is pickled to the workers).
            items: one per task; picklable.
            keys: unique task names (default ``name-<index>``).
            describe: ``item -> inputs`` shown with a failure (default: the item itself).
            progress: ``(done, total, key)`` after each task comes back, in completion order.
            extra_args: the same further arguments for every task (small: sent with each task).
            costs: expected relative run time of each task (any unit; larger runs first on a
                cluster; ignored serially). Non-finite values count as 0.
        """
        keys = list(keys) if keys is not None else [f"{self.name}-{i}" for i in range(len(items))]
        if len(set(keys)) != len(keys):
            raise ValueError("task keys must be unique")
        describe = describe or (lambda item: item)
        t0 = time.perf_counter()
        outcomes: list[TaskOutcome | None] = [None] * len(items)
        total = len(items)
        if not self.distributed:
            for i, (item, key) in enumerate(zip(items, keys)):
                try:
                    outcomes[i] = TaskOutcome(key, value=fn(item, *extra_args))
                except Exception as exc:  # reported with its inputs; the others go on
                    outcomes[i] = TaskOutcome(key, failure=TaskFailure(key, describe(item),
                                                                       f"{type(exc).__name__}: {exc}",
                                                                       tb_module.format_exc()))
                if progress is not None:
                    progress(i + 1, total, key)
        else:
            from dask.distributed import as_completed

            client = self.client
            # the shared arguments ride along with each task (small configs): a task rerun on a
            # replacement worker then needs nothing from the one that died
            order = submission_order(costs, len(items))
            # one graph (``client.map`` ranks its tasks in the order given: the costliest first) of
            # one task group (tuple keys ``(name, key)``): the scheduler then queues the tasks and
            # hands the next one to whichever worker frees up, rather than spreading them over the
            # workers up front by count, which left one worker idle while the other had a queue
            n = len(items)
            mapped = client.map(fn, [items[i] for i in order], *([a] * n for a in extra_args),
                                key=[(self.name, keys[i]) for i in order], pure=False, retries=0)
            futures = [None] * n
            for f, i in zip(mapped, order):
                futures[i] = f
            index = {f.key: i for i, f in enumerate(futures)}
            done = 0
            for fut in as_completed(futures):
                i = index[fut.key]
                if fut.status == "finished":
                    outcomes[i] = TaskOutcome(keys[i], value=fut.result())
                else:
                    exc = fut.exception()
                    tb = fut.traceback()
                    outcomes[i] = TaskOutcome(keys[i], failure=TaskFailure(
                        keys[i], describe(items[i]), f"{type(exc).__name__}: {exc}",
                        "".join(tb_module.format_tb(tb)) if tb is not None else ""))
                fut.release()
                done += 1
                if progress is not None:
                    progress(done, total, keys[i])
        final = [o for o in outcomes if o is not None]
        failures = [o.failure for o in final if o.failure is not None]
        for f in failures:
            LOG.warning("%s", f.line())
        return BatchResult(outcomes=final, wall_time_s=time.perf_counter() - t0, where=self.where,
                           failures=failures)


def submission_order(costs: Sequence[float] | None, n: int) -> list[int]:
    """Task indices, most expensive first (ties and no costs: the given order).

    Args:
        costs: expected relative run time per task, or None; non-finite values count as 0.
        n: number of tasks.

    Raises:
        ValueError: ``costs`` has a length other than ``n``.
    """
    if costs is None:
        return list(range(n))
    values = [float(c) for c in costs]
    if len(values) != n:
        raise ValueError(f"costs: expected {n} values (one per task), got {len(values)}")
    values = [c if math.isfinite(c) else 0.0 for c in values]
    return sorted(range(n), key=lambda i: (-values[i], i))


def run_tasks(fn: Callable[..., Any], items: Sequence[Any], *, workers: int | None = None,
              scheduler: str | None = None, keys: Sequence[str] | None = None,
              describe: Callable[[Any], Any] | None = None, progress: ProgressFn | None = None,
              name: str = "marsupial", extra_args: tuple = (),
              worker_env: dict[str, str] | None = None, costs: Sequence[float] | None = None) -> BatchResult:
    """One-shot :meth:`TaskRunner.map` (opens and closes the cluster around it)."""
    with TaskRunner(workers=workers, scheduler=scheduler, name=name, worker_env=worker_env) as runner:
        return runner.map(fn, items, keys=keys, describe=describe, progress=progress, extra_args=extra_args,
                          costs=costs)
