"""Sweeps: runs per second of a 200-variant sweep four ways, in one process run.

Small diagram: W2 N = 10 (tests/benchmarks, Euler at 1e-4 s), ``t_end`` 1 s by default,
200 Latin-hypercube variants of ``g3.k`` and ``int.x0``; metrics: final value and
integral of ``int.y``.

1. serial — ``blocksim.run(diagram, overrides=…)`` in a loop, the metrics computed from
   each result (what a hand-written sweep does);
2. ``blocksim.sweep(…, jobs=1)`` in this process, and the local pool —
   ``blocksim.sweep(…, jobs=N)``: N spawned processes; a sweep's process loads the
   diagram once and runs its later runs as parameter changes of the loaded one
   (engine/sweeps/reuse.py), so the pool's gain over the serial loop is that and its
   processes (printed: the pool over ``-j 1``, its parallel speed-up alone);
3. batched — ``blocksim.sweep(…, batched=True)``: the variants of a batch in one
   compiled call (numba ``prange`` over them; also with one numba thread);
4. Dask — ``blocksim.sweep(…, client=…)`` on a ``distributed.LocalCluster`` of N workers.

The pool and the cluster are started (and their workers load the diagram's compiled
loop) by a warm-up sweep first, whose time is printed as "start"; the rates are those of
the timed sweep after it. Also: the Dask overhead per task (empty tasks, and the extra
wall time of the Dask sweep over the pool's per task), and the per-variant cost of a
batch against a separate run for a large diagram (thesis case 4, both cars, 4 detailed
drives, ``--large-t-end`` s).

    python tests/benchmarks/bench_sweep.py [--runs 200] [--t-end 1] [-j 2] [--large 8]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _bench_common import table, timed, w2_diagram  # noqa: E402

import blocksim  # noqa: E402
from blocksim.sweeps import executors, load_sweep, metrics  # noqa: E402
from blocksim.sweeps.spec import Metric  # noqa: E402

CASE4 = Path(__file__).parents[2] / "diagrams" / "thesis" / "case4_slip_control.yaml"


def small_sweep(n: int, t_end: float) -> dict:
    return {"blocksim": 1, "diagram": w2_diagram(10, t_end), "backend": "numba",
            "vary": [{"sample": {"method": "lhs", "n": n, "seed": 1,
                                 "ranges": {"g3.k": [0.5, 1.5], "int.x0": [0.5, 2.0]}}}],
            "metrics": {"y_end": {"signal": "int.y", "kind": "final"},
                        "y_int": {"signal": "int.y", "kind": "integral"}}}


def serial_loop(sw) -> tuple[float, float]:
    """Wall and CPU seconds of a plain loop of blocksim.run over the sweep's runs."""
    m_end = Metric(signal="int.y", kind="final")
    m_int = Metric(signal="int.y", kind="integral")
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(len(sw.runs)):
        res = blocksim.run(sw.diagram, overrides=sw.overrides(i), backend="numba")
        metrics.compute(m_end, res), metrics.compute(m_int, res)
    return time.perf_counter() - t0, time.process_time() - c0


def timed_sweep(spec, **kw) -> tuple[float, float]:
    """Wall seconds of a sweep and the CPU seconds its runs took (in their processes)."""
    t0 = time.perf_counter()
    table_ = blocksim.sweep(spec, progress=False, **kw)
    dt = time.perf_counter() - t0
    assert (table_["status"] == "ok").all(), table_["error"].unique()
    return dt, float(table_["cpu_s"].sum())


def dask_task_overhead(client, n: int = 200) -> float:
    """Round trip of an empty task (submit → result back), s per task, n in flight."""
    t0 = time.perf_counter()
    futures = [client.submit(int, i, pure=False) for i in range(n)]
    client.gather(futures)
    return (time.perf_counter() - t0) / n


