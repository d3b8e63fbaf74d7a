"""Running chunks: here, in a local pool of processes, or on a Dask cluster; lost chunks run again
once, and a chunk that fails twice is reported."""

from __future__ import annotations

import importlib.util
import uuid
from collections.abc import Callable, Sequence

from ..errors import CablebotError, InputError

__all__ = ["CLUSTER_EXTRA", "ChunkError", "cluster_missing", "run_chunks"]

#: What to install for --scheduler.
CLUSTER_EXTRA = "cablebot[cluster]"
#: How long to wait for a scheduler to answer, s.
CONNECT_TIMEOUT_S = 20
#: How often a chunk is run at most: once, and once again when its worker was lost or it failed.
ATTEMPTS = 2


class ChunkError(CablebotError):
    """A chunk of the work failed twice (its worker lost, or an error inside it)."""


def cluster_missing() -> bool:
    """Whether Dask's distributed scheduler (the extra ``cablebot[cluster]``) is not installed.

    Returns
    -------
    bool
    """
    return importlib.util.find_spec("distributed") is None


def run_chunks(
    function: Callable,
    tasks: Sequence,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list:
    """``[function(task) for task in tasks]``, run here, on ``workers`` processes or on a cluster.

    Parameters
    ----------
    function : callable
        A module-level function (it is sent to other processes by name), pure: its result
        depends on its task alone.
    tasks : sequence
        Picklable; each carries what its chunk needs (its inputs, its seed).
    workers : int, optional
        Local processes (1: this process).
    scheduler : str, optional
        A Dask scheduler's address (``tcp://host:8786``): run there instead.
    progress : callable, optional
        ``progress(done, total)`` as chunks finish.

    Returns
    -------
    list
        The results in the order of ``tasks``.

    Raises
    ------
    ChunkError
        A chunk failed twice.
    InputError
        --scheduler without the extra, or a scheduler that cannot be reached.
    CablebotError
        As ``function`` raises it (the same in any process: not run again).
    """
    if scheduler is not None:
        return _on_cluster(function, list(tasks), scheduler, progress)
    if workers <= 1 or len(tasks) <= 1:
        results = []
        for i, task in enumerate(tasks):
            results.append(function(task))
            if progress is not None:
                progress(i + 1, len(tasks))
        return results
    return _in_pool(function, list(tasks), workers, progress)


def _failed(index: int, errors: list[BaseException]) -> ChunkError:
    said = "; ".join(f"{type(e).__name__}: {e}" for e in errors)
    return ChunkError(f"chunk {index} failed {len(errors)} times ({said}): no result written")


def _in_pool(function, tasks: list, workers: int, progress) -> list:
    """A local pool of spawned processes (spawn: the same on Linux, macOS and Windows).

    No more chunks are handed out than there are workers. A lost worker breaks the pool and
    every chunk handed out with it, which cannot be told apart: each is charged an attempt and
    runs again alone in the next pool, so that a second loss is surely its own.
    """
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    results: dict[int, object] = {}
    errors: dict[int, list[BaseException]] = {i: [] for i in range(len(tasks))}
    waiting = list(range(len(tasks)))
    context = multiprocessing.get_context("spawn")
    while waiting:
        with ProcessPoolExecutor(max_workers=min(workers, len(waiting)), mp_context=context) as pool:
            running: dict = {}
            broken = alone = False
            try:
                while (waiting and not broken) or running:
                    while waiting and not broken and len(running) < workers and not (running and alone):
                        # a chunk already in a broken pool runs alone: a second loss is its own
                        if errors[waiting[0]] and running:
                            break
                        i = waiting.pop(0)
                        alone = bool(errors[i])
                        running[pool.submit(function, tasks[i])] = i
                    done, _ = wait(list(running), return_when=FIRST_COMPLETED)
                    for future in done:
                        i = running.pop(future)
                        try:
                            results[i] = future.result()
                        except CablebotError:
                            raise
                        except Exception as e:  # a lost worker (BrokenProcessPool) or a failure inside
                            errors[i].append(e)
                            if len(errors[i]) >= ATTEMPTS:
                                raise _failed(i, errors[i]) from None
                            waiting.append(i)
                            broken = broken or type(e).__name__ == "BrokenProcessPool"
                            continue
                        if progress is not None:
                            progress(len(results), len(tasks))
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
        waiting.sort()  # a broken pool is replaced by a new one
    return [results[i] for i in range(len(tasks))]


def _on_cluster(function, tasks: list, address: str, progress) -> list:
    """A Dask distributed cluster: every chunk a task, run again once if it fails."""
    if cluster_missing():
        raise InputError(
            f"scheduler needs Dask's distributed scheduler, which is not installed: pip install '{CLUSTER_EXTRA}'",
            field="scheduler",
            mentions=("scheduler",),
        )
    from distributed import Client

    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise InputError(f"cannot reach a Dask scheduler at {address!r}: {e}", field="scheduler") from None
    run = uuid.uuid4().hex[:12]
    try:

        def submit(i: int, attempt: int):
            return client.submit(function, tasks[i], key=f"cablebot-{run}-{i}-{attempt}", pure=False)

        futures = [submit(i, 0) for i in range(len(tasks))]  # all at once: the cluster runs them together
        results = []
        for i, future in enumerate(futures):
            errors: list[BaseException] = []
            while True:
                try:
                    results.append(future.result())
                    break
                except CablebotError:
                    raise
                except Exception as e:  # a worker lost (KilledWorker) or a failure inside
                    errors.append(e)
                    if len(errors) >= ATTEMPTS:
                        raise _failed(i, errors) from None
                    future = submit(i, len(errors))
            if progress is not None:
                progress(i + 1, len(tasks))
        return results
    finally:
        client.close()
