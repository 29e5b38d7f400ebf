"""Python API: ``blocksim.load`` and ``blocksim.run`` (the CLI is a thin layer over these)."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from . import checks, model, plan
from .driver import BACKENDS, check_backend, default_backend, simulate
from .errors import BlocksimError, Diagnostic, DiagramError, SimulationError
from .recorder import Recorder, RecorderSink
from .results import Results

Source = str | Path | dict[str, Any]

__all__ = ["BACKENDS", "default_backend", "load", "run"]


def load(source: Source | checks.Checked, overrides: dict[str, Any] | None = None,
         solver: dict[str, Any] | None = None, allow_plugins: bool = False) -> checks.Checked:
    """Load a diagram (path or dict), inline subsystems, evaluate and check it.

    ``overrides`` maps parameter names (or ``block.param``) to values; ``solver`` updates
    keys of the ``solver:`` section (e.g. ``{"method": "RK45"}``). ``allow_plugins``:
    consent to import the plugin modules the diagram names (their code runs).
    """
    if isinstance(source, checks.Checked):
        if overrides or solver:
            raise BlocksimError(
                "overrides and solver settings apply when a diagram is loaded: pass them to "
                "blocksim.load(path, overrides=..., solver=...) or give run() the path or "
                "dict instead of the loaded model")
        return source
    if overrides is not None and not (
            isinstance(overrides, Mapping) and all(isinstance(k, str) for k in overrides)):
        raise BlocksimError(f"overrides must map parameter names (text) to values, e.g. "
                            f"{{'tau': 0.5, 'lag.k': 2.0}}; got {type(overrides).__name__}")
    if solver is not None and not isinstance(solver, Mapping):
        raise BlocksimError(f"solver must be a dict of solver settings, e.g. "
                            f"{{'method': 'rk4', 'step': 1e-3}}; got {type(solver).__name__}")
    if not isinstance(source, str | Path | dict):
        raise BlocksimError(f"a diagram is a path or a dict, not {type(source).__name__}")
    _prestart_compile()
    try:
        m = model.build(source, dict(overrides or {}), allow_plugins=allow_plugins)
        if solver:
            try:
                m.solver = m.solver.model_validate({**m.solver.model_dump(), **solver})
            except ValidationError as exc:
                raise DiagramError([Diagnostic(f"solver setting {problem}")
                                    for problem in setting_problems(exc)]) from None
        return checks.check(m)
    except MemoryError:
        raise BlocksimError("ran out of memory while building the diagram: a parameter that "
                            "sets a size (a width, a number of points, a table) is probably "
                            "far too large") from None


def _prestart_compile() -> None:
    """On the very first use of the compiled backend (its disk cache empty), start the
    compile helper while the diagram loads (backends/numba/parallel.py: prestart)."""
    if os.environ.get("BLOCKSIM_BACKEND") != "python":
        from .backends.numba.parallel import prestart

        prestart()


def setting_problems(exc: ValidationError) -> list[str]:
    """Pydantic errors as ``'key' = value: what is wrong`` (no pydantic dump or URL)."""
    out = []
    for err in exc.errors():
        key = ".".join(str(k) for k in err["loc"])
        text = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            text = "is not a solver setting"
        out.append(f"'{key}' = {err.get('input')!r}: {text}")
    return out


def check_t_end(t_end: Any) -> float | None:
    """``t_end`` given to a run: None, or a positive finite number of seconds."""
    if t_end is None:
        return None
    try:
        value = float(t_end)
    except (TypeError, ValueError):
        value = math.nan
    if isinstance(t_end, bool) or not (math.isfinite(value) and value > 0):
        raise BlocksimError(f"t_end must be a positive, finite number of seconds; got {t_end!r}")
    return value


def run(source: Source | checks.Checked, t_end: float | None = None,
        overrides: dict[str, Any] | None = None, solver: dict[str, Any] | None = None,
        backend: str | None = None, progress: Callable[[float, float], None] | None = None
        ) -> Results:
    """Simulate a diagram and return its logged signals.

    ``backend``: ``auto`` (default, or ``$BLOCKSIM_BACKEND``) compiles the diagram with
    numba when every block's kernels compile (cached on disk; the first run of a diagram
    structure takes seconds to compile, said in a log message of the ``blocksim``
    logger), else runs the python interpreter, saying which block prevented it;
    ``numba`` insists; ``python`` is the reference interpreter.

    Raises :class:`SimulationError` when the run stops part-way (a block raised, a value
    became non-finite, Ctrl-C); its ``results`` attribute holds everything logged up to
    that time.
    """
    t_end = check_t_end(t_end)
    checked = load(source, overrides, solver)
    backend = check_backend(backend)
    p = plan.plan_for(checked, t_end)
    rec = _recorder(p)
    out = simulate(checked, p, backend, RecorderSink(rec), progress)
    error = out.error
    if isinstance(error, KeyboardInterrupt):
        t_last = rec.time[rec.count - 1] if rec.count else 0.0
        how = str(error) or "interrupted by the user"  # or "stopped by SIGTERM"
        out.message = f"{how} after t = {t_last:.6g} s"
        error = SimulationError(out.message, float(t_last))
        error.__cause__ = out.error
    times, data = rec.rows()
    res = Results(times, data, list(p.log_columns), out.meta, out.status, out.message)
    if error is not None:
        error.results = res  # type: ignore[attr-defined]
        raise error
    return res


def log_megabytes(p: plan.Plan) -> float:
    """MB of the whole in-memory log of a run (time + logged columns, float64)."""
    return 8 * (1 + p.log_idx.size) * (p.n_steps // p.log_every + 1) / 2**20


def _memory_megabytes() -> float | None:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20
    except (AttributeError, OSError, ValueError):  # not on this platform
        return None


def _recorder(p: plan.Plan) -> Recorder:
    """The log buffer of a run, refused with a BlocksimError (not numpy's MemoryError)
    when it could not fit this machine's memory."""
    need, have = log_megabytes(p), _memory_megabytes()
    advice = ("log less (`log: interval:`, `log: signals:`), or stream the log to a file "
              "(blocksim.streaming.run_to_file, or `blocksim run`)")
    if have is not None and need > 0.75 * have:
        raise BlocksimError(f"the log of this run ({p.n_steps:.3g} steps) would take "
                            f"{need:.4g} MB, more than this machine's memory allows "
                            f"({have:.4g} MB): {advice}")
    try:
        return Recorder(p)
    except MemoryError:
        raise BlocksimError(f"the log of this run would take {need:.4g} MB, more memory than "
                            f"is free: {advice}") from None
