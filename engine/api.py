"""Python API: ``blocksim.load`` and ``blocksim.run`` (the CLI is a thin layer over these)."""

from __future__ import annotations

import datetime
import functools
import os
import platform
import time
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np

from . import checks, model, plan
from .backends.python import Interpreter
from .errors import BlocksimError, DiagramError, SimulationError
from .recorder import Recorder
from .results import Results
from .solvers.fixed import run_fixed

Source = str | Path | dict[str, Any]


def load(source: Source | checks.Checked, overrides: dict[str, Any] | None = None,
         solver: dict[str, Any] | None = None) -> checks.Checked:
    """Load a diagram (path or dict), inline subsystems, evaluate and check it.

    ``overrides`` maps parameter names (or ``block.param``) to values; ``solver`` updates
    keys of the ``solver:`` section (e.g. ``{"method": "RK45"}``).
    """
    if isinstance(source, checks.Checked):
        if overrides or solver:
            raise BlocksimError(
                "overrides and solver settings apply when a diagram is loaded: pass them to "
                "blocksim.load(path, overrides=..., solver=...) or give run() the path or "
                "dict instead of the loaded model")
        return source
    m = model.build(source, overrides)
    if solver:
        try:
            m.solver = m.solver.model_validate({**m.solver.model_dump(), **solver})
        except Exception as exc:
            raise DiagramError(f"solver settings: {exc}") from None
    return checks.check(m)


@functools.cache
def _versions() -> dict[str, str]:
    """Versions of the packages a run depends on (read once: package metadata is slow)."""
    from . import __version__

    return {"blocksim": __version__, "python": platform.python_version(),
            "numpy": np.__version__, "scipy": version("scipy")}


def _metadata(checked: checks.Checked, p: plan.Plan, backend: str) -> dict[str, Any]:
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
    }


BACKENDS = ("auto", "python", "numba")


def default_backend() -> str:
    """``$BLOCKSIM_BACKEND`` if set (e.g. ``python`` to debug), else ``auto``."""
    value = os.environ.get("BLOCKSIM_BACKEND", "auto")
    if value not in BACKENDS:
        raise BlocksimError(f"BLOCKSIM_BACKEND={value!r} is not a backend; use one of "
                            f"{', '.join(BACKENDS)}")
    return value


def run(source: Source | checks.Checked, t_end: float | None = None,
        overrides: dict[str, Any] | None = None, solver: dict[str, Any] | None = None,
        backend: str | None = None, progress: Callable[[float, float], None] | None = None
        ) -> Results:
    """Simulate a diagram and return its logged signals.

    ``backend``: ``auto`` (default, or ``$BLOCKSIM_BACKEND``) compiles the diagram with
    numba when every block's kernels compile (cached on disk; the first run of a diagram
    structure takes seconds to compile), else runs the python interpreter, saying which
    block prevented it; ``numba`` insists; ``python`` is the reference interpreter.

    Raises :class:`SimulationError` when the run stops part-way (a block raised, a value
    became non-finite, Ctrl-C); its ``results`` attribute holds everything logged up to
    that time.
    """
    checked = load(source, overrides, solver)
    backend = backend or default_backend()
    if backend not in BACKENDS:
        raise BlocksimError(f"unknown backend '{backend}' (available: {', '.join(BACKENDS)})")
    p = plan.plan_for(checked, t_end)
    s = checked.model.solver
    compiled, note = None, ""
    if backend != "python":
        from .backends import numba_backend

        compiled, note = numba_backend.select(p, s.method, s.fixed_step, backend)
    it: Any = None  # the interpreter interface, for the python loop and for scipy
    if compiled is None:
        it = Interpreter(p)
    elif not s.fixed_step:
        it = compiled.interpreter()  # scipy's right-hand side calls the compiled pieces
    rec = Recorder(p)
    meta = _metadata(checked, p, "python" if compiled is None else "numba")
    if note:
        meta["backend_note"] = note
    if compiled is not None:
        meta["compile_s"] = compiled.t_compile

    def tick(k: int) -> None:
        if progress is not None:
            progress(k * p.h, p.t_end)

    start = time.perf_counter()
    status, message, error = "ok", "", None
    try:
        if s.fixed_step and compiled is not None:
            numba_backend.run_fixed_numba(compiled, numba_backend.RecorderSink(rec),
                                          tick if progress is not None else None)
        elif s.fixed_step:
            run_fixed(it, rec, s.method, tick)
        else:
            from .solvers.variable import run_variable  # scipy.integrate: 0.3 s to import

            meta.update(run_variable(it, rec, s.method, s.rtol, s.atol, s.max_step, tick))
    except SimulationError as exc:
        status, message, error = "failed", str(exc), exc
    except KeyboardInterrupt as exc:
        t_last = rec.time[rec.count - 1] if rec.count else 0.0
        status, message = "interrupted", f"interrupted by the user after t = {t_last:.6g} s"
        error = SimulationError(message, float(t_last))
        error.__cause__ = exc
    meta["wall_time_s"] = time.perf_counter() - start
    if compiled is not None:
        p.idle_compiled.append(compiled)  # the next run of this plan resets and reuses it
    times, data = rec.rows()
    res = Results(times, data, list(p.log_columns), meta, status, message)
    if error is not None:
        error.results = res  # type: ignore[attr-defined]
        raise error
    return res
