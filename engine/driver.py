"""The run driver: one run of a plan, from the choice of runner to its outcome.

:func:`simulate` serves ``blocksim.run`` (log rows into a recorder), streaming (rows
into a file, chunk by chunk) and through them the command line: it picks the runner
(the compiled one when the backend allows and every kernel compiles, else the python
interpreter), hands it to the solver, times it, catches a failed or interrupted run
(what was logged is kept) and says what happened in the run's metadata.
"""

from __future__ import annotations

import contextlib
import datetime
import functools
import logging
import os
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import version
from typing import Any

import numpy as np

from .checks import Checked
from .errors import BlocksimError, SimulationError
from .plan import Plan, log_column_info
from .recorder import RecorderSink, Sink
from .side_by_side import parts_to_run, run_parts
from .solvers import SOLVERS
from .solvers.fixed import DEFAULT_CHUNK_BUDGET, run_fixed
from .stepped import SteppedRun

BACKENDS = ("auto", "python", "numba")

log = logging.getLogger("blocksim")

#: told before a first run compiles (``("start", 0.0)``) and after (``("done", seconds)``)
CompileNotice = Callable[[str, float], None]


def default_backend() -> str:
    """``$BLOCKSIM_BACKEND`` if set (e.g. ``python`` to debug), else ``auto``."""
    value = os.environ.get("BLOCKSIM_BACKEND", "auto")
    if value not in BACKENDS:
        raise BlocksimError(f"BLOCKSIM_BACKEND={value!r} is not a backend; use one of "
                            f"{', '.join(BACKENDS)}")
    return value


def check_backend(backend: str | None) -> str:
    backend = backend or default_backend()
    if backend not in BACKENDS:
        raise BlocksimError(f"unknown backend '{backend}' (available: {', '.join(BACKENDS)})")
    return backend


@functools.cache
def _versions() -> dict[str, str]:
    """Versions of the packages a run depends on (read once: package metadata is slow)."""
    from . import __version__

    return {"blocksim": __version__, "python": platform.python_version(),
            "numpy": np.__version__, "scipy": version("scipy")}


def metadata(checked: Checked, p: Plan, backend: str) -> dict[str, Any]:
    """What a results file records about the run (before it starts)."""
    s = checked.model.solver
    return {
        "diagram": checked.model.file or "<dict>",
        "solver": s.method,
        "step": p.h if s.fixed_step else None,
        "rtol": None if s.fixed_step else s.rtol,
        "atol": None if s.fixed_step else s.atol,
        "t_end": p.t_end,
        "n_steps": p.n_steps,
        "log_interval": p.h * p.log_every,
        "backend": backend,
        "blocks": len(checked.model.blocks),
        **_versions(),
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "columns": log_column_info(checked),
    }


def diagram_name(checked: Checked) -> str:
    from pathlib import Path

    return Path(checked.model.file).name if checked.model.file else "the diagram"


def logged_notice(checked: Checked) -> CompileNotice:
    """Compile notices as log messages of the ``blocksim`` logger.

    The records carry ``blocksim_compile`` ("start" or "done") and ``seconds`` (the
    command line prints them as one line on a terminal).
    """
    name = diagram_name(checked)

    def notice(what: str, seconds: float) -> None:
        extra = {"blocksim_compile": what, "seconds": seconds, "diagram": name}
        if what == "start":
            log.info("compiling %s (first run; cached afterwards)…", name, extra=extra)
        else:
            log.info("compiled %s in %.1f s", name, seconds, extra=extra)

    return notice


@dataclass
class Outcome:
    """How a run ended: ``status`` ok | failed | interrupted, and the error if any."""

    meta: dict[str, Any]
    status: str
    message: str
    error: BaseException | None
    chunks: int = 0