def large(n: int, t_end: float) -> tuple[float, float]:
    """Case 4: s per separate run (load + run) and s per variant of one batch."""
    spec = {"blocksim": 1, "diagram": str(CASE4), "backend": "numba", "t_end": t_end,
            "vary": [{"grid": {"request.value": [80.0 + 4.0 * i for i in range(n)]}}],
            "metrics": {"v": {"signal": "controlled.v", "kind": "final"}}}
    sw = load_sweep(spec)
    blocksim.run(sw.diagram, overrides=sw.overrides(0), t_end=t_end, backend="numba")  # warm
    t0 = time.perf_counter()
    for i in range(n):
        blocksim.run(sw.diagram, overrides=sw.overrides(i), t_end=t_end, backend="numba")
    separate = (time.perf_counter() - t0) / n
    batch = timed_sweep(spec, jobs=1, batched=True, batch_size=n)[0] / n
    return separate, batch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds; best of")
    ap.add_argument("--large", type=int, default=8, help="variants of the large diagram")
    ap.add_argument("--large-t-end", type=float, default=0.5)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    n, j = args.runs, args.jobs
    spec = small_sweep(n, args.t_end)
    sw = load_sweep(spec)
    print(f"{n} variants of W2 N=10, t_end {args.t_end:g} s; {os.cpu_count()} cores, load "
          f"average {os.getloadavg()[0]:.1f} at start")
    warm = small_sweep(2 * j, args.t_end)
    timed_sweep(warm, jobs=1)  # compile or load the loop here
    timed_sweep(warm, jobs=1, batched=True)  # and the batch kernel
    start = {"pool": timed_sweep(warm, jobs=j, batch_size=1)[0]}
    client = cluster = None
    if not args.no_dask:
        from distributed import Client, LocalCluster

        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=j, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        timed_sweep(warm, client=client, batch_size=1)
        start["dask"] = time.perf_counter() - t0
    import numba

    threads = numba.get_num_threads()

    def one_thread() -> tuple[float, float]:
        numba.set_num_threads(1)
        try:
            return timed_sweep(spec, jobs=1, batched=True, batch_size=n)
        finally:
            numba.set_num_threads(threads)

    ways = {
        "serial loop of blocksim.run": lambda: serial_loop(sw),
        "blocksim.sweep -j 1": lambda: timed_sweep(spec, jobs=1),
        f"local pool -j {j}": lambda: timed_sweep(spec, jobs=j),
        f"batched, one call, prange ({threads} threads)":
            lambda: timed_sweep(spec, jobs=1, batched=True, batch_size=n),
        "batched, one call, 1 thread": one_thread,
    }
    if client is not None:
        ways[f"Dask LocalCluster, {j} workers"] = lambda: timed_sweep(spec, client=client)
    best: dict[str, tuple[float, float]] = {}
    for _ in range(args.rounds):  # interleaved: a change of the machine's load hits all
        for name, fn in ways.items():
            wall, cpu = fn()
            if name not in best or wall < best[name][0]:
                best[name] = (wall, cpu)
    serial = best["serial loop of blocksim.run"][0]
    rows = []
    for name, (wall, cpu) in best.items():
        key = "pool" if name.startswith("local pool") else "dask" if "Dask" in name else ""
        rows.append([name, f"{start[key]:.1f} s" if key else "", f"{n / wall:.0f}",
                     f"{serial / wall:.2f}", f"{1e3 * cpu / n:.2f}"])
    print(f"best of {args.rounds} interleaved rounds; load average {os.getloadavg()[0]:.1f} "
          "at the end")
    print(table(rows, ["how", "start", "runs/s", "speed-up over serial",
                       "CPU ms per run"]))
    pool, one = best[f"local pool -j {j}"], best["blocksim.sweep -j 1"]
    print(f"local pool -j {j} over blocksim.sweep -j 1 (its processes alone): "
          f"{one[0] / pool[0]:.2f}x; CPU per run {1e3 * pool[1] / n:.2f} ms against "
          f"{1e3 * one[1] / n:.2f} ms")
    checked = blocksim.load(sw.diagram, sw.overrides(0))
    rerun = timed(lambda: blocksim.run(checked, backend="numba"))["median"]
    batched = best[f"batched, one call, prange ({threads} threads)"][0]
    batched1 = best["batched, one call, 1 thread"][0]
    print(f"separate run (load + run + metrics): {1e3 * serial / n:.2f} ms; per variant of "
          f"a batch: {1e3 * batched / n:.2f} ms = {batched / serial:.2f}x "
          f"(one thread: {1e3 * batched1 / n:.2f} ms = {batched1 / serial:.2f}x); for "
          f"reference, a repeated run of one loaded model, no parameter changed: "
          f"{1e3 * rerun:.2f} ms")
    if client is not None:
        dask = best[f"Dask LocalCluster, {j} workers"][0]
        tasks = len(range(0, n, _batch(n, j)))
        overhead = dask_task_overhead(client)
        print(f"Dask: {1e3 * overhead:.2f} ms per empty task (200 in flight); the Dask sweep "
              f"({tasks} tasks) took {1e3 * (dask - pool[0]) / tasks:+.1f} ms per task more "
              "than the pool")
        client.close()
        cluster.close()
    executors.shutdown_pools()
    if args.large:
        sep, per = large(args.large, args.large_t_end)
        print(f"large (thesis case 4, t_end {args.large_t_end:g} s, {args.large} variants): "
              f"separate run {sep:.2f} s, per variant of a batch {per:.2f} s = "
              f"{per / sep:.2f}x")


def _batch(n: int, j: int) -> int:
    from blocksim.sweeps.api import default_batch_size

    return default_batch_size(n, j, False)


if __name__ == "__main__":
    main()
