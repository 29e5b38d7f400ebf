"""The compiled backend gives the python backend's results, compiles once, names failures.

The generated loops go to the user's cache folder (``$BLOCKSIM_CACHE_DIR``, default
``~/.cache/blocksim/numba``), so a second run of the suite loads them instead of
compiling; entries are keyed by content and never stale.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import plan
from blocksim.backends.numba import get_compiler
from blocksim.backends.numba.program import program
from blocksim.errors import SimulationError
from blocksim.results import read
from blocksim.streaming import run_to_file

DIAGRAMS = Path(__file__).parents[3] / "diagrams"


def _loops() -> int:
    """Diagram loops compiled or loaded from the disk cache so far in this process."""
    return get_compiler().stats.loops


def assert_same(a, b) -> None:
    assert a.columns == b.columns
    np.testing.assert_array_equal(a.time, b.time)
    scale = np.maximum(np.abs(a.data), np.abs(b.data))
    diff = np.abs(a.data - b.data)
    ok = (diff <= 1e-12 * scale) | (a.data == b.data)
    assert ok.all(), f"max rel diff {np.max(diff / np.where(scale > 0, scale, 1)):.3g}"


def test_shipped_diagram_same_on_both_backends(shipped_diagram):
    checked = blocksim.load(shipped_diagram)
    t_end = min(checked.model.solver.t_end, 400 * checked.base_step)
    ref = blocksim.run(checked, t_end=t_end, backend="python")
    res = blocksim.run(checked, t_end=t_end, backend="numba")
    assert res.metadata["backend"] == "numba"
    assert_same(ref, res)


# --- a small diagram used by the tests below ----------------------------------------------
def rl_loop(kp: float = 1.95, t_end: float = 0.01) -> dict:
    """Step → PI (62.5 µs) → L·di/dt = u − R·i as a first-order lag, rk4 at 62.5 µs."""
    return {
        "blocksim": 1,
        "parameters": {"kp": kp, "L": 1.3e-3, "R": 0.0267},
        "blocks": {
            "ref": {"type": "sources.step", "params": {"t_step": 1e-3, "final": 100.0}},
            "err": {"type": "math.sum", "params": {"signs": "+-"}},
            "pi": {"type": "discrete.pi", "params": {"Ts": 62.5e-6, "kp": "kp", "ki": 2925.0}},
            "plant": {"type": "linear.first_order", "params": {"tau": "L/R", "K": "1/R"}},
        },
        "connections": ["ref.y -> err.u1", "plant.y -> err.u2", "err.y -> pi.e",
                        "pi.y -> plant.u"],
        "solver": {"method": "rk4", "step": 62.5e-6, "t_end": t_end},
    }


@pytest.mark.parametrize("method", ["euler", "heun", "rk4"])
def test_every_fixed_step_method_matches(method):
    d = rl_loop()
    d["solver"]["method"] = method
    assert_same(blocksim.run(d, backend="python"), blocksim.run(d, backend="numba"))


def test_a_parameter_change_does_not_recompile():
    base = blocksim.run(rl_loop(), backend="numba")
    count = _loops()
    changed = blocksim.run(rl_loop(), backend="numba", overrides={"kp": 0.5})
    longer = blocksim.run(rl_loop(), backend="numba", t_end=0.02)
    assert _loops() == count  # same structure: the compiled loop is reused
    # ... and the new values were used: the response differs, and equals the python run
    assert not np.allclose(changed["plant.y"], base["plant.y"])
    assert_same(changed, blocksim.run(rl_loop(), backend="python", overrides={"kp": 0.5}))
    assert len(longer.time) == 2 * len(base.time) - 1


def test_the_default_backend_is_auto_unless_the_environment_says_otherwise(monkeypatch):
    monkeypatch.delenv("BLOCKSIM_BACKEND", raising=False)
    assert blocksim.run(rl_loop()).metadata["backend"] == "numba"
    monkeypatch.setenv("BLOCKSIM_BACKEND", "python")
    assert blocksim.run(rl_loop()).metadata["backend"] == "python"
    monkeypatch.setenv("BLOCKSIM_BACKEND", "fast")
    with pytest.raises(blocksim.BlocksimError, match="BLOCKSIM_BACKEND='fast'"):
        blocksim.run(rl_loop())


def test_logging_other_signals_does_not_recompile():
    base = blocksim.run(rl_loop(), backend="numba")
    count = _loops()
    d = rl_loop()
    d["log"] = {"signals": ["err.y", "plant.y"], "interval": 2 * 62.5e-6}
    other = blocksim.run(d, backend="numba")
    assert _loops() == count
    assert other.columns == ["err.y", "plant.y"]
    np.testing.assert_array_equal(other["plant.y"], base["plant.y"][::2])
    assert_same(other, blocksim.run(d, backend="python"))


def test_repeated_runs_reuse_plan_and_loop_and_start_from_the_initial_state():
    checked = blocksim.load(rl_loop())
    first = blocksim.run(checked, backend="numba")
    p = plan.plan_for(checked)
    assert len(p.runners) == 1  # handed back for the next run
    reused = p.runners[0]
    again = blocksim.run(checked, backend="numba")
    assert plan.plan_for(checked) is p and p.runners == [reused]
    assert again.metadata["compile_s"] == 0.0
    np.testing.assert_array_equal(first.data, again.data)  # state was reset
    shorter = blocksim.run(checked, backend="numba", t_end=0.005)  # another plan
    assert plan.plan_for(checked, 0.005) is not p
    np.testing.assert_array_equal(shorter.data, first.data[: len(shorter.time)])


def test_a_structure_change_compiles_a_new_loop():
    count = _loops()
    d = rl_loop()
    d["blocks"]["extra"] = {"type": "math.gain", "params": {"k": 2.0}}
    d["connections"].append("plant.y -> extra.u")
    blocksim.run(d, backend="numba")
    assert _loops() == count + 1


_SCRIPT = """
import sys, time
t0 = time.perf_counter()
import blocksim
from blocksim import api, plan
from blocksim.backends.numba import get_compiler, prepare
d = {diagram!r}
p = plan.make_plan(api.load(d))
prepare(p, "rk4")
s = get_compiler().stats
print(s.loops_compiled, s.loops_loaded, s.units_compiled)
"""


def test_second_run_in_a_new_process_loads_from_the_disk_cache(tmp_path):
    env = {**os.environ, "BLOCKSIM_CACHE_DIR": str(tmp_path)}
    script = _SCRIPT.format(diagram=rl_loop())
    first = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                           text=True, check=True).stdout.split()
    second = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                            text=True, check=True).stdout.split()
    assert first[:2] == ["1", "0"] and int(first[2]) > 0  # compiled
    assert second == ["0", "1", "0"]  # loaded from the cache, nothing compiled


def _blows_up_at_2ms(solver: dict) -> dict:
    return {
        "blocksim": 1,
        "blocks": {
            "ramp": {"type": "sources.step", "params": {"t_step": 2e-3, "initial": 1.0,
                                                          "final": 0.0}},
            "one": {"type": "sources.constant", "params": {"value": 1.0}},
            "div": {"type": "math.product", "params": {"ops": "*/"}},
            "lag": {"type": "linear.first_order", "params": {"tau": 0.1}},
        },
        "connections": ["one.y -> div.u1", "ramp.y -> div.u2", "div.y -> lag.u"],
        "solver": solver,
        "log": {"interval": 1e-4},
    }


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # inf − inf in scipy's stages: intended
@pytest.mark.parametrize("solver,says", [
    ({"method": "rk4", "step": 1e-4, "t_end": 0.01}, "div.y"),  # names block and output
    ({"method": "RK45", "t_end": 0.01}, "RK45 failed"),  # scipy gives up first
])
def test_non_finite_value_is_reported_like_the_python_backend(solver, says):
    d = _blows_up_at_2ms(solver)
    errors = {}
    for backend in ("python", "numba"):
        with pytest.raises(SimulationError) as info:
            blocksim.run(d, backend=backend)
        errors[backend] = info.value
    assert str(errors["numba"]) == str(errors["python"])
    assert says in str(errors["numba"])
    assert errors["numba"].results.status == "failed"
    assert len(errors["numba"].results.time) > 10  # the rows before the failure are kept
    assert_same(errors["python"].results, errors["numba"].results)


def _not_compilable_output(t, x, z, u, p, y):
    y[0] = float(str(u[0]))  # str() of a float: not supported by numba


class NotCompilable(blocksim.Block):
    """Test block whose kernel numba cannot compile."""

    inputs = (blocksim.Port("u", 1),)
    outputs = (blocksim.Port("y", 1),)
    output = staticmethod(_not_compilable_output)


@pytest.fixture
def not_compilable_block():
    """Registered only during the test (the block reference must not list it)."""
    from blocksim import registry

    blocksim.register("tests.not_compilable")(NotCompilable)
    yield
    registry._REGISTRY.pop("tests.not_compilable", None)
    registry._SOURCES.pop("tests.not_compilable", None)


@pytest.mark.usefixtures("not_compilable_block")
def test_auto_falls_back_to_python_naming_the_block():
    d = rl_loop()
    d["blocks"]["odd"] = {"type": "tests.not_compilable"}
    d["connections"].append("plant.y -> odd.u")
    with pytest.warns(UserWarning, match="'odd'"):
        res = blocksim.run(d, backend="auto")
    assert res.metadata["backend"] == "python"
    assert "odd" in res.metadata["backend_note"]
    with pytest.raises(blocksim.BlocksimError, match="block 'odd' .*output kernel"):
        blocksim.run(d, backend="numba")


@pytest.mark.usefixtures("not_compilable_block")
def test_a_failed_compile_is_remembered_and_not_retried(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    d = rl_loop()
    d["blocks"]["odd"] = {"type": "tests.not_compilable"}
    d["connections"].append("plant.y -> odd.u")
    with pytest.raises(blocksim.BlocksimError, match="block 'odd' .*output kernel"):
        blocksim.run(d, backend="numba")
    assert list((tmp_path / "failed").iterdir())  # the reason is on disk
    get_compiler()._units.clear()  # as in a new process
    from blocksim.backends.numba import units

    tried = []
    real = units.compile_unit
    monkeypatch.setattr(units, "compile_unit",
                        lambda spec, *a: tried.append(spec.label) or real(spec, *a))
    with pytest.warns(UserWarning, match="'odd'.*remembered from an earlier run"):
        res = blocksim.run(d, backend="auto")
    assert res.metadata["backend"] == "python"
    assert not any("_not_compilable_output" in label for label in tried)  # not retried


def test_an_interrupted_streamed_run_keeps_its_rows_and_says_so(tmp_path):
    out = tmp_path / "run.csv"

    def ctrl_c_at_5ms(t: float, t_end: float) -> None:
        if t >= 5e-3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_to_file(rl_loop(), out, memory_budget=1024, progress=ctrl_c_at_5ms)
    back = read(out)
    assert back.status == "interrupted" and back.metadata["rows"] == len(back.time)
    assert 0 < len(back.time) < 161 and back.time[-1] >= 5e-3 - 62.5e-6
    ref = blocksim.run(rl_loop(), backend="numba")
    np.testing.assert_array_equal(back.data, ref.data[: len(back.time)])


@pytest.mark.usefixtures("not_compilable_block")
def test_streaming_a_diagram_the_compiled_backend_cannot_take_says_so(tmp_path):
    d = rl_loop()
    d["blocks"]["odd"] = {"type": "tests.not_compilable"}
    d["connections"].append("plant.y -> odd.u")
    with pytest.raises(blocksim.BlocksimError, match="streaming runs on the numba .*'odd'"):
        run_to_file(d, tmp_path / "out.csv")
    assert not list(tmp_path.iterdir())


def test_progress_is_reported_from_the_compiled_loop():
    seen = []
    blocksim.run(rl_loop(t_end=0.05), backend="numba", progress=lambda t, t_end: seen.append(t))
    assert len(seen) >= 10 and seen == sorted(seen) and seen[-1] == pytest.approx(0.05)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_streaming_writes_the_same_rows_in_chunks(tmp_path, suffix):
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    out = tmp_path / f"run{suffix}"
    ref = blocksim.run(rl_loop(), backend="numba")
    info = run_to_file(rl_loop(), out, memory_budget=1024)
    assert info["chunks"] > 3 and info["rows"] == len(ref.time)
    back = read(out)
    np.testing.assert_array_equal(back.time, ref.time)
    np.testing.assert_array_equal(back.data, ref.data)
    assert back.columns == ref.columns and back.metadata["streamed"] is True
    assert back.status == "ok" and out.with_suffix(".meta.json").exists()


def test_variable_step_runs_compiled_and_matches():
    d = rl_loop()
    d["solver"] = {"method": "RK45", "t_end": 0.005, "rtol": 1e-8, "atol": 1e-10}
    ref = blocksim.run(d, backend="python")
    res = blocksim.run(d, backend="numba")
    assert res.metadata["backend"] == "numba"
    assert_same(ref, res)


@pytest.mark.parametrize("method", ["rk4", "RK45"])
def test_bank_of_identical_blocks_runs_as_group_loops(method):
    """Consecutive same-kernel blocks (outputs and derivatives) become loops: same values."""
    blocks = {"src": {"type": "sources.step", "params": {"t_step": 1e-3, "final": 1.0}}}
    conns = []
    for i in range(4):  # four first-order lags in parallel, one per time constant
        blocks[f"lag{i}"] = {"type": "linear.first_order", "params": {"tau": 0.01 * (i + 1)}}
        conns.append(f"src.y -> lag{i}.u")
    for i in range(3):  # and a chain of integrators fed by the lags
        blocks[f"int{i}"] = {"type": "linear.integrator", "params": {"x0": float(i)}}
        conns.append(f"lag{i}.y -> int{i}.u")
    d = {"blocksim": 1, "blocks": blocks, "connections": conns,
         "solver": {"method": method, "step": 1e-4, "t_end": 0.02}}
    if method == "RK45":
        d["solver"] = {"method": "RK45", "t_end": 0.02, "rtol": 1e-8, "atol": 1e-10}
    prog = program(blocksim_plan(d))
    assert any(c.run for c in prog.derivs) and any(c.run for c in prog.major)  # grouped
    assert_same(blocksim.run(d, backend="python"), blocksim.run(d, backend="numba"))


def blocksim_plan(d):
    return plan.make_plan(blocksim.load(d))
