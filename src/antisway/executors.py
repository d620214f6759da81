"""Where batched work runs: in this process, on every core of this machine, or on Dask.

Every long computation of antisway (the boundary sweep, the calibration, the Monte Carlo
study, the design-space sweep) is split into chunks, each one vectorised batch, and hands
them to an :class:`Executor`:

* ``local``: in this process, one chunk after another (the default);
* ``processes``: a pool of worker processes on this machine (all cores by default);
* ``dask``: a ``dask.distributed`` client, either of an existing cluster
  (``scheduler="tcp://HOST:PORT"``) or of a ``LocalCluster`` it starts with ``workers``
  worker processes.

Results come back in the chunks' order, whatever order they finish in. A chunk's result
depends only on the chunk (its random draws are seeded by its items' indices, see
:func:`sample_rng`), so every executor, worker count and chunk size gives the same bits.
Dask is an optional extra (``pip install 'antisway[dask]'``), imported only here, and only
when a Dask executor is made.
"""
from __future__ import annotations

import abc
import multiprocessing
import os
import sys
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from typing import Callable, Iterable, Iterator, Sequence

import numpy as np

from ._validate import count

__all__ = ["KINDS", "sample_rng", "Executor", "LocalExecutor", "ProcessExecutor", "DaskExecutor",
           "make_executor", "chunks", "run_all"]

#: The executor kinds, for the command line.
KINDS = ("auto", "local", "processes", "dask")


def sample_rng(seed: int, index: int) -> np.random.Generator:
    """The random generator of one sample, independent of how the work is split.

    Parameters
    ----------
    seed : int
        The study's seed, >= 0.
    index : int
        The sample's index in the whole study, >= 0.

    Returns
    -------
    numpy.random.Generator
        Seeded by ``SeedSequence(seed, spawn_key=(index,))``, the sequence
        ``SeedSequence(seed).spawn(n)[index]`` would give.
    """
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(index),)))


