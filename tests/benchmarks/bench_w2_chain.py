"""W2 "chain": N unit gains in series, an integrator, fed back through a gain of −1.

Euler at 1e-4 s for 1 s, N = 10, 50, 200. Three ways in one process: blocksim's numba
backend, blocksim's python backend, and a hand-written numba loop of the same equations
(same kernels' arithmetic, step, solver and logging). Prints wall time per simulated
second, the ratio to the hand-written loop, µs per block per step, compile time.

    python tests/benchmarks/bench_w2_chain.py [--runs 5] [--n 10 50 200] [--python-t 0.05]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).parent))
from _bench_common import spread, table, timed, w2_diagram  # noqa: E402

import blocksim  # noqa: E402


@njit(cache=False, error_model="numpy")
def hand_w2(n_steps, h, k_fb, k_chain, x0, log_every, logt, logd):
    """Hand-written loop: y = x; v = k_fb·y; v = k_j·v (j = 1..N); x += h·v."""
    x = x0
    row = 0
    for k in range(n_steps + 1):
        t = k * h
        y = x
        v = k_fb * y
        for j in range(k_chain.shape[0]):
            v = k_chain[j] * v
        if k % log_every == 0:
            logt[row] = t
            logd[row] = y
            row += 1
        if k == n_steps:
            break
        x = x + h * v
    return row


def measure(n: int, runs: int, python_t: float) -> list[str]:
    d = w2_diagram(n)
    checked = blocksim.load(d)
    n_blocks = len(checked.model.blocks)
    t0 = time.perf_counter()  # first run: compiles (fresh cache folder)
    blocksim.run(checked, backend="numba", t_end=1e-3)
    compile_s = time.perf_counter() - t0
    loop: list[float] = []

    def nb_run():
        r = blocksim.run(checked, backend="numba")
        loop.append(r.metadata["wall_time_s"])
        return r

    t_nb = timed(nb_run, runs)
    res = nb_run()
    loop_med = float(np.median(loop))
    n_steps, h = 10000, 1e-4
    logt = np.zeros(n_steps // 10 + 1)
    logd = np.zeros(n_steps // 10 + 1)
    kc = np.ones(n)
    hand_w2(n_steps, h, -1.0, kc, 1.0, 10, logt, logd)
    t_hand = timed(lambda: hand_w2(n_steps, h, -1.0, kc, 1.0, 10, logt, logd), runs)
    assert np.array_equal(logd, res["int.y"]), "hand loop differs from blocksim"
    t_py = timed(lambda: blocksim.run(checked, backend="python", t_end=python_t),
                 max(3, runs // 2 + 1), warmup=1)
    py_per_s = t_py["median"] / python_t
    steps = 1.0 / h
    return [
        str(n), str(n_blocks), f"{compile_s:.2f}",
        f"{t_nb['median'] * 1e3:.2f} ({spread(t_nb)})", f"{loop_med * 1e3:.2f}",
        f"{t_hand['median'] * 1e3:.2f} ({spread(t_hand)})",
        f"{t_nb['median'] / t_hand['median']:.2f}", f"{loop_med / t_hand['median']:.2f}",
        f"{loop_med / steps / n_blocks * 1e6:.4f}",
        f"{py_per_s * 1e3:.0f} ({spread(t_py)})", f"{py_per_s / steps / n_blocks * 1e6:.2f}",
        f"{py_per_s / t_hand['median']:.0f}",
    ]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--n", type=int, nargs="*", default=[10, 50, 200])
    ap.add_argument("--python-t", type=float, default=0.05,
                    help="simulated seconds for the (slow) python backend")
    args = ap.parse_args()
    os.environ.setdefault("BLOCKSIM_CACHE_DIR", tempfile.mkdtemp(prefix="bs_bench_"))
    rows = [measure(n, args.runs, args.python_t) for n in args.n]
    print(f"W2 chain, Euler h = 1e-4 s, 1 s simulated (10 000 steps), median of ≥ {args.runs} "
          "runs (≥ 0.5 s of them) after a warm-up; (spread = min/max vs median)")
    print("numba = blocksim.run() wall incl. plan building; loop = compiled loop only")
    print(table(rows, ["N", "blocks", "compile s", "numba ms/s_sim", "loop ms",
                       "hand ms/s_sim", "ratio", "loop ratio", "loop µs/blk/step",
                       "python ms/s_sim", "python µs/blk/step", "python/hand"]))


if __name__ == "__main__":
    main()
