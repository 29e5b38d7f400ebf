"""Separate runs of a sweep on one loaded diagram: a process loads it once per sweep.

Loading a diagram — model build, checks, plan, program, compiled runner — is nearly all
of a separate run of a small diagram (≈ 4 ms of a W2 N = 10 run whose loop takes
0.14 ms). So the first run of a sweep that a process (a pool or Dask worker, or this
process for ``-j 1``) runs loads the diagram as a :class:`.batch.Template`, kept for the
rest of that sweep; every later run of the sweep in the process is a *variant* of it:
the blocks whose parameters differ are built again (:meth:`.batch.Template.variant` for
``block.param`` changes, :meth:`.batch.Template.rebuilt` for diagram parameters), their
records packed into the loaded runner's record memory and their initial states set,
and the runner runs the whole plan again through the fixed-step driver
(:func:`blocksim.solvers.fixed.run_fixed`) — the same compiled loop, the same records
and states, the same ticks as a separate ``blocksim.run`` with those overrides, so the
same results bit for bit.

A run the template refuses — a block type swap, a parameter that changes a port width,
a state count or a rate, another solver — and a run that fails on the loaded runner (a
non-finite value, a kernel that raised: the separate run gives the message) is loaded
and run on its own (:func:`.worker.run_one`). The python backend, a diagram that does
not compile, a variable-step solver and Python-stepped blocks (FMUs) run every run on
its own.

The kept template is per thread (a Dask worker may run tasks in several threads) and
per sweep (:attr:`.worker.Settings.token`): a kept pool's worker loads the diagram
again for the next sweep, whose files may have changed.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np

from ..results import Results
from .worker import Settings, failed_row, load_run, row_of, run_one

_KEPT = threading.local()


class Loaded:
    """A sweep's diagram loaded once in this thread, and the blocks of the last variant
    whose records in the runner differ from the template's."""

    def __init__(self, settings: Settings, overrides: dict[str, Any]):
        from ..backends.numba import CompileFailed, NotCompilable
        from ..driver import check_backend
        from ..stepped import SteppedRun
        from .batch import Template

        self.token = settings.token
        self.overrides = overrides
        self.tpl: Template | None = None
        self._changed: dict[str, tuple[Any, Any]] = {}  # name → (plan entry, record)
        if check_backend(settings.backend) == "python":
            return  # the interpreter: every run on its own
        try:
            tpl = Template(load_run(settings, overrides), settings.t_end)
        except (NotCompilable, CompileFailed):
            return  # every run on its own (backend auto: on the python backend)
        if tpl.runner.tab is not None and not SteppedRun.needed(tpl.plan):
            self.tpl = tpl

    def run(self, settings: Settings, overrides: dict[str, Any]) -> Results | None:
        """The results of the run of ``overrides`` on the loaded runner, or None when it
        is not a variant of the template or fails on it (then it runs on its own)."""
        from .batch import _changes

        tpl = self.tpl
        if tpl is None:
            return None
        ch = _changes(self.overrides, overrides, tpl.checked.model)
        built = tpl.variant(ch) if ch is not None else tpl.rebuilt(settings, overrides)
        if built is None:
            return None
        try:
            self._pack(built)
        except Exception:  # pragma: no cover - records of the template's types pack
            self.tpl = None  # its records are not the template's any more: runs on their own
            return None
        try:
            return self._run(built)
        except Exception:  # a non-finite value, a kernel that raised: the separate run
            return None    # gives the message

    def _pack(self, built: list[tuple[Any, Any, Any]]) -> None:
        """The records of ``built`` into the runner; the template's back for the blocks
        the last variant changed and this one does not."""
        assert self.tpl is not None
        r = self.tpl.runner
        prog = r.loop.program
        now = {bp.name: (bp, rec) for bp, _, rec in built}
        for name, (bp, _) in self._changed.items():
            if name not in now:
                prog.layouts[bp.index].pack(bp.record, r.recs, prog.rec_offset[bp.index])
        for bp, rec in now.values():
            prog.layouts[bp.index].pack(rec, r.recs, prog.rec_offset[bp.index])
        self._changed = now  # keeps the records alive while the runner points into them

    def _run(self, built: list[tuple[Any, Any, Any]]) -> Results:
        from ..api import _recorder
        from ..recorder import RecorderSink
        from ..solvers.fixed import run_fixed

        assert self.tpl is not None
        tpl = self.tpl
        r = tpl.runner
        r.reset()
        for bp, new, _ in built:
            x0, x1 = bp.x
            if x1 > x0:
                r.x[x0:x1] = np.asarray(new.initial_cstates(), dtype=float).reshape(-1)
                r.xs[x0:x1] = r.x[x0:x1]
            z0, z1 = bp.z
            if z1 > z0:
                r.z[z0:z1] = np.asarray(new.initial_dstates(), dtype=float).reshape(-1)
        rec = _recorder(tpl.plan)
        assert r.tab is not None  # a fixed-step runner (Loaded)
        run_fixed(r, r.tab, RecorderSink(rec))
        times, data = rec.rows()
        return Results(times, data, tpl.columns)


def loaded(settings: Settings, overrides: dict[str, Any]) -> Loaded | None:
    """This thread's loaded diagram of the sweep of ``settings``, loaded with the run of
    ``overrides`` when there is none; None when that run does not load (it fails on
    its own, and a later run of the sweep tries again)."""
    kept: Loaded | None = getattr(_KEPT, "loaded", None)
    if kept is not None and kept.token == settings.token:
        return kept
    _KEPT.loaded = None  # the last sweep's memory goes first
    try:
        kept = Loaded(settings, overrides)
    except Exception:
        return None
    _KEPT.loaded = kept
    return kept


def forget() -> None:
    """Drop this thread's loaded diagram (a sweep run in this process is over)."""
    _KEPT.loaded = None


def run_reusing(settings: Settings, run: int, overrides: dict[str, Any],
                traces: dict[int, tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """One run of a sweep as :func:`.worker.run_one`, on the diagram this thread loaded
    for the sweep when the run is a variant of it."""
    t0, c0 = time.perf_counter(), time.process_time()
    kept = loaded(settings, overrides)
    res = kept.run(settings, overrides) if kept is not None else None
    if res is None:
        return run_one(settings, run, overrides, traces)
    assert kept is not None and kept.tpl is not None
    plan = kept.tpl.plan
    try:
        return row_of(settings, run, res, plan.h * plan.log_every,
                      time.perf_counter() - t0, time.process_time() - c0, traces)
    except Exception as exc:  # a metric that cannot be computed: as run_one says it
        return failed_row(settings, run, exc, time.perf_counter() - t0,
                          time.process_time() - c0)
