"""Shared pieces of the benchmark scripts: the workloads as diagrams, timing helpers.

Not a test module (pytest collects only ``test_*.py``); run the ``bench_*.py`` scripts.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

# W1 "PI current loop" (issue 3): L·di/dt = u − R·i, discrete PI at 62.5 µs with ZOH
W1 = {"L": 1.3e-3, "R": 0.0267, "kp": 1.95, "ki": 2925.0, "Ts": 62.5e-6, "h": 62.5e-6,
      "t_step": 1e-3, "i_ref": 100.0}


def w1_diagram(t_end: float = 1.0, log_interval: float | None = None) -> dict[str, Any]:
    """Step reference → error sum → discrete PI (Euler, held) → plant as a first-order lag.

    The plant L·di/dt = u − R·i is linear.first_order with τ = L/R and K = 1/R.
    """
    p = W1
    return {
        "blocksim": 1,
        "description": "W1 PI current loop",
        "blocks": {
            "ref": {"type": "sources.step",
                    "params": {"t_step": p["t_step"], "initial": 0.0, "final": p["i_ref"]}},
            "err": {"type": "math.sum", "params": {"signs": "+-"}},
            "pi": {"type": "discrete.pi",
                   "params": {"Ts": p["Ts"], "kp": p["kp"], "ki": p["ki"],
                              "anti_windup": "none"}},
            "plant": {"type": "linear.first_order",
                      "params": {"tau": p["L"] / p["R"], "K": 1.0 / p["R"]}},
        },
        "connections": ["ref.y -> err.u1", "plant.y -> err.u2", "err.y -> pi.e",
                        "pi.y -> plant.u"],
        "solver": {"method": "rk4", "step": p["h"], "t_end": t_end},
        "log": {"interval": log_interval or p["h"], "signals": ["plant.y", "pi.y"]},
    }


def w2_diagram(n: int, t_end: float = 1.0) -> dict[str, Any]:
    """N unit gains in series, then an integrator, fed back through a gain of −1."""
    blocks: dict[str, Any] = {
        "int": {"type": "linear.integrator", "params": {"x0": 1.0}},
        "fb": {"type": "math.gain", "params": {"k": -1.0}},
    }
    conns = ["int.y -> fb.u"]
    prev = "fb"
    for i in range(n):
        blocks[f"g{i}"] = {"type": "math.gain", "params": {"k": 1.0}}
        conns.append(f"{prev}.y -> g{i}.u")
        prev = f"g{i}"
    conns.append(f"{prev}.y -> int.u")
    return {"blocksim": 1, "description": f"W2 chain N={n}", "blocks": blocks,
            "connections": conns,
            "solver": {"method": "euler", "step": 1e-4, "t_end": t_end},
            "log": {"interval": 1e-3, "signals": ["int.y"]}}


def timed(fn: Callable[[], Any], runs: int = 5, warmup: int = 1,
          min_time: float = 0.5) -> dict[str, float]:
    """Median, min and max wall time of at least ``runs`` calls after ``warmup`` calls.

    Sub-millisecond calls are repeated until ``min_time`` seconds have passed, so that
    their median does not hang on a handful of samples of a noisy machine.
    """
    for _ in range(warmup):
        fn()
    ts: list[float] = []
    start = time.perf_counter()
    while len(ts) < runs or time.perf_counter() - start < min_time:
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return {"median": statistics.median(ts), "min": min(ts), "max": max(ts), "runs": len(ts)}


def spread(t: dict[str, float]) -> str:
    m = t["median"]
    return f"{100 * (t['min'] / m - 1):+.0f}/{100 * (t['max'] / m - 1):+.0f} %"


def table(rows: list[list[str]], header: list[str]) -> str:
    cols = [header, *rows]
    w = [max(len(r[i]) for r in cols) for i in range(len(header))]
    line = "  ".join(h.ljust(w[i]) for i, h in enumerate(header))
    out = [line, "-" * len(line)]
    out += ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    return "\n".join(out)
