"""One batch of a sweep's runs, in whatever process runs it (this one, a pool worker, a
Dask worker): each run is a parameter change of one diagram, its metrics and traces.

A run on its own (:func:`run_one`) is ``blocksim.load(diagram, overrides)`` +
``blocksim.run``: the compiled loop of the diagram's structure is compiled or loaded
from the disk cache by the first run of a process and found in the process's compiler
for every later one (parameters are data, docs/compiled_backend.md), so a worker
compiles nothing per run. A process loads a sweep's diagram once and runs the sweep's
later runs as parameter changes of it (:mod:`.reuse`); a run that is not one loads on
its own. A run that fails — a bad parameter, a non-finite value, a block that raises —
is recorded with its error and the batch goes on.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import BlocksimError
from ..spec import LogSpec
from .spec import Keep, Metric


@dataclass(frozen=True)
class Settings:
    """What every run of a sweep shares (sent once with each batch)."""

    diagram: Path | dict[str, Any]
    t_end: float | None
    solver: dict[str, Any]
    backend: str | None
    log_interval: float | None
    signals: tuple[str, ...]
    metrics: dict[str, Metric]
    keep: Keep | None
    batched: bool = False
    token: str = ""  # one sweep call's: a process keeps its loaded diagram for it


@dataclass(frozen=True)
class Job:
    """A batch: ``runs`` are (run id, overrides) pairs."""

    index: int
    settings: Settings
    runs: tuple[tuple[int, dict[str, Any]], ...]


@dataclass
class Outcome:
    """The rows of a batch (one per run), its kept traces and what its process compiled."""

    index: int
    rows: list[dict[str, Any]]
    traces: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)


#: diagrams this process loaded for runs of sweeps (model, checks; the reuse test)
LOADS = [0]


def compiler_stats() -> dict[str, Any]:
    """This process's compile counts (units and loops compiled or loaded from disk) and
    the diagrams it loaded for runs."""
    from ..backends.numba import get_compiler

    s = get_compiler().stats
    return {"pid": os.getpid(), "units_compiled": s.units_compiled,
            "units_loaded": s.units_loaded, "loops_compiled": s.loops_compiled,
            "loops_loaded": s.loops_loaded, "diagram_loads": LOADS[0]}


def load_run(settings: Settings, overrides: dict[str, Any]) -> Any:
    """The checked model of one run, logging only the signals the sweep keeps."""
    from .. import api

    LOADS[0] += 1
    checked = api.load(settings.diagram, overrides, settings.solver or None)
    log = checked.model.log
    checked.model.log = LogSpec(interval=settings.log_interval or log.interval,
                                signals=list(settings.signals))
    return checked


def log_interval(checked: Any, t_end: float | None) -> float:
    from ..plan import plan_for

    p = plan_for(checked, t_end)
    return p.h * p.log_every


def row_of(settings: Settings, run: int, res: Any, interval: float, wall: float,
           cpu: float, traces: dict[int, tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """The table row of a run that finished (its metrics), its traces into ``traces``."""
    from . import metrics

    row: dict[str, Any] = {"run": run}
    for name, m in settings.metrics.items():
        row[name] = metrics.compute(m, res)
    if settings.keep is not None:
        traces[run] = metrics.traces(settings.keep, res, interval)
    row.update(status="ok", error="", wall_s=wall, cpu_s=cpu)
    return row


def failed_row(settings: Settings, run: int, exc: BaseException, wall: float, cpu: float
               ) -> dict[str, Any]:
    text = (str(exc) if isinstance(exc, BlocksimError)
            else f"internal error: {type(exc).__name__}: {exc}")
    return {"run": run, **{n: math.nan for n in settings.metrics},
            "status": "failed", "error": text, "wall_s": wall, "cpu_s": cpu}


def run_one(settings: Settings, run: int, overrides: dict[str, Any],
            traces: dict[int, tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """Load, run and measure one variant; a failure becomes a row saying why."""
    from .. import api

    t0, c0 = time.perf_counter(), time.process_time()
    try:
        checked = load_run(settings, overrides)
        res = api.run(checked, t_end=settings.t_end, backend=settings.backend)
        return row_of(settings, run, res, log_interval(checked, settings.t_end),
                      time.perf_counter() - t0, time.process_time() - c0, traces)
    except Exception as exc:  # recorded, the sweep goes on
        return failed_row(settings, run, exc, time.perf_counter() - t0,
                          time.process_time() - c0)


def run_job(job: Job, on_run: Callable[[], None] | None = None) -> Outcome:
    """Every run of a batch (the task a pool or Dask worker executes)."""
    import warnings

    out = Outcome(job.index, [])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an `auto` fallback is said in the run's row
        if job.settings.batched:
            from .batch import run_batched

            out.rows = run_batched(job, out.traces, on_run)
        else:
            from .reuse import run_reusing

            for run, overrides in job.runs:
                out.rows.append(run_reusing(job.settings, run, overrides, out.traces))
                if on_run is not None:
                    on_run()
    out.stats = compiler_stats()
    return out
