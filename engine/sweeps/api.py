"""``blocksim.sweep``: a sweep file → a table of parameters and metrics, one row per run.

The sweep is checked first (the file, the diagram with the base overrides, the varied
names and the logged signals: a mistake there stops the sweep before any run, saying
where); then its runs are cut into batches, the batches not yet in the output folder
run on the chosen executor (:mod:`.executors`) and each is written when it finishes
(:mod:`.store`), under a progress bar over runs with the rate and the time left.
"""

from __future__ import annotations

import logging
import math
import sys
import uuid
from pathlib import Path
from typing import Any

from ..errors import Diagnostic, DiagramError, Location
from . import executors
from .spec import Sweep, load_sweep
from .store import FolderStore, Store
from .worker import Job, Settings, load_run, log_interval

log = logging.getLogger("blocksim")


def check(sw: Sweep) -> float:
    """Load the diagram as the first run would and check every varied name and logged
    signal against it; returns the log interval (s). Raises DiagramError (file:line)."""
    from ..plan import resolve_signal

    settings = settings_of(sw)
    checked = load_run(settings, dict(sw.spec.base))
    model = checked.model
    errors: list[Diagnostic] = []
    where = Location(sw.file)
    for name in sw.columns:
        if name in sw.spec.labels or _known(name, model):
            continue
        errors.append(Diagnostic(f"'{name}' is neither a parameter of the diagram nor "
                                 "`block.param` / `block.type` of one of its blocks "
                                 f"(parameters: {', '.join(sorted(model.parameters))})",
                                 Location(sw.file, sw.lines.get(name))))
    for signal in sw.signals():
        try:
            resolve_signal(checked, signal.split("[")[0])
        except DiagramError as exc:
            errors.append(Diagnostic(exc.diagnostics[0].message, where))
    if errors:
        raise DiagramError(errors)
    interval = log_interval(checked, sw.spec.t_end)
    if sw.spec.keep is not None:
        from .metrics import stride

        stride(sw.spec.keep, interval)
    _compile(checked, sw)
    return interval


def _compile(checked: Any, sw: Sweep) -> None:
    """Compile (or load) the diagram's loop here, once, into the disk cache the workers
    load it from (else every worker of a cold cache would compile it at once)."""
    from ..driver import check_backend, logged_notice
    from ..plan import plan_for

    if check_backend(sw.spec.backend) == "python":
        return
    from ..backends.numba import CompileFailed, NotCompilable, prepare

    p = plan_for(checked, sw.spec.t_end)
    try:
        p.runners.append(prepare(p, checked.model.solver.method, logged_notice(checked)))
    except (NotCompilable, CompileFailed):
        pass  # each run says so (auto: the python backend; numba: a failed run)


def _known(name: str, model: Any) -> bool:
    """A diagram parameter, a flat block's parameter or type, or a name inside a
    subsystem instance (checked there when the run loads)."""
    if "." not in name:
        return name in model.parameters
    block, _, param = name.rpartition(".")
    if block in model.blocks:
        return param == "type" or param in type(model.blocks[block]).Params.model_fields
    head = name.split(".")[0]
    return any(b.startswith(head + ".") for b in model.blocks)


def settings_of(sw: Sweep) -> Settings:
    spec = sw.spec
    return Settings(diagram=sw.diagram, t_end=spec.t_end, solver=dict(spec.solver),
                    backend=spec.backend, log_interval=spec.log_interval,
                    signals=tuple(s for s in sw.signals()), metrics=dict(spec.metrics),
                    keep=spec.keep, batched=spec.batched, token=uuid.uuid4().hex)


def batches(sw: Sweep, size: int, settings: Settings) -> list[Job]:
    n = len(sw.runs)
    return [Job(b, settings, tuple((i, sw.overrides(i)) for i in range(b * size,
                                                                          min(n, (b + 1) * size))))
            for b in range(math.ceil(n / size))]


def default_batch_size(n_runs: int, workers: int, batched: bool) -> int:
    """Several batches per worker (balance, progress), at most 64 runs a batch; a
    compiled batch takes more runs (its gain grows with them)."""
    per = 2 if batched else 8
    return max(1, min(256 if batched else 64, math.ceil(n_runs / (per * max(1, workers)))))


def sweep(source: str | Path | dict[str, Any] | Sweep, out: str | Path | None = None,
          jobs: int | None = None, dask: str | None = None, client: Any = None,
          batched: bool | None = None, batch_size: int | None = None,
          progress: bool | None = None, fresh: bool = False, traces: bool = False) -> Any:
    """Run a sweep; return its table (a pandas DataFrame, one row per run, in run order).

    ``source``: a sweep file, or its content as a dict. ``out``: the output folder (one
    Parquet file per batch, ``results.parquet`` at the end; an interrupted sweep run
    again with the same folder skips the batches it finished; default: none, the
    results stay in memory). ``jobs``: processes of the local pool (default one per core; 1 runs in
    this process). ``dask``: a scheduler address, or ``"local"`` for a LocalCluster of
    ``jobs`` workers; ``client``: an existing ``distributed.Client``. ``batched``: run a
    batch's variants in one compiled call (default: the sweep file's ``batched:``).
    ``traces``: also return the kept traces as an xarray Dataset: ``(table, dataset)``.

    The table's columns: ``run``, the varied names, the metrics, ``status`` (ok or
    failed), ``error`` (why a run failed), ``wall_s`` and ``cpu_s`` (its wall and CPU
    time in its process, s; in a compiled batch the batch's share per variant).
    """
    sw = source if isinstance(source, Sweep) else load_sweep(source)
    if batched is not None:
        sw.spec = sw.spec.model_copy(update={"batched": batched})
    check(sw)
    settings = settings_of(sw)
    executor = executors.choose(jobs, dask, client)
    store = FolderStore(out, sw) if out is not None else Store(sw)
    store.open(fresh)
    size = batch_size or sw.spec.batch_size or default_batch_size(
        len(sw.runs), executor.workers, settings.batched)
    all_jobs = batches(sw, size, settings)
    done = store.done()
    todo = [j for j in all_jobs if j.index not in done]
    n_done = sum(len(j.runs) for j in all_jobs if j.index in done)
    _run(executor, todo, store, len(sw.runs), n_done, progress)
    table = store.table()
    failed = int((table["status"] != "ok").sum()) if len(table) else 0
    if failed:
        log.warning("%d of %d runs failed (their errors are in the table's `error` "
                    "column)", failed, len(table))
    return (table, store.traces(table)) if traces else table


def _run(executor: Any, jobs: list[Job], store: Store, total: int, n_done: int,
         progress: bool | None) -> None:
    show = sys.stderr.isatty() if progress is None else progress
    bar = _bar(total, n_done, executor.name) if show else None
    counted = [0]  # runs the bar was told of one by one (serial) in the current batch

    def on_run() -> None:
        counted[0] += 1
        if bar is not None:
            bar.update(1)

    try:
        for outcome in executor.map(jobs, on_run):
            store.write(outcome)
            if bar is not None:  # other processes: the batch at once
                bar.update(len(outcome.rows) - counted[0])
            counted[0] = 0
    finally:
        if bar is not None:
            bar.close()


def _bar(total: int, n_done: int, name: str) -> Any:
    """A tqdm bar over runs: count, rate, time left (only when shown: a tqdm object
    starts a monitor thread even when disabled)."""
    from tqdm import tqdm

    return tqdm(total=total, initial=n_done, unit="run", desc=f"sweep ({name})",
                smoothing=0.1)