class Executor(abc.ABC):
    """Runs ``fn(task)`` for every task of a list and returns the results in order.

    Subclasses provide :meth:`imap_unordered`; use an executor as a context manager so
    its workers are released.
    """

    kind = "local"
    workers = 1

    @abc.abstractmethod
    def imap_unordered(self, fn: Callable, tasks: Sequence) -> Iterator[tuple[int, object]]:
        """``(index, fn(tasks[index]))`` pairs, in the order they finish.

        Parameters
        ----------
        fn : callable
            A module-level function (it is pickled for workers).
        tasks : sequence
            Its arguments, one per chunk (picklable).

        Yields
        ------
        tuple of (int, object)
        """

    def map(self, fn: Callable, tasks: Sequence, progress: Callable | None = None) -> list:
        """``[fn(t) for t in tasks]``, run by this executor.

        Parameters
        ----------
        fn : callable
            A module-level function.
        tasks : sequence
            Its arguments, one per chunk.
        progress : callable, optional
            ``progress(done, total)`` after each finished chunk.

        Returns
        -------
        list
            The results in the order of ``tasks``.
        """
        tasks = list(tasks)
        results = [None] * len(tasks)
        for done, (i, result) in enumerate(self.imap_unordered(fn, tasks), start=1):
            results[i] = result
            if progress is not None:
                progress(done, len(tasks))
        return results

    def submit(self, fn, *args):
        """Run ``fn(*args)`` where the chunks run, without waiting.

        Returns
        -------
        Future
            ``result()`` waits for it (and raises what it raised). This process: run now.
        """
        future = Future()
        try:
            future.set_result(fn(*args))
        except Exception as err:  # handed to result(), as a pool's future would
            future.set_exception(err)
        return future

    def close(self) -> None:
        """Release the workers."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def describe(self) -> str:
        """One line for reports: the kind and the number of workers."""
        return f"{self.kind} ({self.workers} worker{'s' if self.workers != 1 else ''})"


class LocalExecutor(Executor):
    """Every chunk in this process, in order."""

    def imap_unordered(self, fn, tasks):
        for i, task in enumerate(tasks):
            yield i, fn(task)


class ProcessExecutor(Executor):
    """A pool of worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Number of processes, >= 1 (default: the cores this process may use).

    Notes
    -----
    Workers are started with ``spawn`` (a fresh interpreter each): the compiled kernel's
    thread pool does not survive a ``fork``.
    """

    kind = "processes"

    def __init__(self, workers: int | None = None):


        self.workers = count("workers", workers if workers is not None else _cores(), 1, 1024)
        self._pool = ProcessPoolExecutor(self.workers,
                                         mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_worker_start, initargs=(os.getpid(),))

    def submit(self, fn, *args):
        return self._pool.submit(fn, *args)

    def imap_unordered(self, fn, tasks):

        futures = {self._pool.submit(fn, task): i for i, task in enumerate(tasks)}
        try:
            for future in as_completed(futures):
                yield futures[future], future.result()
        finally:
            for future in futures:
                future.cancel()

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """Chunks as tasks of a ``dask.distributed`` cluster.

    Parameters
    ----------
    scheduler : str, optional
        Address of an existing scheduler, ``tcp://HOST:PORT``.
    workers : int, optional
        Without ``scheduler``: start a ``LocalCluster`` of this many single-threaded
        worker processes (default: the cores of this machine).

    Raises
    ------
    ValueError
        Dask is not installed (``pip install 'antisway[dask]'``), or the scheduler cannot
        be reached.
    """

    kind = "dask"

    def __init__(self, scheduler: str | None = None, workers: int | None = None):
        try:
            from dask.distributed import (  # dask: optional extra, loaded only for this executor
                Client,
                LocalCluster,
            )
        except ImportError:
            raise ValueError("the dask executor needs Dask: pip install 'antisway[dask]'") from None

        self._cluster = None
        if scheduler is not None:
            if not (isinstance(scheduler, str) and scheduler.startswith(("tcp://", "tls://"))):
                raise ValueError(f"scheduler must be an address tcp://HOST:PORT (got {scheduler!r})")
            try:
                self._client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as err:
                raise ValueError(f"cannot reach the Dask scheduler {scheduler}: {err}") from None
            self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))
        else:
            n = count("workers", workers if workers is not None else _cores(), 1, 1024)
            self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                         dashboard_address=None, silence_logs=40)
            self._client = Client(self._cluster)
            self.workers = n

    def imap_unordered(self, fn, tasks):
        from dask.distributed import as_completed  # dask: optional extra

        futures = self._client.map(fn, list(tasks), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for future in as_completed(futures):
                yield index[future.key], future.result()
        finally:
            self._client.cancel(futures)

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str = "local", workers: int | None = None,
                  scheduler: str | None = None) -> Executor:
    """An executor by name.

    Parameters
    ----------
    kind : {"auto", "local", "processes", "dask"}
        ``auto``: a process pool when this process may use more than one core, else this
        process.
    workers : int, optional
        Worker processes for ``processes`` and a local Dask cluster.
    scheduler : str, optional
        A Dask scheduler address (implies ``kind="dask"``).

    Returns
    -------
    Executor

    Raises
    ------
    ValueError
        An unknown kind, or a bad worker count or address.
    """
    if scheduler is not None:
        kind = "dask"
    if kind == "auto":  # the cores this process may use: a pool when there is more than one
        kind = "processes" if (workers or _cores()) > 1 else "local"
    if kind == "local":
        return LocalExecutor()
    if kind == "processes":
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(scheduler, workers)
    raise ValueError(f"executor must be one of {', '.join(KINDS)} (got {kind!r})")


def chunks(n: int, size: int) -> list[range]:
    """``range(0, n)`` cut into consecutive pieces of at most ``size``.

    Parameters
    ----------
    n : int
        Number of items.
    size : int
        Items per chunk, >= 1.

    Returns
    -------
    list of range
    """
    return [range(i, min(n, i + size)) for i in range(0, n, size)]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _single_threaded():
    # one process per core: the kernel's parallel loops would only oversubscribe them

    os.environ["NUMBA_NUM_THREADS"] = "1"
    if "numba" in sys.modules:
        sys.modules["numba"].set_num_threads(1)


#: How often a worker checks that the process that started it is alive, s.
PARENT_POLL = 0.5


def _worker_start(parent: int):
    """A pool worker's start: single-threaded kernels, and an exit when its parent dies (a
    ``kill -9`` of the parent would otherwise leave it blocked on the pool's pipe)."""
    _single_threaded()
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True,
                     name="antisway-parent-watch").start()


def _exit_with_parent(parent: int):
    while os.getppid() == parent:
        time.sleep(PARENT_POLL)
    os._exit(1)


def run_all(fn: Callable, tasks: Iterable, executor: Executor | None = None,
            progress: Callable | None = None) -> list:
    """``executor.map(fn, tasks, progress)``, in this process when ``executor`` is None.

    Parameters
    ----------
    fn : callable
    tasks : iterable
    executor : Executor, optional
    progress : callable, optional

    Returns
    -------
    list
    """
    return (executor or LocalExecutor()).map(fn, list(tasks), progress)
