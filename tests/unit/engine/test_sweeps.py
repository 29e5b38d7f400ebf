"""Sweeps: the sweep file and its errors, sampling, metrics against closed forms, failure
isolation, resume, batched compiled runs, compile counts (in this process)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import blocksim
from blocksim.errors import DiagramError
from blocksim.results import Results
from blocksim.sweeps import executors, load_sweep, metrics, sampling
from blocksim.sweeps.spec import Metric

ROOT = Path(__file__).parents[3]
MSD_SWEEP = ROOT / "diagrams" / "sweeps" / "mass_spring_damper.yaml"
MSD = ROOT / "diagrams" / "examples" / "mass_spring_damper.yaml"


def w2(n: int = 10, t_end: float = 0.2) -> dict:
    """W2 of the benchmarks: N unit gains, an integrator, a feedback gain of −1."""
    blocks = {"int": {"type": "linear.integrator", "params": {"x0": 1.0}},
              "fb": {"type": "math.gain", "params": {"k": -1.0}}}
    conns, prev = ["int.y -> fb.u"], "fb"
    for i in range(n):
        blocks[f"g{i}"] = {"type": "math.gain", "params": {"k": 1.0}}
        conns.append(f"{prev}.y -> g{i}.u")
        prev = f"g{i}"
    conns.append(f"{prev}.y -> int.u")
    return {"blocksim": 1, "blocks": blocks, "connections": conns,
            "solver": {"method": "euler", "step": 1e-4, "t_end": t_end},
            "log": {"interval": 1e-3, "signals": ["int.y"]}}


def w2_sweep(n_runs: int = 12, **extra) -> dict:
    return {"blocksim": 1, "diagram": w2(), "backend": "numba",
            "vary": [{"sample": {"method": "lhs", "n": n_runs, "seed": 7,
                                 "ranges": {"g3.k": [0.5, 1.5], "int.x0": [0.5, 2.0]}}}],
            "metrics": {"y_end": {"signal": "int.y", "kind": "final"},
                        "y_int": {"signal": "int.y", "kind": "integral"}}, **extra}


COLS = ["run", "g3.k", "int.x0", "y_end", "y_int", "status", "error"]


# --- the sweep file -------------------------------------------------------------------
def test_shipped_small_sweep_has_the_grid_in_order():
    sw = load_sweep(MSD_SWEEP)
    assert len(sw.runs) == 12
    assert sw.runs[0] == {"k": 1.0, "c": 0.2} and sw.runs[1] == {"k": 1.0, "c": 0.4}
    assert sw.runs[-1] == {"k": 8.0, "c": 0.8}
    assert sw.diagram == MSD.resolve()


@pytest.mark.parametrize("text, line, words", [
    ("blocksim: 1\ndiagram: {d}\nvary:\n  - grid: {{k: [1, 2]}}\nmetrics:\n"
     "  a: {{signal: position.y, kind: final, treshold: 1}}\n", 6, "unknown key"),
    ("blocksim: 1\ndiagram: {d}\nvary:\n  - zip: {{k: [1, 2], c: [1]}}\n"
     "metrics: {{a: {{signal: position.y, kind: final}}}}\n", 4, "one length"),
    ("blocksim: 1\ndiagram: {d}\nmetrics:\n  a: {{signal: position.y, kind: crossing}}\n",
     4, "threshold"),
    ("blocksim: 1\ndiagram: {d}\nvary:\n  - grid: {{k: [1]}}\nlabels: [mu]\n"
     "metrics: {{a: {{signal: position.y, kind: final}}}}\n", 5, "not varied"),
    ("blocksim: 1\ndiagram: {d}\nvary:\n  - grid: {{k: [1]}}\n  - grid: {{k: [2]}}\n"
     "metrics: {{a: {{signal: position.y, kind: final}}}}\n", 5, "varies twice"),
    ("blocksim: 1\ndiagram: nowhere.yaml\nmetrics: {{a: {{signal: x.y, kind: final}}}}\n",
     2, "diagram not found"),
    ("blocksim: 1\ndiagram: {d}\n", 1, "metrics"),
])
def test_sweep_file_errors_say_file_and_line(write, text, line, words):
    path = write("s.yaml", text.format(d=MSD))
    with pytest.raises(DiagramError) as exc:
        load_sweep(path)
    assert f"s.yaml:{line}" in str(exc.value) and words in str(exc.value)


def test_unknown_names_and_signals_stop_the_sweep_before_any_run(write):
    path = write("s.yaml", f"""
        blocksim: 1
        diagram: {MSD}
        vary:
          - grid: {{k: [1.0]}}
          - grid: {{stiffness: [1.0]}}
          - grid: {{spring.gain: [1.0]}}
        metrics:
          a: {{signal: position.z, kind: final}}
        """)
    with pytest.raises(DiagramError) as exc:
        blocksim.sweep(path, jobs=1, progress=False)
    text = str(exc.value)
    assert "s.yaml:5: 'stiffness' is neither a parameter" in text
    assert "s.yaml:6: 'spring.gain'" in text
    assert "position.z" in text and "'k'" not in text


def test_cli_sweep_errors_exit_2(run_cli, write, tmp_path):
    path = write("s.yaml", f"blocksim: 1\ndiagram: {MSD}\nmetrics: {{a: {{signal: "
                           "position.y, kind: mean, t_from: 2, t_to: 1}}\n")
    code, _, err = run_cli("sweep", path, "-o", tmp_path / "out")
    assert code == 2 and "s.yaml:3" in err and "t_to must be after t_from" in err


# --- sampling -------------------------------------------------------------------------
def test_grid_zip_and_product():
    g = sampling.grid({"a": [1, 2], "b": [10, 20, 30]})
    assert [(r["a"], r["b"]) for r in g] == [(1, 10), (1, 20), (1, 30), (2, 10), (2, 20),
                                             (2, 30)]
    z = sampling.zipped({"a": [1, 2], "f": ["x", "y"]})
    assert z == [{"a": 1, "f": "x"}, {"a": 2, "f": "y"}]
    assert len(sampling.product([g, z])) == 12 and sampling.product([]) == [{}]


def test_latin_hypercube_puts_one_point_in_every_slice_and_repeats_with_its_seed():
    n = 40
    runs = sampling.sample("lhs", n, 5, {"a": (2.0, 4.0, False), "b": (1e-3, 1e1, True)})
    a = np.array([r["a"] for r in runs])
    b = np.log10([r["b"] for r in runs])
    for col, lo, hi in ((a, 2.0, 4.0), (b, -3.0, 1.0)):
        slices = np.floor((col - lo) / (hi - lo) * n).astype(int)
        assert sorted(slices) == list(range(n))  # stratified in every dimension
    assert runs == sampling.sample("lhs", n, 5, {"a": (2.0, 4.0, False),
                                                 "b": (1e-3, 1e1, True)})
    assert runs != sampling.sample("lhs", n, 6, {"a": (2.0, 4.0, False),
                                                 "b": (1e-3, 1e1, True)})
    r = sampling.sample("random", 1000, 1, {"a": (2.0, 4.0, False)})
    assert all(2.0 <= x["a"] < 4.0 for x in r)
    assert abs(np.mean([x["a"] for x in r]) - 3.0) < 0.05  # uniform: mean (lo+hi)/2


# --- metrics ----------------------------------------------------------------------------
def _res(t, **cols):
    names = list(cols)
    return Results(np.asarray(t, float), np.stack([cols[n] for n in names], axis=1), names)


def test_metrics_of_a_sine_against_closed_forms():
    t = np.linspace(0.0, math.pi, 20001)
    res = _res(t, y=np.sin(t), r=np.zeros_like(t))
    m = lambda **kw: metrics.compute(Metric(signal="y", **kw), res)  # noqa: E731
    assert m(kind="integral") == pytest.approx(2.0, rel=1e-8)  # ∫0^π sin = 2
    assert m(kind="mean") == pytest.approx(2.0 / math.pi, rel=1e-8)
    assert m(kind="rms") == pytest.approx(math.sqrt(0.5), rel=1e-8)
    assert m(kind="rms_error", reference="r") == pytest.approx(math.sqrt(0.5), rel=1e-8)
    assert m(kind="rms_error", value=1.0) == pytest.approx(
        math.sqrt(1.5 - 4.0 / math.pi), rel=1e-7)  # ∫(sin−1)² / π = 3/2 − 4/π
    assert m(kind="max") == pytest.approx(1.0) and m(kind="final") == pytest.approx(0.0)
    assert m(kind="crossing", threshold=0.5, direction="up") == pytest.approx(
        math.pi / 6, abs=1e-8)
    assert m(kind="crossing", threshold=0.5, direction="down") == pytest.approx(
        5 * math.pi / 6, abs=1e-8)
    assert math.isnan(m(kind="crossing", threshold=2.0))
    assert m(kind="value_at", t=math.pi / 2) == pytest.approx(1.0, abs=1e-8)
    assert m(kind="max", t_from=2.0) == pytest.approx(math.sin(2.0), abs=1e-4)


def test_linear_crossing_is_exact_between_samples():
    res = _res([0.0, 1.0, 2.0], y=np.array([0.0, 1.0, 3.0]))
    assert metrics.compute(Metric(signal="y", kind="crossing", threshold=2.0), res) == 1.5


def test_shipped_sweep_matches_the_closed_form_first_zero():
    sweep = load_sweep(MSD_SWEEP)
    sweep.spec = sweep.spec.model_copy(update={"backend": "numba"})
    table = blocksim.sweep(sweep, jobs=1, progress=False)
    assert (table["status"] == "ok").all()
    for _, row in table.iterrows():
        wn = math.sqrt(row["k"])
        zeta = row["c"] / (2 * wn)
        wd = wn * math.sqrt(1 - zeta**2)
        t0 = (math.pi - math.atan(wd / (zeta * wn))) / wd
        assert row["t_zero"] == pytest.approx(t0, abs=2e-5)
        # the undershoot: x at the first minimum t = π/ω_d is −e^(−ζω_n·π/ω_d)
        assert row["x_min"] == pytest.approx(-math.exp(-zeta * wn * math.pi / wd), abs=1e-3)


# --- runs: the same as a plain loop, failures, resume, batches, compile counts ------------
def _plain_loop(sw) -> list[tuple[float, float]]:
    out = []
    for i in range(len(sw.runs)):
        res = blocksim.run(sw.diagram, overrides=sw.overrides(i), backend="numba")
        out.append((float(res["int.y"][-1]),
                    metrics.compute(Metric(signal="int.y", kind="integral"), res)))
    return out


def test_serial_sweep_equals_a_plain_loop_of_run_and_compiles_once():
    from blocksim.backends.numba import get_compiler

    sw = load_sweep(w2_sweep())
    blocksim.sweep(sw, jobs=1, progress=False, batch_size=3)  # warm: compiled or loaded
    before = get_compiler().stats.loops
    compiled = get_compiler().stats.loops_compiled
    table = blocksim.sweep(sw, jobs=1, progress=False, batch_size=3)
    assert get_compiler().stats.loops == before  # 12 runs, 4 batches: nothing new
    assert get_compiler().stats.loops_compiled == compiled
    expected = _plain_loop(sw)
    assert list(zip(table["y_end"], table["y_int"], strict=True)) == expected  # bit for bit


def test_a_failing_run_is_recorded_and_the_sweep_goes_on():
    spec = w2_sweep()
    spec["vary"] = [{"list": [{"g3.k": 1.0, "int.x0": 1.0}, {"g3.k": -1e308, "int.x0": 1e308},
                              {"g3.k": "oops", "int.x0": 1.0}, {"g3.k": 0.5, "int.x0": 2.0}]}]
    for batched in (False, True):
        table = blocksim.sweep(spec, jobs=1, progress=False, batched=batched)
        assert list(table["status"]) == ["ok", "failed", "failed", "ok"]
        assert "non-finite" in table["error"][1] and "block 'g3'" in table["error"][1]
        assert "g3" in table["error"][2]
        assert math.isnan(table["y_end"][1]) and table["y_end"][3] > 0


def test_an_interrupted_sweep_resumes_skipping_finished_batches(tmp_path, monkeypatch):
    sw = load_sweep(w2_sweep())
    ran: list[int] = []
    real = executors.run_job

    def counting(job, on_run=None):
        if len(ran) == 2:
            raise KeyboardInterrupt
        ran.append(job.index)
        return real(job, on_run)

    monkeypatch.setattr(executors, "run_job", counting)
    with pytest.raises(KeyboardInterrupt):
        blocksim.sweep(sw, out=tmp_path, jobs=1, progress=False, batch_size=3)
    assert sorted(p.name for p in (tmp_path / "runs").glob("*.parquet")) == [
        "batch-000000.parquet", "batch-000001.parquet"]
    assert not list((tmp_path / "runs").glob(".*"))  # no half-written file
    ran.clear()
    monkeypatch.setattr(executors, "run_job", lambda job, on_run=None: (ran.append(job.index),
                                                                        real(job, on_run))[1])
    table = blocksim.sweep(sw, out=tmp_path, jobs=1, progress=False, batch_size=3)
    assert ran == [2, 3] and list(table["run"]) == list(range(12))
    whole = blocksim.sweep(sw, jobs=1, progress=False, batch_size=3)
    assert table[COLS].equals(whole[COLS])
    assert (tmp_path / "results.parquet").is_file()


def test_an_output_folder_belongs_to_one_sweep(tmp_path):
    blocksim.sweep(w2_sweep(4), out=tmp_path, jobs=1, progress=False)
    with pytest.raises(blocksim.BlocksimError, match="another sweep"):
        blocksim.sweep(w2_sweep(5), out=tmp_path, jobs=1, progress=False)
    assert len(blocksim.sweep(w2_sweep(5), out=tmp_path, jobs=1, progress=False,
                              fresh=True)) == 5


def test_batched_runs_equal_separate_runs_bit_for_bit(monkeypatch):
    from blocksim.sweeps import batch

    spec = w2_sweep(40)
    one = blocksim.sweep(spec, jobs=1, progress=False)
    batched = blocksim.sweep(spec, jobs=1, progress=False, batched=True, batch_size=40)
    assert one[COLS].equals(batched[COLS])
    monkeypatch.setattr(batch, "MEMORY_BUDGET", 10_000)  # ≈ 3.6 kB a variant: 2 a call
    calls: list[int] = []
    real = batch._run_variants
    monkeypatch.setattr(batch, "_run_variants",
                        lambda tpl, v: (calls.append(len(v)), real(tpl, v))[1])
    grouped = blocksim.sweep(spec, jobs=1, progress=False, batched=True, batch_size=40)
    assert calls == [2] * 20 and one[COLS].equals(grouped[COLS])


def _count_separate(monkeypatch) -> list[int]:
    from blocksim.sweeps import batch

    calls: list[int] = []
    real = batch.run_one

    def counting(settings, run, overrides, traces):
        calls.append(run)
        return real(settings, run, overrides, traces)

    monkeypatch.setattr(batch, "run_one", counting)
    return calls


def test_batched_diagram_parameters_are_variants_too(monkeypatch):
    sw = load_sweep(MSD_SWEEP)  # k and c are diagram parameters (gains -k/m, -c/m)
    sw.spec = sw.spec.model_copy(update={"backend": "numba"})
    one = blocksim.sweep(sw, jobs=1, progress=False)
    separate = _count_separate(monkeypatch)
    batched = blocksim.sweep(sw, jobs=1, progress=False, batched=True, batch_size=12)
    assert separate == []  # all 12 in the one compiled call
    cols = ["run", "k", "c", "t_zero", "x_min", "x_final", "v_rms", "status"]
    assert one[cols].equals(batched[cols])


def test_batched_falls_back_to_separate_runs_for_structure_changes(monkeypatch):
    spec = w2_sweep()
    gain = {"g5.type": "math.gain", "g5.k": 1.0}
    spec["vary"] = [{"list": [{"g3.k": 1.0, **gain}, {"g3.k": 2.0, **gain},
                              {"g3.k": 1.0, "g5.type": "math.abs", "g5.k": None},
                              {"g3.k": 1.5, **gain}]}]
    one = blocksim.sweep(spec, jobs=1, progress=False)
    assert (one["status"] == "ok").all()
    separate = _count_separate(monkeypatch)
    batched = blocksim.sweep(spec, jobs=1, progress=False, batched=True, batch_size=4)
    assert separate == [2]  # the type swap runs on its own, the others as variants
    cols = ["run", "y_end", "y_int", "status"]
    assert one[cols].equals(batched[cols])
    assert one["y_end"][2] != one["y_end"][0]  # abs(−y) changes the loop's sign


GAIN = {"g5.type": "math.gain", "g5.k": 1.0}
#: a sweep's runs in one process: the first loads the diagram; variants of both blocks,
#: g3 back to the loaded record, a type swap (loads on its own), a non-finite run (fails
#: on the loaded runner, then on its own, saying why), a variant after that failure
MIXED = [{"g3.k": 1.0, "int.x0": 1.0, **GAIN}, {"g3.k": 2.0, "int.x0": 0.5, **GAIN},
         {"g3.k": 1.0, "int.x0": 1.5, **GAIN},
         {"g3.k": 1.0, "int.x0": 1.0, "g5.type": "math.abs", "g5.k": None},
         {"g3.k": -1e308, "int.x0": 1e308, **GAIN}, {"g3.k": 1.5, "int.x0": 2.0, **GAIN}]


def _separate(sw, i: int) -> Results:
    return blocksim.run(sw.diagram, overrides=sw.overrides(i), t_end=sw.spec.t_end,
                        backend="numba")


def _assert_same_results(res: Results, separate: Results) -> None:
    np.testing.assert_array_equal(res.time, separate.time)
    for c in res.columns:  # the sweep logs only its signals
        assert np.array_equal(res[c], separate[c]), c  # bit for bit


@pytest.mark.parametrize("source", ["w2", "msd"])
def test_runs_on_the_loaded_diagram_equal_separate_runs_bit_for_bit(source):
    from blocksim.sweeps import reuse
    from blocksim.sweeps.api import settings_of

    if source == "w2":
        spec = w2_sweep()
        spec["vary"] = [{"list": MIXED}]
        sw, on_own = load_sweep(spec), {3, 4}
    else:  # k and c are diagram parameters: the model is built again, not checked
        sw, on_own = load_sweep(MSD_SWEEP), set()
        sw.spec = sw.spec.model_copy(update={"backend": "numba"})
    settings = settings_of(sw)
    kept = reuse.Loaded(settings, sw.overrides(0))
    assert kept.tpl is not None
    interpreted = settings_of(sw)
    object.__setattr__(interpreted, "backend", "python")
    assert reuse.Loaded(interpreted, sw.overrides(0)).tpl is None  # every run on its own
    for i in range(len(sw.runs)):
        res = kept.run(settings, sw.overrides(i))
        if i in on_own:
            assert res is None, i
            continue
        assert res is not None, i
        _assert_same_results(res, _separate(sw, i))


def test_a_process_loads_a_sweeps_diagram_once_and_only_structure_changes_again(
        monkeypatch):
    from blocksim.sweeps import reuse, worker

    spec = w2_sweep(keep={"signals": ["int.y"]})
    spec["vary"] = [{"list": MIXED}]
    sw = load_sweep(spec)
    on_own: list[int] = []
    real = reuse.run_one
    monkeypatch.setattr(reuse, "run_one", lambda settings, run, over, traces: (
        on_own.append(run), real(settings, run, over, traces))[1])
    loads = worker.LOADS[0]
    table, ds = blocksim.sweep(sw, jobs=1, progress=False, batch_size=2, traces=True)
    assert on_own == [3, 4]
    # the check of the sweep, the loaded diagram, the type swap, the non-finite run
    assert worker.LOADS[0] - loads == 4
    assert list(table["status"]) == ["ok"] * 4 + ["failed", "ok"]
    assert "non-finite" in table["error"][4] and "block 'g3'" in table["error"][4]
    for i in range(len(sw.runs)):
        if i == 4:
            continue
        res = _separate(sw, i)
        assert table["y_end"][i] == res["int.y"][-1]
        assert table["y_int"][i] == metrics.compute(Metric(signal="int.y", kind="integral"),
                                                    res)
        np.testing.assert_array_equal(ds["int.y"][i].values, res["int.y"])
    assert table["y_end"][3] != table["y_end"][0]  # abs(−y) changes the loop's sign


def test_kept_traces_come_as_a_dataset_with_a_run_dimension(tmp_path):
    sw = load_sweep(MSD_SWEEP)
    sw.spec = sw.spec.model_copy(update={"backend": "numba"})
    table, ds = blocksim.sweep(sw, jobs=1, progress=False, traces=True)
    _, from_files = blocksim.sweep(sw, out=tmp_path, jobs=1, progress=False, traces=True)
    assert ds.equals(from_files) and len(list((tmp_path / "traces").glob("*.npz"))) > 0
    assert ds["position.y"].dims == ("run", "time") and ds.sizes["run"] == 12
    assert ds.sizes["time"] == 101 and float(ds["time"][1]) == pytest.approx(0.05)
    res = blocksim.run(MSD, overrides={"k": 2.0, "c": 0.4}, t_end=5.0, backend="numba")
    row = int(table.index[(table["k"] == 2.0) & (table["c"] == 0.4)][0])
    np.testing.assert_array_equal(ds["position.y"][row].values, res["position.y"][::5])
    assert list(ds["k"].values) == list(table["k"])


def test_cli_sweep_writes_the_table_and_exits_3_on_failed_runs(run_cli, write, tmp_path):
    path = write("s.yaml", f"""
        blocksim: 1
        diagram: {MSD}
        backend: numba
        t_end: 1.0
        vary:
          - list: [{{m: 1.0}}, {{m: 0.0}}]
        metrics:
          x_end: {{signal: position.y, kind: final}}
        """)
    code, _, err = run_cli("sweep", path, "-o", tmp_path / "out", "-j", "1", "--csv")
    assert code == 3 and "2 runs (1 failed)" in err
    import pandas as pd

    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    assert list(table["status"]) == ["ok", "failed"] and "m" in table["error"][1]
    assert (tmp_path / "out" / "results.csv").is_file()


def test_shipped_case4_sweep_is_valid_and_every_run_is_a_leaf_parameter_change():
    from blocksim.sweeps.api import check
    from blocksim.sweeps.batch import _changes

    sw = load_sweep(ROOT / "diagrams" / "sweeps" / "case4_ice.yaml")
    assert len(sw.runs) == 12 and sw.spec.batched
    assert sw.runs[0]["free.road.file"].endswith("diagrams/sweeps/roads/ice_mu01.yaml")
    check(sw)  # names and signals exist in the diagram
    model = blocksim.load(sw.diagram, sw.overrides(0)).model
    for i in range(12):  # so `batched: true` runs them in one compiled call
        assert _changes(sw.overrides(0), sw.overrides(i), model) is not None


def test_plot_section_draws_metrics_over_the_grid(tmp_path, write):
    from blocksim.sweeps.plot import draw
    from blocksim.sweeps.spec import SweepPlot

    sw = load_sweep(MSD_SWEEP)
    sw.spec = sw.spec.model_copy(update={"backend": "numba"})
    table = blocksim.sweep(sw, jobs=1, progress=False)
    plot = SweepPlot.model_validate({"file": "f.png", "x": "k", "group": "c",
                                     "panels": [{"metrics": ["t_zero", "x_min"]}]})
    assert draw(plot, table, tmp_path).stat().st_size > 10_000
    bad = write("s.yaml", f"""
        blocksim: 1
        diagram: {MSD}
        vary:
          - grid: {{k: [1.0]}}
        metrics: {{a: {{signal: position.y, kind: final}}}}
        plot:
          file: f.png
          x: c
          panels:
            - {{metrics: [b]}}
        """)
    with pytest.raises(DiagramError) as exc:
        load_sweep(bad)
    assert "s.yaml:8: plot: x 'c' is not varied" in str(exc.value)
    assert "s.yaml:10: plot: 'b' is not a metric" in str(exc.value)


def test_progress_bar_counts_runs_with_rate_and_time_left(capsys, monkeypatch):
    from tqdm import tqdm

    monkeypatch.setattr(tqdm, "monitor_interval", 0)  # no monitor thread left behind
    blocksim.sweep(w2_sweep(6), jobs=1, progress=True, batch_size=2)
    err = capsys.readouterr().err
    assert "6/6" in err and "run/s" in err and "<00:00" in err


def test_a_relative_file_parameter_is_found_as_a_separate_run_finds_it(tmp_path):
    """A `block.file` override relative to the diagram's folder: the run loads on its
    own (its path is not read from another folder); here the name also exists from /,
    where a variant of the loaded diagram would have found another file."""
    road = (ROOT / "diagrams" / "sweeps" / "roads" / "ice_mu01.yaml").read_text()
    (tmp_path / "roads").mkdir()
    for mu in ("0.1", "0.3"):
        (tmp_path / "roads" / f"r{mu}.yaml").write_text(road.replace("0.1", mu))
    diagram = {"blocksim": 1, "blocks": {
        "x": {"type": "sources.ramp", "params": {"slope": 20.0}},
        "road": {"type": "vehicle.road", "params": {"file": "roads/r0.1.yaml", "l_f": 1.0,
                                                     "L_wb": 2.5}}},
        "connections": ["x.y -> road.x"],
        "solver": {"method": "euler", "step": 1e-3, "t_end": 2.0}}
    path = tmp_path / "road.yaml"
    path.write_text(yaml.safe_dump(diagram))
    from_root = str((tmp_path / "roads" / "r0.3.yaml").relative_to("/"))
    spec = {"blocksim": 1, "diagram": str(path), "backend": "numba",
            "vary": [{"list": [{"road.file": "roads/r0.1.yaml"},
                               {"road.file": "roads/r0.3.yaml"},
                               {"road.file": from_root}]}],
            "metrics": {"mu_end": {"signal": "road.mu_fl", "kind": "final"}}}
    table = blocksim.sweep(spec, jobs=1, progress=False)
    assert list(table["mu_end"][:2]) == [0.1, 0.3]  # ice from 30 m on, 40 m at the end
    assert table["status"][2] == "failed" and "r0.3.yaml" in table["error"][2]
    with pytest.raises(blocksim.BlocksimError):  # not in the diagram's folder
        blocksim.run(path, overrides={"road.file": from_root}, backend="numba")
