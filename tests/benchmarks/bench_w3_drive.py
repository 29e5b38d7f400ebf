"""W3 "drive": the thesis case-1 diagram (two PMSM drives with FOC, inverters, gears).

Runs ``diagrams/thesis/case1_pmsm_models.yaml`` (rk4 at 31.25 µs, FOC and references at
16 kHz, log every 2nd tick) three ways in one process: blocksim's numba backend,
blocksim's python backend, and a hand-written numba loop (``_hand_w3.py``). The hand
loop calls the very same block kernels with the same parameter records, but its
schedule, data flow (named signal arrays, inputs copied by hand) and RK4 solver are
written by hand for this diagram, so the ratio to it measures the engine's overhead,
not the models' cost (the physical limit of the fused loop). Its log must equal
blocksim's bit for bit (checked). Prints wall time per simulated second, spread, ratio
to the hand loop, × real time and compile times. Skips when the diagram is absent.

    python tests/benchmarks/bench_w3_drive.py [--runs 5] [--t 0.2] [--python-t 0.01]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _bench_common import spread, table, timed  # noqa: E402

import blocksim  # noqa: E402
from blocksim.plan import plan_for  # noqa: E402

CASE1 = Path(__file__).parents[2] / "diagrams" / "thesis" / "case1_pmsm_models.yaml"


def column(res: object, name: str) -> np.ndarray:
    """A logged column by its flat name (``sig[i]`` for the i-th element of a vector)."""
    if name.endswith("]"):
        base, _, i = name[:-1].rpartition("[")
        return res[base][:, int(i)]  # type: ignore[index]
    return res[name]  # type: ignore[index]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--t", type=float, default=0.2, help="simulated seconds (numba, hand)")
    ap.add_argument("--python-t", type=float, default=0.01, help="simulated seconds (python)")
    args = ap.parse_args()
    if not CASE1.exists():
        print(f"W3 skipped: {CASE1} does not exist")
        return
    os.environ.setdefault("BLOCKSIM_CACHE_DIR", tempfile.mkdtemp(prefix="bs_bench_"))
    from _hand_w3 import build  # imports numba and blocksim's numba backend

    checked = blocksim.load(CASE1)
    h = checked.base_step
    t0 = time.perf_counter()
    blocksim.run(checked, backend="numba", t_end=10 * h)
    compile_s = time.perf_counter() - t0
    loop: list[float] = []

    def nb_run():
        r = blocksim.run(checked, backend="numba", t_end=args.t)
        loop.append(r.metadata["wall_time_s"])
        return r

    t_nb = timed(nb_run, args.runs)
    res = nb_run()

    # the hand-written loop: compile (kernels are shared with the engine's run above)
    hand, recs, x0 = build(checked)
    plan = plan_for(checked, args.t)
    n_steps = plan.n_steps
    n_rows = n_steps // plan.log_every + 1

    def hand_run() -> tuple[np.ndarray, np.ndarray]:
        # like blocksim's recorder, each run logs into freshly allocated arrays
        logt, logd = np.zeros(n_rows), np.zeros((n_rows, len(plan.log_columns)))
        rows = hand(n_steps, h, x0, logt, logd, *recs)
        assert rows == n_rows
        return logt, logd

    t0 = time.perf_counter()
    hand(10, h, x0, np.zeros(6), np.zeros((6, len(plan.log_columns))), *recs)
    hand_compile_s = time.perf_counter() - t0
    t_hand = timed(hand_run, args.runs)
    logt, logd = hand_run()
    assert np.array_equal(logt, res.time), "hand loop's time column differs from blocksim"
    for j, name in enumerate(plan.log_columns):
        assert np.array_equal(logd[:, j], column(res, name)), f"hand loop differs: {name}"

    t_py = timed(lambda: blocksim.run(checked, backend="python", t_end=args.python_t), 3)
    nb_s = t_nb["median"] / args.t
    lp = float(np.median(loop)) / args.t
    py_s = t_py["median"] / args.python_t
    hd_s = t_hand["median"] / args.t
    n_blocks = len(checked.model.blocks)
    steps = 1.0 / h
    rows = [
        ["numba backend (run)", f"{nb_s * 1e3:.1f}", spread(t_nb), f"{nb_s / hd_s:.2f}",
         f"{1 / nb_s:.1f}", f"{compile_s:.1f}"],
        ["numba backend (loop)", f"{lp * 1e3:.1f}", "", f"{lp / hd_s:.2f}", f"{1 / lp:.1f}",
         ""],
        ["python backend", f"{py_s * 1e3:.0f}", spread(t_py), f"{py_s / hd_s:.0f}",
         f"{1 / py_s:.3f}", ""],
        ["hand-written numba", f"{hd_s * 1e3:.1f}", spread(t_hand), "1.00", f"{1 / hd_s:.1f}",
         f"{hand_compile_s:.1f}"],
    ]
    print(f"W3 thesis case 1: {n_blocks} blocks, rk4 at {h * 1e6:g} µs ({steps:.0f} steps per "
          f"simulated s); numba and hand {args.t} s, python {args.python_t} s simulated; "
          f"median of ≥ {args.runs} runs (≥ 0.5 s of them) after a warm-up; spread = min/max "
          "vs median")
    print("run = blocksim.run() wall incl. plan building; loop = compiled loop only; hand "
          "compile s = after the engine's run (kernels it compiled separately are reused)")
    print(table(rows, ["way", "ms per s simulated", "spread", "ratio to hand", "x real time",
                       "compile s"]))
    print(f"python / numba = {py_s / lp:.0f}; numba loop = {lp / steps / n_blocks * 1e9:.1f} ns "
          f"per block per step; python = {py_s / steps / n_blocks * 1e6:.2f} µs per block "
          "per step")
    print(f"identical logs: blocksim numba == hand-written loop (bitwise, {n_rows} rows x "
          f"{len(plan.log_columns)} columns), w_M(t) = {res['pmsm1.w_M'][-1]:.6f} / "
          f"{res['pmsm2.w_M'][-1]:.6f} rad/s")


if __name__ == "__main__":
    main()
