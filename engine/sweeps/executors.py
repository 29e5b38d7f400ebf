"""Where a sweep's batches run: this process, a local process pool, or a Dask cluster.

Every executor runs the same task, :func:`.worker.run_job`, on the same batches, so the
results are the same bit for bit; each yields a batch's :class:`~.worker.Outcome` as it
finishes (the caller writes it at once).

- :class:`Serial` — in this process (``-j 1``), the progress bar counts every run;
  the diagram it loads for the sweep (:mod:`.reuse`) is dropped at the end;
- :class:`Pool` — ``concurrent.futures.ProcessPoolExecutor`` of ``jobs`` processes
  started with ``spawn`` (a fresh interpreter: no state of this process's compiler or
  threads is forked) and kept for later sweeps of this process; each compiles or loads
  the diagram's loop once, from the numba disk cache its first run fills, and loads the
  diagram once per sweep (:mod:`.reuse`);
- :class:`Dask` — a ``dask.distributed`` cluster: ``address`` of a running scheduler, or
  ``"local"`` for a :class:`distributed.LocalCluster` of ``jobs`` worker processes on
  this machine. The workers need blocksim installed and see the diagram's files under the
  same paths; ``$BLOCKSIM_CACHE_DIR`` on a shared folder lets them share compiled code.
"""

from __future__ import annotations

import atexit
import multiprocessing
import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from ..errors import BlocksimError
from . import reuse
from .worker import Job, Outcome, run_job

OnRun = Callable[[], None]


class Serial:
    name = "serial"
    workers = 1

    def map(self, jobs: list[Job], on_run: OnRun) -> Iterator[Outcome]:
        try:
            for job in jobs:
                yield run_job(job, on_run)
        finally:
            reuse.forget()  # the diagram this process loaded for the sweep


_POOLS: dict[int, ProcessPoolExecutor] = {}


def process_pool(workers: int) -> ProcessPoolExecutor:
    """This process's pool of ``workers`` processes, started on first use and kept: a
    later sweep (a notebook, a benchmark) finds its workers started, with the loops they
    compiled or loaded still in memory."""
    pool = _POOLS.get(workers)
    if pool is None or getattr(pool, "_broken", False):  # a worker died since
        _POOLS.pop(workers, None)
        pool = _POOLS[workers] = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_worker_start, initargs=(os.getpid(),))
    return pool


def _worker_start(parent: int) -> None:
    """In a pool worker: one thread per run (the pool already fills the cores; the parts
    of a diagram would otherwise run side by side in each worker, engine/side_by_side.py),
    and exit when the sweep's process is gone (killed, crashed), instead of waiting for
    tasks that never come."""
    import threading
    import time

    os.environ.setdefault("BLOCKSIM_THREADS", "1")

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="blocksim-parent-watch").start()


def shutdown_pools() -> None:
    """Stop the kept pools (also done at exit)."""
    while _POOLS:
        _POOLS.popitem()[1].shutdown(cancel_futures=True)


atexit.register(shutdown_pools)


class Pool:
    name = "pool"

    def __init__(self, jobs: int | None = None):
        self.workers = jobs or os.cpu_count() or 1

    def map(self, jobs: list[Job], on_run: OnRun) -> Iterator[Outcome]:
        pool = process_pool(self.workers)
        pending: set[Any] = set()
        try:
            pending = {pool.submit(run_job, job) for job in jobs}
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    yield fut.result()
        except (BrokenProcessPool, KeyboardInterrupt) as exc:
            # a worker died (killed, out of memory) or Ctrl-C (which a terminal sends to
            # the workers too): the next sweep starts a new pool
            _POOLS.pop(self.workers, None)
            pool.shutdown(wait=False, cancel_futures=True)
            if isinstance(exc, KeyboardInterrupt):
                raise
            raise BlocksimError("a worker process of the pool died (killed, or out of "
                                "memory?): the batches finished so far are written; run "
                                "the sweep again to resume") from None
        finally:
            for fut in pending:
                fut.cancel()


def dask_client(address: str, workers: int | None) -> tuple[Any, Any]:
    """A ``distributed.Client`` for ``address`` (``"local"``: a new LocalCluster), and
    the cluster this call started (None when it connected to a running one)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise BlocksimError("--dask needs dask.distributed: pip install "
                            "'blocksim[dask]'") from None
    if address == "local":
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                               threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(address, timeout="10s"), None
    except OSError as exc:
        raise BlocksimError(f"cannot reach the Dask scheduler at {address}: {exc} "
                            "(start one with `dask scheduler`, and workers with "
                            f"`dask worker {address}`)") from None


class Dask:
    name = "dask"

    def __init__(self, address: str = "local", jobs: int | None = None,
                 client: Any = None):
        self.address = address
        self.jobs = jobs
        self.client = client
        self.workers = jobs or 1

    def map(self, jobs: list[Job], on_run: OnRun) -> Iterator[Outcome]:
        from distributed import as_completed

        client, cluster = ((self.client, None) if self.client is not None
                           else dask_client(self.address, self.jobs))
        try:
            self.workers = max(1, len(client.scheduler_info().get("workers", {})))
            futures = [client.submit(run_job, job, pure=False) for job in jobs]
            try:
                for fut in as_completed(futures):
                    yield fut.result()
                    fut.release()
            finally:
                client.cancel(futures)
        finally:
            if self.client is None:
                client.close()
                if cluster is not None:
                    cluster.close()


def choose(jobs: int | None, dask: str | None, client: Any = None) -> Serial | Pool | Dask:
    """The executor of ``-j``/``--dask``: Dask when asked, serial for ``-j 1``, else a
    local pool of ``jobs`` processes (default: one per core)."""
    if client is not None or dask:
        return Dask(dask or "local", jobs, client)
    if jobs is not None and jobs < 1:
        raise BlocksimError(f"-j takes a number of processes >= 1, got {jobs}")
    if jobs == 1 or (jobs is None and (os.cpu_count() or 1) == 1):
        return Serial()
    return Pool(jobs)
