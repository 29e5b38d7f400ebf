"""Sweeps on other processes: the local pool and a real dask.distributed LocalCluster
(2 worker processes) give the table of a plain loop of blocksim.run, bit for bit, and
every worker process compiles or loads the diagram's loop once."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

import blocksim
from blocksim.sweeps import executors, load_sweep
from blocksim.sweeps.store import FolderStore

from .test_sweeps import COLS, _plain_loop, w2_sweep

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module", autouse=True)
def _no_pool_left():
    """Stop the kept pool after these tests: no worker processes or pool threads stay
    in the test process (an FMU embedding Python crashes with foreign threads around)."""
    yield
    executors.shutdown_pools()


@pytest.fixture(scope="module")
def sweep_and_loop():
    sw = load_sweep(w2_sweep(16))
    return sw, _plain_loop(sw)


def _per_process_loops(folder, what: tuple[str, ...] = ("loops_compiled", "loops_loaded")
                       ) -> dict[int, int]:
    """Loops each worker process compiled or loaded (its counters only grow)."""
    loops: dict[int, int] = defaultdict(int)
    for s in FolderStore(folder, load_sweep(w2_sweep(16))).stats():
        loops[s["pid"]] = max(loops[s["pid"]], sum(s[k] for k in what))
    return dict(loops)


def test_local_pool_equals_the_plain_loop_and_compiles_once_per_worker(sweep_and_loop,
                                                                        tmp_path):
    sw, expected = sweep_and_loop
    executors.shutdown_pools()  # fresh workers: their counters start at this sweep
    table = blocksim.sweep(sw, out=tmp_path, jobs=2, progress=False, batch_size=2)
    assert list(zip(table["y_end"], table["y_int"], strict=True)) == expected
    loops = _per_process_loops(tmp_path)
    assert 1 <= len(loops) <= 2 and set(loops.values()) == {1}  # 8 batches, 1 loop each
    # and each loads the diagram once: its later runs are parameter changes of it
    assert set(_per_process_loops(tmp_path, ("diagram_loads",)).values()) == {1}


def test_pool_runs_on_loaded_diagrams_equal_separate_runs_bit_for_bit():
    from .test_sweeps import MIXED, _separate

    spec = w2_sweep(keep={"signals": ["int.y"]})
    spec["vary"] = [{"list": MIXED * 2}]  # each worker: variants, a swap, a failure
    sw = load_sweep(spec)
    table, ds = blocksim.sweep(sw, jobs=2, progress=False, batch_size=3, traces=True)
    assert list(table["status"]) == (["ok"] * 4 + ["failed", "ok"]) * 2
    assert "non-finite" in table["error"][4] and table["error"][10] == table["error"][4]
    for i in range(len(sw.runs)):
        if i % 6 == 4:
            continue
        res = _separate(sw, i)
        assert table["y_end"][i] == res["int.y"][-1]
        np.testing.assert_array_equal(ds["int.y"][i].values, res["int.y"])


def test_dask_local_cluster_equals_the_pool_and_the_plain_loop(sweep_and_loop, tmp_path):
    from distributed import Client, LocalCluster

    sw, expected = sweep_and_loop
    pool = blocksim.sweep(sw, jobs=2, progress=False, batch_size=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        table = blocksim.sweep(sw, out=tmp_path, client=client, progress=False,
                               batch_size=2)
        batched = blocksim.sweep(sw, client=client, progress=False, batched=True,
                                 batch_size=8)
        by_address = blocksim.sweep(sw, dask=cluster.scheduler_address, progress=False)
    assert list(zip(table["y_end"], table["y_int"], strict=True)) == expected
    assert table[COLS].equals(pool[COLS]) and batched[COLS].equals(pool[COLS])
    assert by_address[COLS].equals(pool[COLS])  # --dask tcp://…: a running scheduler
    loops = _per_process_loops(tmp_path)
    assert set(loops.values()) == {1}
    assert set(_per_process_loops(tmp_path, ("diagram_loads",)).values()) == {1}


def test_dask_local_from_the_command_line(run_cli, tmp_path):
    import pandas as pd
    import yaml

    spec = w2_sweep(6)
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(spec))
    code, _, err = run_cli("sweep", path, "-o", tmp_path / "out", "--dask", "local", "-j", "2",
                           "--no-progress")
    assert code == 0, err
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    serial = blocksim.sweep(spec, jobs=1, progress=False)
    assert table[COLS].equals(serial[COLS])



def test_a_pool_whose_worker_died_is_started_again(sweep_and_loop, tmp_path):
    import os
    import signal
    import time

    sw, expected = sweep_and_loop
    blocksim.sweep(sw, out=tmp_path / "a", jobs=2, progress=False, batch_size=2)
    os.kill(FolderStore(tmp_path / "a", sw).stats()[0]["pid"], signal.SIGKILL)
    deadline = time.monotonic() + 10
    while not getattr(executors._POOLS[2], "_broken", False) and time.monotonic() < deadline:
        time.sleep(0.05)  # the pool's manager thread notices the dead worker
    table = blocksim.sweep(sw, out=tmp_path / "b", jobs=2, progress=False, batch_size=2)
    assert list(zip(table["y_end"], table["y_int"], strict=True)) == expected
