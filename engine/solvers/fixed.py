"""Fixed-step multi-rate loop (euler, heun, rk4) over the interpreter's primitives.

At each tick k (t = k·h): outputs of every block due at k (in execution order), the
finite check, logging (every ``log_every`` ticks), discrete updates of the blocks due at
k, then one Runge–Kutta step of the continuous state from t to t + h, during which only
continuous-rate blocks are recomputed (discrete outputs are held: zero-order hold).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..backends.python import Interpreter
from ..recorder import Recorder
from . import TABLEAUX

Progress = Callable[[int], None]


def run_fixed(it: Interpreter, rec: Recorder, method: str, progress: Progress | None = None,
              progress_every: int = 10) -> None:
    plan = it.plan
    tab = TABLEAUX[method]
    h, n = plan.h, plan.n_steps
    stages = np.zeros((tab.stages, it.x.size))
    x, xs = it.x, it.xs
    a, b, c = tab.a, tab.b, tab.c
    has_x = x.size > 0
    for k in range(n + 1):
        t = k * h
        xs[:] = x
        it.outputs(k, t, major=True)
        it.check_finite(t)
        if k % plan.log_every == 0:
            rec.record(t, it.sig)
        it.updates(k, t)
        if k == n:
            break
        if has_x:
            stages[0] = it.derivatives(t)
            for i in range(1, tab.stages):
                np.copyto(xs, x)
                for j in range(i):
                    if a[i, j] != 0.0:
                        xs += (h * a[i, j]) * stages[j]
                ti = (k + c[i]) * h
                it.outputs(k, ti, major=False)
                stages[i] = it.derivatives(ti)
            for i in range(tab.stages):
                x += (h * b[i]) * stages[i]
        if progress is not None and k % progress_every == 0:
            progress(k)
