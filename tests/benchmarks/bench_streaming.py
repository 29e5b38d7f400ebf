"""Long run with the log streamed to a CSV (or Parquet) file under a memory budget.

W1 (PI current loop, rk4 at 62.5 µs) for 1800 s, logging plant.y and pi.y every 1 ms
(1.8 million rows): the log would need ~43 MB in memory; streamed in chunks of at most
``--budget`` bytes it needs one chunk. Peak memory is measured two ways: the peak of
Python/NumPy allocations during the run (tracemalloc, which sees every NumPy buffer) and
the process's peak resident set growth over the run (getrusage).

    python tests/benchmarks/bench_streaming.py [--t-end 1800] [--budget 4e6] [--format parquet]
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _bench_common import w1_diagram  # noqa: E402

from blocksim.streaming import run_to_file  # noqa: E402


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--t-end", type=float, default=1800.0)
    ap.add_argument("--budget", type=float, default=4e6, help="bytes of log rows in memory")
    ap.add_argument("--format", choices=["csv", "parquet"], default="csv")
    args = ap.parse_args()
    os.environ.setdefault("BLOCKSIM_CACHE_DIR", tempfile.mkdtemp(prefix="bs_bench_"))
    out = Path(tempfile.mkdtemp(prefix="bs_stream_")) / f"w1_long.{args.format}"
    d = w1_diagram(args.t_end, log_interval=1e-3)
    run_to_file(w1_diagram(1e-2, log_interval=1e-3), out)  # compile first
    rss0 = rss_mb()
    tracemalloc.start()
    t0 = time.perf_counter()
    info = run_to_file(d, out, memory_budget=int(args.budget))
    wall = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    arrow = ""
    if args.format == "parquet":  # pyarrow allocates outside tracemalloc's view
        import pyarrow as pa

        arrow = f", pyarrow pool peak {pa.default_memory_pool().max_memory() / 1e6:.2f} MB"
    rows = info["rows"]
    full_log = rows * 3 * 8
    print(f"W1 for {args.t_end:g} s simulated ({args.t_end / 62.5e-6:.3g} steps), log every 1 ms "
          f"-> {rows} rows x 3 columns")
    print(f"  memory budget for log rows : {args.budget / 1e6:.2f} MB "
          f"(the whole log would be {full_log / 1e6:.1f} MB)")
    print(f"  chunks written             : {info['chunks']}")
    print(f"  peak traced allocations    : {peak / 1e6:.2f} MB during the run "
          f"(chunk buffers + formatting){arrow}")
    print(f"  peak RSS growth            : {rss_mb() - rss0:.1f} MB (process peak "
          f"{rss_mb():.0f} MB, of which numba/LLVM before the run {rss0:.0f} MB)")
    print(f"  wall time                  : {wall:.1f} s ({info['wall_time_s']:.1f} s in the "
          f"loop incl. writing), file {out.stat().st_size / 1e6:.0f} MB")


if __name__ == "__main__":
    main()
