"""Time to build the loss maps and allocation tables for one drive (issue 13: < 10 s).

Two fresh Python processes share an initially empty numba cache folder: the first
compiles the operating-point solver with the drive's kernels (cold), the second loads it
from the disk cache (warm). Each builds the reference drive's map (diagrams/subsystems/
drive.yaml with the iron-loss map of diagrams/params, 61 speeds × 81 torques to 9000 rpm)
and the loss-minimising tables of control.torque_allocation for two rear motors and for
four motors on two axles (33 speeds × 81 demands).

    python tests/benchmarks/bench_efficiency_map.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).parents[2]

CHILD = r"""
import json, math, time
t0 = time.perf_counter()
c0 = time.process_time()
from blocksim.blocks.control.efficiency_map import build_efficiency_map, load_drive
from blocksim.blocks.control.torque_allocation import TorqueAllocation
t1 = time.perf_counter()
P = {root!r} + "/diagrams/params/"
drive = load_drive({root!r} + "/diagrams/subsystems/drive.yaml", {{
    "machine.iron_loss_map": P + "iron_loss_map_ref.csv", "machine.f_base": 217.8,
    "machine.k_h": 0.017, "machine.k_c": 5.3e-5}})
t2 = time.perf_counter()
m = build_efficiency_map(drive, 9000 * math.pi / 30, 61, 81)
t3 = time.perf_counter()
path = {tmp!r} + "/map.npz"
m.save(path)
TorqueAllocation("a2", TorqueAllocation.Params(n=2, map=path, Ts=1e-3,
                 disconnect=[True, True])).record()
t4 = time.perf_counter()
TorqueAllocation("a4", TorqueAllocation.Params(n=4, map=path, Ts=1e-3, axle=[0, 0, 1, 1],
                 front_share=[0.3, 0.7], disconnect=[True, True, False, False])).record()
t5 = time.perf_counter()
print(json.dumps({{"imports": t1 - t0, "drive": t2 - t1, "map": t3 - t2,
                  "table2": t4 - t3, "table4": t5 - t4, "total": t5 - t1,
                  "cpu": time.process_time() - c0}}))
"""


def child(cache: str, tmp: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["BLOCKSIM_CACHE_DIR"] = cache
    code = CHILD.format(root=str(ROOT), tmp=tmp)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as tmp:
        rows = [("cold (compiles)", child(cache, tmp)), ("warm (disk cache)", child(cache, tmp))]
    print(f"{'process':<20}{'imports':>9}{'drive':>8}{'map':>8}{'2 motors':>10}"
          f"{'4 motors':>10}{'total':>8}{'CPU':>8}   (s)")
    for name, r in rows:
        print(f"{name:<20}{r['imports']:9.2f}{r['drive']:8.2f}{r['map']:8.2f}"
              f"{r['table2']:10.2f}{r['table4']:10.2f}{r['total']:8.2f}{r['cpu']:8.2f}")
    print("total: wall from the imports' end to the tables' end; CPU: the process's CPU time "
          "from its start (imports included)")
    print("target: map + tables for one drive < 10 s "
          + ("(met)" if rows[0][1]["total"] < 10 else "(NOT met cold)"))


if __name__ == "__main__":
    main()
