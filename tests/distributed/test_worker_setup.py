"""What ``TaskRunner`` sets up on its Dask workers (issue 14): the start-up objects frozen out of the
garbage collector's way, and Dask's GC diagnosis off, on the first workers and on the ones a nanny
starts after a restart."""

from __future__ import annotations

import gc

import pytest

from marsupial_core.distributed import TaskRunner

pytestmark = pytest.mark.slow


def _gc_state(_item: object = None) -> tuple[int, int]:
    """(objects in the permanent generation, GC callbacks) of the calling process."""
    return gc.get_freeze_count(), len(gc.callbacks)


def test_workers_freeze_their_start_up_objects_and_keep_doing_so_after_a_restart() -> None:
    with TaskRunner(workers=1) as runner:
        for _ in range(2):
            (frozen, callbacks), = runner.client.run(_gc_state).values()
            assert frozen > 10_000          # Dask's own modules and state (about 60,000 objects)
            assert callbacks == 0           # distributed.gc's diagnosis callback removed
            runner.client.restart()         # a new worker process: the plugin runs again
        (frozen, callbacks), = runner.map(_gc_state, [None]).values   # as a task sees it
        assert frozen > 10_000 and callbacks == 0
