"""Speed of the shipped thesis diagrams: cold compile, cached start, wall time per
simulated second and × real time, on the compiled backend.

Each case runs in fresh processes through the command line, as a user runs it: first with
an empty cache folder (cold: the compile), then again with that cache (cached: the start
of a second process). The simulated time per case is a stretch of its full run (``--full``
runs every case to its own end; case 3 then takes minutes). Targets of issue 10: case 2
(two thermal drives and the detailed vehicle per approach) ≥ 20× real time; case 3's
full run under 2 minutes after compilation.

Side by side: a case whose diagram holds independent parts (the three cars of case 3,
the two approaches of case 2, the two variants of cases 1 and 4) runs them in a thread
each (engine/side_by_side.py) in runs of at least 10⁵ base steps; the lines "side by side"
give the wall time per simulated second of the parts side by side and of the diagram as
one loop (``BLOCKSIM_THREADS=1``), alternating in one process, and their ratio.

CPU/sim s is the CPU time of a run alone (the least of three, in one process with the
compiled loop loaded): on a shared machine wall times vary by 2× from run to run. A case
whose vehicle side is integrated at the communication step (``side_solver:``) is also
run with that option removed (every block at the base step; a copy of the file next to
it), alternating with the shipped one in the same process, so the line "one step" shows
what the option saves.

    python tests/benchmarks/bench_thesis_cases.py [--full] [--only case2_vehicle_models]
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).parents[2]
THESIS = ROOT / "diagrams" / "thesis"
#: case → (simulated stretch in s for the quick table, full end time in s)
CASES = {
    "case1_pmsm_models": (1.0, 1.0),
    "coupling_torque_open": (5.0, 5.0),
    "coupling_torque_closed": (5.0, 5.0),
    "coupling_speed_open": (5.0, 5.0),
    "coupling_speed_closed": (5.0, 5.0),
    "case2_vehicle_models": (10.0, 30.0),
    "case3_drivers": (30.0, 1650.0),
    "case4_slip_control": (6.5, 6.5),
}
RESULT = re.compile(r"([\d.]+) s wall, (\w+) backend(?:, compiled in ([\d.]+) s)?")


def run(case: str, t_end: float, cache: str) -> dict[str, float]:
    """One ``blocksim run`` in a new process; its wall times."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["BLOCKSIM_CACHE_DIR"] = cache
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "blocksim.cli", "run", str(THESIS / f"{case}.yaml"),
               "-o", f"{out}/r.csv", "--t-end", str(t_end), "--no-progress", "--no-figures",
               "--backend", "numba"]
        t0 = time.perf_counter()
        done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
        total = time.perf_counter() - t0
    m = RESULT.search(done.stdout)
    if m is None:
        raise RuntimeError(f"{case}: no timing in the output:\n{done.stdout}\n{done.stderr}")
    return {"loop": float(m.group(1)), "compile": float(m.group(3) or 0.0), "process": total}


CPU_RUN = """
import sys, time, blocksim
t_end, rounds = float(sys.argv[1]), int(sys.argv[2])
checked = [blocksim.load(path) for path in sys.argv[3:]]
for c in checked:
    blocksim.run(c, t_end=t_end, backend="numba")  # compiles or loads the loop
best = [float("inf")] * len(checked)
for _ in range(rounds):  # alternating: both see the same load on the machine
    for i, c in enumerate(checked):
        t0 = time.process_time()
        blocksim.run(c, t_end=t_end, backend="numba")  # the runner reused: nothing loaded
        best[i] = min(best[i], time.process_time() - t0)
print(*best)
"""


def cpu(cases: list[str], t_end: float, cache: str, rounds: int = 3) -> list[float]:
    """CPU seconds of a run of each case (the least of ``rounds``, alternating), in one
    new process: unlike wall time, not inflated by other work on the machine."""
    env = {**os.environ, "BLOCKSIM_CACHE_DIR": cache}
    paths = [str(THESIS / f"{c}.yaml") for c in cases]
    done = subprocess.run([sys.executable, "-c", CPU_RUN, str(t_end), str(rounds), *paths],
                          env=env, capture_output=True, text=True, check=True)
    return [float(v) for v in done.stdout.split()]


WALL_RUN = """
import os, sys, time, blocksim
t_end, rounds = float(sys.argv[1]), int(sys.argv[2])
c = blocksim.load(sys.argv[3])
best = {}
for threads in ("1", "", "1", "") + ("1", "") * (rounds - 1):  # first pair: compile
    os.environ["BLOCKSIM_THREADS"] = threads
    t0 = time.perf_counter()
    res = blocksim.run(c, t_end=t_end, backend="numba")
    dt = time.perf_counter() - t0
    key = res.metadata.get("parts", 1)
    best[key] = min(best.get(key, float("inf")), dt)
print(max(best), best[1], best[max(best)])
"""


def side_by_side(case: str, t_end: float, cache: str, rounds: int = 3
                 ) -> tuple[int, float, float]:
    """(parts, wall s of the whole loop, wall s of the parts side by side): the least of
    ``rounds`` runs each, alternating, in one new process."""
    env = {**os.environ, "BLOCKSIM_CACHE_DIR": cache}
    done = subprocess.run([sys.executable, "-c", WALL_RUN, str(t_end), str(rounds),
                           str(THESIS / f"{case}.yaml")],
                          env=env, capture_output=True, text=True, check=True)
    n, whole, parts = done.stdout.split()
    return int(n), float(whole), float(parts)