def simulate(checked: Checked, p: Plan, backend: str, sink: Sink,
             progress: Callable[[float, float], None] | None = None,
             chunk_budget: int = DEFAULT_CHUNK_BUDGET, require_compiled: str = "",
             notice: CompileNotice | None = None) -> Outcome:
    """Run plan ``p`` of ``checked`` on ``backend``, its log rows into ``sink``.

    A variable-step solver needs a :class:`~blocksim.recorder.RecorderSink`.
    ``require_compiled``: a run that must be compiled (streaming) raises
    :class:`BlocksimError` with this text and the reason when it cannot be.
    """
    s = checked.model.solver
    solver = SOLVERS[s.method]
    notice = notice or logged_notice(checked)
    if backend != "python":
        parts = parts_to_run(p, solver.tableau)
        if parts:
            out = _simulate_parts(checked, p, parts, backend, sink, progress, chunk_budget,
                                  require_compiled, notice)
            if out is not None:
                return out
    runner: Any = None
    note = ""
    compile_s = 0.0
    if backend != "python":
        runner, note, compile_s = _compiled(p, s.method, backend, require_compiled, notice)
    if runner is None:
        from .backends.python import Interpreter

        runner = Interpreter(p)
        meta = metadata(checked, p, "python")
    else:
        meta = metadata(checked, p, "numba")
        meta["compile_s"] = compile_s
    if note:
        meta["backend_note"] = note

    tick = _ticker(p, progress)
    # Python-stepped blocks (FMUs): stepped between chunks of the loop (engine/stepped.py)
    stepped = SteppedRun(p, runner) if SteppedRun.needed(p) else None

    def run() -> int:
        with stepped or contextlib.nullcontext():
            if solver.tableau is not None:
                return run_fixed(runner, solver.tableau, sink, tick,
                                 chunk_budget=chunk_budget,
                                 wrap=stepped.loop if stepped else None)
            from .solvers.variable import run_variable  # scipy.integrate: 0.3 s

            if not isinstance(sink, RecorderSink):
                raise BlocksimError("a variable-step run logs into a recorder")
            meta.update(run_variable(stepped.pieces() if stepped else runner, sink.rec,
                                     s.method, s.rtol, s.atol, s.max_step,
                                     tick or (lambda k: None)))
            return 0

    out = _timed(meta, run)
    if meta["backend"] == "numba":
        p.runners.append(runner)  # the next run of this plan resets and reuses it
    return out


def _ticker(p: Plan, progress: Callable[[float, float], None] | None
            ) -> Callable[[int], None] | None:
    """The solvers' tick callback (ticks done) as ``progress(t, t_end)``, if any."""
    if progress is None:
        return None
    return lambda k: progress(k * p.h, p.t_end)


def _timed(meta: dict[str, Any], run: Callable[[], int]) -> Outcome:
    """Run ``run`` (it returns its chunks), timed; a failed or interrupted run is an
    outcome, not an exception (what it logged is kept by its sink)."""
    start = time.perf_counter()
    status, message, chunks = "ok", "", 0
    error: BaseException | None = None
    try:
        chunks = run()
    except SimulationError as exc:
        status, message, error = "failed", str(exc), exc
    except KeyboardInterrupt as exc:
        status, message, error = "interrupted", str(exc) or "interrupted by the user", exc
    meta["wall_time_s"] = time.perf_counter() - start
    return Outcome(meta, status, message, error, chunks)


def _compiled(p: Plan, method: str, backend: str, require_compiled: str,
              notice: CompileNotice) -> tuple[Any, str, float]:
    """(the compiled runner of ``p`` or None, a note, seconds spent compiling)."""
    from .backends import numba as compiled

    t0 = time.perf_counter()
    try:
        runner, note, reused = compiled.select(p, method, backend, notice)
    except BlocksimError as exc:
        if require_compiled:
            raise BlocksimError(f"{require_compiled}: {exc}") from None
        raise
    if runner is None and require_compiled:
        raise BlocksimError(f"{require_compiled}: {note.split(': ', 1)[-1]}")
    return runner, note, 0.0 if reused else time.perf_counter() - t0


def _simulate_parts(checked: Checked, p: Plan, parts: list[Plan], backend: str, sink: Sink,
                    progress: Callable[[float, float], None] | None, chunk_budget: int,
                    require_compiled: str, notice: CompileNotice) -> Outcome | None:
    """Run the independent parts of ``p`` side by side (engine/side_by_side.py); None
    when one of them would not compile (the whole diagram then runs as one)."""
    tab = SOLVERS[checked.model.solver.method].tableau
    assert tab is not None
    told: list[float] = []

    def once(what: str, seconds: float) -> None:  # one notice for all the parts
        if what == "start" and not told:
            notice("start", 0.0)
        told.append(seconds)

    runners: list[Any] = []
    compile_s = 0.0
    for q in parts:
        runner, note, seconds = _compiled(q, checked.model.solver.method, backend,
                                          require_compiled, once)
        compile_s += seconds
        if runner is None:
            for r, qq in zip(runners, parts, strict=False):
                qq.runners.append(r)
            return None
        runners.append(runner)
    if told:
        notice("done", compile_s)
    meta = metadata(checked, p, "numba")
    meta["compile_s"] = compile_s
    meta["parts"] = len(parts)

    tick = _ticker(p, progress)
    out = _timed(meta, lambda: run_parts(runners, parts, p, tab, sink, tick, chunk_budget))
    for r, q in zip(runners, parts, strict=True):
        q.runners.append(r)
    return out
