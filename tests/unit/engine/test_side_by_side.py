"""Independent parts of a diagram run side by side (engine/parts.py, engine/side_by_side.py):
the parts found, their rows joined, results bitwise those of the diagram run as one loop,
failures and interrupts of one part stop all and keep the rows all of them computed."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import blocksim
from blocksim import side_by_side
from blocksim.errors import BlocksimError, SimulationError
from blocksim.parts import plan_parts
from blocksim.plan import plan_for
from blocksim.recorder import Recorder, RecorderSink
from blocksim.streaming import run_to_file

W = {"a": 3.0, "b": 5.0, "c": 7.0}  # rad/s, the oscillators' natural frequencies


def oscillators(names=("a", "b"), t_end: float = 2.0, signals=None, cosim=None,
                extra=None) -> dict:
    """Undamped oscillators x'' = −w²·x + u, each its own part; one shared source u
    (a step) and a logged clock, which read nothing."""
    blocks = {"u": {"type": "sources.step", "params": {"t_step": 0.3, "final": 1.0}},
              "clock": {"type": "sources.clock"}}
    conns = []
    for n in names:
        blocks[f"{n}_x"] = {"type": "linear.integrator", "params": {"x0": 0.1}}
        blocks[f"{n}_v"] = {"type": "linear.integrator"}
        blocks[f"{n}_k"] = {"type": "math.gain", "params": {"k": -W[n] ** 2}}
        blocks[f"{n}_a"] = {"type": "math.sum", "params": {"signs": "++"}}
        conns += [f"{n}_x.y -> {n}_k.u", f"{n}_k.y -> {n}_a.u1", f"u.y -> {n}_a.u2",
                  f"{n}_a.y -> {n}_v.u", f"{n}_v.y -> {n}_x.u"]
    d = {"blocksim": 1, "blocks": {**blocks, **(extra or {}).get("blocks", {})},
         "connections": conns + (extra or {}).get("connections", []),
         "solver": {"method": "rk4", "step": 1e-3, "t_end": t_end},
         "log": {"interval": 1e-2}}
    if signals is not None:
        d["log"]["signals"] = signals
    if cosim is not None:
        d["cosim"] = cosim
    return d


@pytest.fixture
def side_by_side_always(monkeypatch):
    """Parts side by side however short the run (and on any machine: two threads)."""
    monkeypatch.setattr(side_by_side, "MIN_STEPS", 0)
    monkeypatch.setenv("BLOCKSIM_THREADS", "2")


def run_both(d, monkeypatch, **kw):
    parts = blocksim.run(d, backend="numba", **kw)
    monkeypatch.setenv("BLOCKSIM_THREADS", "1")
    whole = blocksim.run(d, backend="numba", **kw)
    monkeypatch.setenv("BLOCKSIM_THREADS", "2")
    return parts, whole


def test_parts_are_the_connected_groups_with_shared_sources_copied():
    p = plan_for(blocksim.load(oscillators(("a", "b", "c"))))
    parts = plan_parts(p)
    assert parts is not None and len(parts) == 3
    names = [set(q.checked.model.blocks) for q in parts]
    for n, blocks in zip("abc", names, strict=True):
        assert {f"{n}_x", f"{n}_v", f"{n}_k", f"{n}_a", "u"} <= blocks  # u in each part
    assert "clock" in names[0] and "clock" not in names[1]
    # every logged column in exactly one part, none lost
    columns = [c for q in parts for c in q.log_columns]
    assert sorted(columns) == sorted(p.log_columns)
    assert all((q.h, q.n_steps, q.log_every) == (p.h, p.n_steps, p.log_every) for q in parts)


def test_a_diagram_of_one_part_is_not_split():
    d = oscillators(("a",), extra={"connections": []})
    assert plan_parts(plan_for(blocksim.load(d))) is None


@pytest.mark.usefixtures("side_by_side_always")
def test_parts_side_by_side_equal_the_whole_loop_bitwise(monkeypatch):
    d = oscillators(("a", "b", "c"))
    parts, whole = run_both(d, monkeypatch)
    assert parts.metadata["parts"] == 3 and "parts" not in whole.metadata
    assert parts.columns == whole.columns
    assert np.array_equal(parts.time, whole.time)
    assert np.array_equal(parts.data, whole.data)
    python = blocksim.run(d, backend="python")
    assert np.array_equal(parts.data, python.data)
    # the analytical solution, so the joined columns are the right ones (rk4's error is
    # first order in h at the step's edge: 6e-5; a column of another part is off by 0.1)
    t = parts.time
    for n, w in W.items():
        exact = 0.1 * np.cos(w * t) + np.where(t >= 0.3, (1 - np.cos(w * (t - 0.3))) / w**2, 0)
        assert np.max(np.abs(parts[f"{n}_x.y"] - exact)) < 1e-3


@pytest.mark.usefixtures("side_by_side_always")
def test_logged_aliases_order_and_a_cosim_side_in_one_part(monkeypatch):
    signals = ["b_x.y", "clock.y", "a_v.y", "u.y", "a_x.y"]
    cosim = [{"name": "slow_b", "blocks": ["b_v", "b_x"], "step": 1e-2,
              "side_solver": {"side": "inside"}}]
    d = oscillators(("a", "b"), signals=signals, cosim=cosim)
    assert len(plan_parts(plan_for(blocksim.load(d)))) == 2
    parts, whole = run_both(d, monkeypatch)
    assert parts.metadata["parts"] == 2
    assert parts.columns == whole.columns == signals
    assert np.array_equal(parts.data, whole.data)


def test_a_boundary_integrating_its_outside_keeps_the_diagram_whole():
    cosim = [{"name": "slow_b", "blocks": ["b_v", "b_x"], "step": 1e-2,
              "side_solver": {"side": "outside"}}]
    assert plan_parts(plan_for(blocksim.load(oscillators(("a", "b"), cosim=cosim)))) is None


@pytest.mark.usefixtures("side_by_side_always")
def test_streamed_to_a_file_the_same_rows(monkeypatch, tmp_path):
    d = oscillators(("a", "b"))
    out = run_to_file(d, tmp_path / "parts.csv", memory_budget=4096)
    assert out["chunks"] > 1
    monkeypatch.setenv("BLOCKSIM_THREADS", "1")
    run_to_file(d, tmp_path / "whole.csv", memory_budget=4096)
    assert (tmp_path / "parts.csv").read_text() == (tmp_path / "whole.csv").read_text()


def failing(t_fail: float = 0.5) -> dict:
    """Part a is fine; part b divides by (t − t_fail): infinite at t_fail."""
    extra = {"blocks": {"t_b": {"type": "sources.clock"},
                        "t0": {"type": "sources.constant", "params": {"value": t_fail}},
                        "gap": {"type": "math.sum", "params": {"signs": "+-"}},
                        "one": {"type": "sources.constant", "params": {"value": 1.0}},
                        "inv": {"type": "math.product", "params": {"ops": "*/"}},
                        "sink_b": {"type": "math.sum", "params": {"signs": "++"}}},
             "connections": ["t_b.y -> gap.u1", "t0.y -> gap.u2", "one.y -> inv.u1",
                             "gap.y -> inv.u2", "inv.y -> sink_b.u1", "b_x.y -> sink_b.u2"]}
    return oscillators(("a", "b"), t_end=5.0, extra=extra)


@pytest.mark.usefixtures("side_by_side_always")
def test_a_failing_part_stops_the_run_and_keeps_the_rows_of_all_parts(monkeypatch):
    d = failing(0.5)
    assert len(plan_parts(plan_for(blocksim.load(d)))) == 2
    with pytest.raises(SimulationError) as parts:
        blocksim.run(d, backend="numba")
    monkeypatch.setenv("BLOCKSIM_THREADS", "1")
    with pytest.raises(SimulationError) as whole:
        blocksim.run(d, backend="numba")
    assert "inv.y" in str(parts.value) and "t = 0.5 s" in str(parts.value)
    assert str(parts.value) == str(whole.value)
    rp, rw = parts.value.results, whole.value.results
    assert rp.status == "failed" and rp.time[-1] == pytest.approx(0.49)
    assert np.array_equal(rp.time, rw.time) and np.array_equal(rp.data, rw.data)


@pytest.mark.usefixtures("side_by_side_always")
def test_an_interrupt_stops_every_part(monkeypatch):
    d = oscillators(("a", "b"), t_end=50.0)

    def progress(t: float, t_end: float) -> None:
        if t > 5.0:
            raise KeyboardInterrupt

    with pytest.raises(SimulationError, match="interrupted") as exc:
        blocksim.run(d, backend="numba", progress=progress)
    res = exc.value.results
    assert res.status == "interrupted" and 4.9 <= res.time[-1] < 50.0
    whole = blocksim.run(d, backend="numba", t_end=float(res.time[-1]))
    assert np.array_equal(res.data, whole.data[: res.data.shape[0]])


def test_thread_setting_is_checked(monkeypatch):
    monkeypatch.setenv("BLOCKSIM_THREADS", "two")
    with pytest.raises(BlocksimError, match="BLOCKSIM_THREADS"):
        side_by_side.thread_limit()
    monkeypatch.setenv("BLOCKSIM_THREADS", "1")
    monkeypatch.setattr(side_by_side, "MIN_STEPS", 0)
    p = plan_for(blocksim.load(oscillators(("a", "b"))))
    from blocksim.solvers import TABLEAUX

    assert side_by_side.parts_to_run(p, TABLEAUX["rk4"]) is None


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.integers(1, 7), min_size=1, max_size=12), min_size=2,
                max_size=4))
def test_join_gives_every_row_once_in_order_whatever_the_chunks(chunks):
    """Each part hands its rows in chunks of its own sizes (interleaved here in turn,
    in one thread); the sink gets each row once, all columns of a row together."""
    n = min(sum(c) for c in chunks)
    k = len(chunks)
    rec = Recorder.__new__(Recorder)
    rec.time, rec.data, rec.count = np.zeros(1), np.zeros((1, k)), 0
    rec.idx = np.arange(k)
    join = side_by_side.Join(RecorderSink(rec), [np.array([k - 1 - i]) for i in range(k)],
                             k, [10**9] * k)
    sent = [0] * k
    sizes = [list(c) for c in chunks]
    while any(sent[i] < n for i in range(k)):
        for i in range(k):
            if sent[i] < n and sizes[i]:
                m = min(sizes[i].pop(0), n - sent[i])
            elif sent[i] < n:
                m = n - sent[i]
            else:
                continue
            rows = np.arange(sent[i], sent[i] + m, dtype=float)
            join.put(i, rows, (rows + 1000 * i)[:, None])
            sent[i] += m
    assert rec.count == n
    assert np.array_equal(rec.time[:n], np.arange(n))
    for i in range(k):
        assert np.array_equal(rec.data[:n, k - 1 - i], np.arange(n) + 1000 * i)


def test_check_lists_the_parts(run_cli, tmp_path):
    import yaml

    path = tmp_path / "three.yaml"
    path.write_text(yaml.safe_dump(oscillators(("a", "b", "c")), sort_keys=False))
    code, out, _ = run_cli("check", path)
    assert code == 0 and "independent parts: 3" in out
    assert "1. 6 blocks: u, clock, a_x, a_v, a_k, a_a" in out
    assert "3. 5 blocks: u, c_x" in out
