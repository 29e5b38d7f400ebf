"""W3 "drive": the thesis case-1 diagram (two PMSM drives with FOC, inverters, gears).

Runs ``diagrams/thesis/case1_pmsm_models.yaml`` on the numba and python backends and
prints wall time per simulated second and the ratio between them. (The issue also asks
for a hand-written numba loop of the same equations; it is not written yet.)
Skips when the diagram is absent.

    python tests/benchmarks/bench_w3_drive.py [--runs 5] [--t 0.2] [--python-t 0.01]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _bench_common import spread, table, timed  # noqa: E402

import blocksim  # noqa: E402

CASE1 = Path(__file__).parents[2] / "diagrams" / "thesis" / "case1_pmsm_models.yaml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--t", type=float, default=0.2, help="simulated seconds (numba)")
    ap.add_argument("--python-t", type=float, default=0.01, help="simulated seconds (python)")
    args = ap.parse_args()
    if not CASE1.exists():
        print(f"W3 skipped: {CASE1} does not exist")
        return
    os.environ.setdefault("BLOCKSIM_CACHE_DIR", tempfile.mkdtemp(prefix="bs_bench_"))
    checked = blocksim.load(CASE1)
    h = checked.base_step
    t0 = time.perf_counter()
    blocksim.run(checked, backend="numba", t_end=10 * h)
    compile_s = time.perf_counter() - t0
    loop: list[float] = []

    def nb_run():
        r = blocksim.run(checked, backend="numba", t_end=args.t)
        loop.append(r.metadata["wall_time_s"])

    t_nb = timed(nb_run, args.runs)
    t_py = timed(lambda: blocksim.run(checked, backend="python", t_end=args.python_t), 3)
    nb_s = t_nb["median"] / args.t
    lp = sorted(loop)[len(loop) // 2] / args.t
    py_s = t_py["median"] / args.python_t
    n_blocks = len(checked.model.blocks)
    steps = 1.0 / h
    rows = [
        ["numba backend (run)", f"{nb_s * 1e3:.1f}", spread(t_nb), f"{1 / nb_s:.1f}",
         f"{compile_s:.1f}"],
        ["numba backend (loop)", f"{lp * 1e3:.1f}", "", f"{1 / lp:.1f}", ""],
        ["python backend", f"{py_s * 1e3:.0f}", spread(t_py), f"{1 / py_s:.3f}", ""],
    ]
    print(f"W3 thesis case 1: {n_blocks} blocks, rk4 at {h * 1e6:g} µs ({steps:.0f} steps per "
          f"simulated s); numba {args.t} s, python {args.python_t} s simulated; median of "
          f"{args.runs} (python 3) runs after a warm-up")
    print(table(rows, ["way", "ms per s simulated", "spread", "x real time", "compile s"]))
    print(f"python / numba = {py_s / lp:.0f}; numba loop = {lp / steps / n_blocks * 1e9:.1f} ns "
          f"per block per step; python = {py_s / steps / n_blocks * 1e6:.2f} µs per block "
          "per step")


if __name__ == "__main__":
    main()