def one_step_copy(case: str) -> str | None:
    """A copy of the case without ``side_solver:`` (None when it has none)."""
    text = (THESIS / f"{case}.yaml").read_text()
    if "side_solver" not in text:
        return None
    stripped = re.sub(r",\s*side_solver: \{[^}]*\}", "", text)
    name = f"_bench_{case}_one_step"
    (THESIS / f"{name}.yaml").write_text(stripped)
    return name


#: case 2's approach 1 (simplified car, its drives and torque request): left out by
#: :func:`approach_2` to time approach 2 alone (the issue's ≥ 20× real time is per approach)
APPROACH_1 = {"simple", "drive1_rl", "drive1_rr", "Tw1_rl", "Tw1_rr", "reached_1", "latch_1",
              "request_1", "lpf_1"}


def approach_2() -> list[str]:
    """Copies of case 2 with approach 2 alone, as shipped and without ``side_solver:``."""
    import yaml

    d = yaml.safe_load((THESIS / "case2_vehicle_models.yaml").read_text())
    d["blocks"] = {k: v for k, v in d["blocks"].items() if k not in APPROACH_1}
    conns = []
    for c in d["connections"]:
        src, dsts = (x.strip() for x in c.split("->"))
        keep = [x.strip() for x in dsts.split(",") if x.strip().split(".")[0] not in APPROACH_1]
        if src.split(".")[0] not in APPROACH_1 and keep:
            conns.append(f"{src} -> {', '.join(keep)}")
    d["connections"] = conns
    d["cosim"] = [b for b in d["cosim"] if not set(b["blocks"]) & APPROACH_1]
    d["log"]["signals"] = [x for x in d["log"]["signals"] if x.split(".")[0] not in APPROACH_1]
    d.pop("plot", None)
    names = ["_bench_case2_approach_2", "_bench_case2_approach_2_one_step"]
    (THESIS / f"{names[0]}.yaml").write_text(yaml.safe_dump(d, sort_keys=False))
    for b in d["cosim"]:
        b.pop("side_solver", None)
    (THESIS / f"{names[1]}.yaml").write_text(yaml.safe_dump(d, sort_keys=False))
    return names


def main(full: bool, only: list[str]) -> None:
    print(f"{'case':28s} {'sim s':>7s} {'cold compile':>13s} {'cached start':>13s} "
          f"{'wall/sim s':>11s} {'x real time':>11s} {'CPU/sim s':>10s}")
    for case, (quick, end) in CASES.items():
        if only and case not in only:
            continue
        t_end = end if full else quick
        copy = one_step_copy(case)
        try:
            with tempfile.TemporaryDirectory() as cache:
                cold = run(case, t_end, cache)
                warm = run(case, t_end, cache)
                cpus = cpu([case] + ([copy] if copy else []), min(t_end, 10.0), cache)
                n, whole, parts = side_by_side(case, min(t_end, 10.0), cache)
        finally:
            if copy:
                (THESIS / f"{copy}.yaml").unlink()
        start = warm["process"] - warm["loop"]
        per = warm["loop"] / t_end
        per_cpu = cpus[0] / min(t_end, 10.0)
        print(f"{case:28s} {t_end:7.1f} {cold['compile']:12.1f}s {start:12.2f}s "
              f"{per * 1e3:9.1f}ms {1.0 / per:10.1f}x {per_cpu * 1e3:8.1f}ms")
        if not full and end > quick:
            print(f"{'':28s} full run ({end:g} s) ≈ {per_cpu * end:.0f} s of CPU after "
                  "compilation")
        stretch = min(t_end, 10.0)
        if n > 1:
            print(f"{'  side by side':28s} {stretch:7.1f} {n:5d} parts {'':19s} "
                  f"{parts / stretch * 1e3:9.1f}ms {stretch / parts:10.1f}x   as one loop "
                  f"{whole / stretch * 1e3:.1f}ms: {whole / parts:.2f}x less wall time")
            if end > stretch:
                print(f"{'':28s} full run ({end:g} s) ≈ {parts / stretch * end:.0f} s of "
                      f"wall time after compilation side by side ({whole / stretch * end:.0f}"
                      " s as one loop)")
        if copy:
            cpu1 = cpus[1] / min(t_end, 10.0)
            print(f"{'  one step (no side_solver)':28s} {'':7s} {'':13s} {'':13s} {'':11s} "
                  f"{'':11s} {cpu1 * 1e3:8.1f}ms   side_solver: {cpu1 / per_cpu:.2f}x less CPU")
        if case == "case2_vehicle_models":
            names = approach_2()
            try:
                with tempfile.TemporaryDirectory() as cache:
                    a, b = (v / 5.0 for v in cpu(names, 5.0, cache))
            finally:
                for n in names:
                    (THESIS / f"{n}.yaml").unlink()
            print(f"{'  approach 2 alone':28s} {5.0:7.1f} {'':13s} {'':13s} {'':11s} "
                  f"{1.0 / a:10.1f}x {a * 1e3:8.1f}ms   (one step: {b * 1e3:.1f}ms, "
                  f"{1.0 / b:.1f}x real time)")


if __name__ == "__main__":
    args = sys.argv[1:]
    main("--full" in args, [a for a in args[args.index("--only") + 1:]] if "--only" in args
         else [])
