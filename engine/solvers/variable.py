"""Variable-step integration through ``scipy.integrate.solve_ivp``.

The run is cut into segments between discrete sample hits (ticks of the base step);
inside a segment the continuous state is integrated by scipy with discrete outputs held,
logged values are computed at the log ticks inside it, and at its end the blocks due
there compute their outputs and update. Restarting the solver at each hit costs about
100 µs: fine for slow discrete rates; fast control loops belong to the fixed-step path.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import SimulationError
from ..recorder import Recorder
from ..runner import Runner

Progress = Callable[[int], None]


def _event_ticks(it: Runner) -> np.ndarray:
    """Ticks at which some discrete block (or continuous block with state) updates."""
    plan = it.plan
    n = plan.n_steps
    ticks = {0, n}
    for bp in plan.blocks:
        if bp.name in plan.not_computed:
            continue
        if bp.kind == "discrete":
            ticks.update(range(bp.offset, n + 1, bp.period))
        elif bp.has_update:
            ticks.update(range(0, n + 1, plan.log_every))
    return np.array(sorted(ticks), dtype=np.int64)


def run_variable(
    it: Runner,
    rec: Recorder,
    method: str,
    rtol: float,
    atol: float,
    max_step: float | None,
    progress: Progress | None = None,
) -> dict[str, int]:
    plan = it.plan
    h, every = plan.h, plan.log_every
    stats = {"nfev": 0, "segments": 0}

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return it.rhs(t, y)

    events = _event_ticks(it)
    for seg, k in enumerate(events):
        t = k * h
        it.xs[:] = it.x
        it.outputs(int(k), t, major=True)
        it.check_finite(t)
        if k % every == 0:
            rec.record(t, it.sig)
        it.updates(int(k), t)
        if seg + 1 == len(events):
            break
        k_next = int(events[seg + 1])
        inner = [j for j in range((k // every + 1) * every, k_next, every)]
        if it.x.size:
            t_eval = np.array([j * h for j in inner] + [k_next * h])
            kwargs = {"max_step": max_step} if max_step else {}
            sol = solve_ivp(
                rhs,
                (t, k_next * h),
                it.x,
                method=method,
                t_eval=t_eval,
                rtol=rtol,
                atol=atol,
                **kwargs,
            )
            stats["nfev"] += sol.nfev
            if sol.status < 0:
                reached = inner[: min(len(inner), sol.t.size)]
                if reached:  # keep the rows the solver got to before it failed
                    it.log_rows(reached, sol.y.T[: len(reached)], rec)
                raise SimulationError(
                    f"solver {method} failed at t ≈ {sol.t[-1] if sol.t.size else t:.9g} s: "
                    f"{sol.message}",
                    float(sol.t[-1]) if sol.t.size else t,
                )
            states = sol.y.T
        else:
            states = np.zeros((len(inner) + 1, 0))
        if inner:
            it.log_rows(inner, states[:-1], rec)
        it.x[:] = states[-1]
        stats["segments"] += 1
        if progress is not None:
            progress(k_next)
    return stats
