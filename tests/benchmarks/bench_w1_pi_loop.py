"""W1 "PI current loop": L·di/dt = u − R·i, discrete PI at 62.5 µs, RK4 at 62.5 µs, 1 s.

L = 1.3 mH, R = 0.0267 Ω, kp = 1.95, ki = 2925 1/s (Euler accumulation), output held
(ZOH), i_ref steps 0 → 100 A at 1 ms; every step logged (plant.y, pi.y). Three ways in
one process: blocksim numba backend, blocksim python backend, hand-written numba loop of
the same equations (the physical limit), logging into arrays it allocates per run as
blocksim's recorder does. The hand loop's log must equal blocksim's bit for bit (checked).

    python tests/benchmarks/bench_w1_pi_loop.py [--runs 5] [--python-t 0.1]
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
from _bench_common import W1, spread, table, timed, w1_diagram  # noqa: E402

import blocksim  # noqa: E402


@njit(cache=False, error_model="numpy")
def hand_w1(n_steps, h, t_on, i_ref, kp, kiTs, K, inv_tau, logt, logd):
    """PI at every step (Ts = h): y = kp·e + i, i += ki·Ts·e; RK4 of di/dt = (K·u − i)/τ."""
    x = 0.0
    zi = 0.0
    c6 = h * (1.0 / 6.0)
    c3 = h * (2.0 / 6.0)
    h2 = h * 0.5
    for k in range(n_steps + 1):
        t = k * h
        r = i_ref if t >= t_on else 0.0
        e = r - x
        u = kp * e + zi
        logt[k] = t
        logd[k, 0] = x
        logd[k, 1] = u
        zi = zi + kiTs * e
        if k == n_steps:
            break
        k1 = (K * u - x) * inv_tau
        k2 = (K * u - (x + h2 * k1)) * inv_tau
        k3 = (K * u - (x + h2 * k2)) * inv_tau
        k4 = (K * u - (x + h * k3)) * inv_tau
        x += c6 * k1
        x += c3 * k2
        x += c3 * k3
        x += c6 * k4
    return 0


def hand_args(n_steps: int) -> tuple:
    p = W1
    t_on = p["t_step"] - 1e-12 * max(1.0, p["t_step"])  # sources.step's rounding allowance
    logt = np.zeros(n_steps + 1)
    logd = np.zeros((n_steps + 1, 2))
    return (n_steps, p["h"], t_on, p["i_ref"], p["kp"], p["ki"] * p["Ts"], 1.0 / p["R"],
            1.0 / (p["L"] / p["R"]), logt, logd)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--python-t", type=float, default=0.1)
    args = ap.parse_args()
    os.environ.setdefault("BLOCKSIM_CACHE_DIR", tempfile.mkdtemp(prefix="bs_bench_"))
    checked = blocksim.load(w1_diagram(1.0))
    t0 = time.perf_counter()
    blocksim.run(checked, backend="numba", t_end=1e-3)
    compile_s = time.perf_counter() - t0
    loop: list[float] = []

    def nb_run():
        r = blocksim.run(checked, backend="numba")
        loop.append(r.metadata["wall_time_s"])
        return r

    t_nb = timed(nb_run, args.runs)
    res = nb_run()
    loop_med = float(np.median(loop))
    n_steps = round(1.0 / W1["h"])
    ha = hand_args(n_steps)
    hand_w1(*ha)
    # like blocksim's recorder, each hand run logs into freshly allocated arrays
    t_hand = timed(lambda: hand_w1(*hand_args(n_steps)), args.runs)
    np.testing.assert_array_equal(ha[-1][:, 0], res["plant.y"])
    np.testing.assert_array_equal(ha[-1][:, 1], res["pi.y"])
    tp = args.python_t
    t_py = timed(lambda: blocksim.run(checked, backend="python", t_end=tp), 3)
    py = t_py["median"] / tp
    hm = t_hand["median"]
    rows = [
        ["numba backend (run)", f"{t_nb['median'] * 1e3:.3f}", spread(t_nb),
         f"{t_nb['median'] / hm:.2f}", f"{compile_s:.2f}"],
        ["numba backend (loop)", f"{loop_med * 1e3:.3f}", "", f"{loop_med / hm:.2f}", ""],
        ["python backend", f"{py * 1e3:.1f}", spread(t_py), f"{py / hm:.0f}", ""],
        ["hand-written numba", f"{hm * 1e3:.3f}", spread(t_hand), "1.00", ""],
    ]
    print(f"W1 PI current loop: rk4 at 62.5 µs, 1 s simulated ({n_steps} steps), every "
          f"step logged; median of ≥ {args.runs} runs (≥ 0.5 s of them) after a warm-up "
          f"(python: {tp} s run, scaled); spread = min/max vs median")
    print("run = blocksim.run() wall incl. plan building; loop = compiled loop only")
    print(table(rows, ["way", "ms per s simulated", "spread", "ratio to hand", "compile s"]))
    print(f"identical logs: blocksim numba == hand-written loop (bitwise), "
          f"i(1 s) = {res['plant.y'][-1]:.6f} A")


if __name__ == "__main__":
    main()
