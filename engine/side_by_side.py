"""Independent parts of a diagram run side by side, one thread each, on the compiled backend.

A compiled loop runs without the GIL (it is called through ctypes, which releases it), so
the parts of a diagram that exchange no signal (:mod:`blocksim.parts`) can use as many
cores as there are parts: the three cars of thesis case 3 run in about the time of one
and a half on two cores instead of three. Each part is compiled (or loaded from the disk
cache; parts of one structure share their loop) before any starts, then each runs its own
chunks of ticks (:func:`blocksim.solvers.fixed.run_fixed`) in a thread.

The rows of the parts are joined by :class:`Join`: a part's rows wait until every part
has computed the same rows, then go to the run's sink as rows of the whole diagram (its
columns in its order). Each part has its share of the run's chunk budget for its chunks,
and waits when it holds more than that share of rows that not every part has reached, so
the memory stays within about twice the budget. When a part fails (a
non-finite value, a kernel that raised) or the user interrupts, every part stops at its
next chunk; the rows that all parts computed are kept and the failure is reported as the
whole run's.

When it applies (:func:`parts_to_run`): a fixed-step run of the compiled backend of at
least :data:`MIN_STEPS` base steps, no Python-stepped blocks (FMUs), two or more parts,
and more than one thread allowed (``$BLOCKSIM_THREADS``, default: the cores this process
may use; 1 runs every diagram as one loop).
"""

from __future__ import annotations

import os
import threading
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import BlocksimError, SimulationError
from .parts import plan_parts
from .plan import Plan
from .recorder import Sink
from .solvers import Tableau
from .solvers.fixed import run_fixed
from .stepped import SteppedRun

#: base steps from which a diagram's independent parts run side by side (a thread per
#: part costs little, but each part of a new structure compiles a loop of its own)
MIN_STEPS = 100_000


def thread_limit() -> int:
    """Threads a run may use: ``$BLOCKSIM_THREADS``, else the cores of this process."""
    value = os.environ.get("BLOCKSIM_THREADS", "")
    if value:
        if not value.isdigit() or int(value) < 1:
            raise BlocksimError(f"BLOCKSIM_THREADS={value!r} is not a number of threads "
                                "(1 or more; 1 runs every diagram as one loop)")
        return int(value)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on this platform
        return os.cpu_count() or 1


def parts_to_run(p: Plan, tab: Tableau | None) -> list[Plan] | None:
    """The part plans to run side by side for plan ``p`` (None: run it whole)."""
    if tab is None or p.n_steps < MIN_STEPS or SteppedRun.needed(p) or thread_limit() < 2:
        return None
    return plan_parts(p)


class _Stopped(Exception):
    """Raised in a part's thread to end its run early (another part failed, Ctrl-C)."""


class Join:
    """Joins the log rows of the parts into rows of the whole diagram for ``sink``.

    ``columns[i]``: where part i's log columns go among the whole diagram's.
    """

    def __init__(self, sink: Sink, columns: list[np.ndarray], n_columns: int,
                 ahead_rows: list[int]):
        self.sink = sink
        self.columns = columns
        self.n_columns = n_columns
        self.ahead = ahead_rows
        self.pending: list[deque[tuple[np.ndarray, np.ndarray]]] = [deque() for _ in columns]
        self.received = [0] * len(columns)
        self.joined = 0  # rows given to the sink
        self.stopped = False
        self.cond = threading.Condition()

    def part_sink(self, i: int) -> Sink:
        return _PartSink(self, i)

    def put(self, i: int, t: np.ndarray, d: np.ndarray) -> None:
        with self.cond:
            if t.shape[0]:
                self.pending[i].append((t.copy(), d.copy()))
                self.received[i] += t.shape[0]
                self._flush()
            while (not self.stopped
                   and self.received[i] - self.joined > self.ahead[i]):
                self.cond.wait()

    def stop(self) -> None:
        with self.cond:
            self.stopped = True
            self.cond.notify_all()

    def _take(self, i: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The next ``n`` rows of part i (splitting its first pending chunk if needed)."""
        q = self.pending[i]
        ts, ds = [], []
        while n:
            t, d = q[0]
            if t.shape[0] <= n:
                q.popleft()
            else:
                q[0] = (t[n:], d[n:])
                t, d = t[:n], d[:n]
            ts.append(t)
            ds.append(d)
            n -= t.shape[0]
        return np.concatenate(ts), np.concatenate(ds)

    def _flush(self) -> None:
        n = min(self.received) - self.joined
        if n <= 0:
            return
        out = np.empty((n, self.n_columns))
        for i, cols in enumerate(self.columns):
            t, out[:, cols] = self._take(i, n)  # the same times in every part
        self.sink.write(t, out)
        self.joined += n
        self.cond.notify_all()


class _PartSink(Sink):
    """Part i's rows, handed to the join."""

    def __init__(self, join: Join, i: int):
        self.join, self.i = join, i

    def write(self, t: np.ndarray, d: np.ndarray) -> None:
        self.join.put(self.i, t, d)


def run_parts(runners: list[Any], plans: list[Plan], whole: Plan, tab: Tableau, sink: Sink,
              progress: Callable[[int], None] | None, chunk_budget: int) -> int:
    """Run the parts' compiled ``runners`` side by side, their rows joined into ``sink``.

    Returns the chunks of the longest part. Raises the first part's failure
    (:class:`SimulationError`), or KeyboardInterrupt when interrupted, after every part
    stopped; the rows all parts computed are in ``sink``.
    """
    place = {c: j for j, c in enumerate(whole.log_columns)}
    columns = [np.array([place[c] for c in q.log_columns], dtype=np.int64) for q in plans]
    budget = max(1, chunk_budget // len(plans))  # each part's share of the memory budget
    ahead = [max(1, budget // (8 * (1 + q.log_idx.size))) for q in plans]
    join = Join(sink, columns, len(whole.log_columns), ahead)
    done = [0] * len(plans)
    chunks = [0] * len(plans)
    errors: list[BaseException | None] = [None] * len(plans)
    lock = threading.Lock()

    def tick(i: int, k: int) -> None:
        if join.stopped:
            raise _Stopped
        if progress is not None:
            with lock:
                done[i] = k
                progress(min(done))

    def work(i: int) -> None:
        try:
            chunks[i] = run_fixed(runners[i], tab, join.part_sink(i),
                                  lambda k: tick(i, k), chunk_budget=budget)
        except _Stopped:
            pass
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            errors[i] = exc
            join.stop()

    threads = [threading.Thread(target=work, args=(i,), name=f"blocksim part {i}",
                                daemon=True) for i in range(len(plans))]
    for th in threads:
        th.start()
    try:
        for th in threads:
            while th.is_alive():
                th.join(0.1)
    except KeyboardInterrupt:
        join.stop()
        for th in threads:
            th.join()
        raise
    failures = [e for e in errors if e is not None]
    if failures:
        simulation = [e for e in failures if isinstance(e, SimulationError)]
        if simulation and len(simulation) == len(failures):
            raise min(simulation, key=lambda e: e.t if e.t is not None else np.inf)
        raise next(e for e in failures if not isinstance(e, SimulationError))
    return max(chunks)
