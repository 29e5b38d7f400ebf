"""The compiled backend's pieces: records in memory, units, tables, failures, notices.

Every result is compared with the python backend bit for bit.
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import numpy as np
import pytest

import blocksim
from blocksim import registry
from blocksim.backends.numba import codegen
from blocksim.backends.numba.records import INLINE_BYTES
from blocksim.errors import SimulationError


def same(a, b) -> None:
    assert a.columns == b.columns
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_array_equal(a.data, b.data)


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """An empty cache folder (compiled units and loops of this process stay in memory)."""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    return tmp_path


@pytest.fixture
def test_blocks():
    """Blocks registered only during a test (the block reference must not list them)."""
    added = []

    def add(name, cls):
        blocksim.register(name)(cls)
        added.append(name)

    yield add
    for name in added:
        registry._REGISTRY.pop(name, None)
        registry._SOURCES.pop(name, None)


# --- a record with every kind of field --------------------------------------------------
class Inner(NamedTuple):
    gain: float
    table: np.ndarray  # large: stays in its own memory


class Everything(NamedTuple):
    on: bool
    n: int
    scale: float
    small: np.ndarray  # inline, after the record
    grid: np.ndarray  # 2-D, inline
    inner: Inner


def _everything_output(t, x, z, u, p, y):
    y[0] = p.scale * u[0] if p.on else -1.0
    y[1] = p.n + p.small[p.small.shape[0] - 1]
    y[2] = p.grid[1, 2] + p.grid.shape[0] * 10.0 + p.grid.shape[1]
    y[3] = p.inner.gain * p.inner.table[p.inner.table.shape[0] - 1]


class EverythingBlock(blocksim.Block):
    """Test block reading every kind of record field."""

    inputs = (blocksim.Port("u", 1),)
    outputs = (blocksim.Port("y", 4),)
    output = staticmethod(_everything_output)

    def record(self):
        big = np.arange(INLINE_BYTES // 8 + 10, dtype=float)
        return Everything(True, 3, 2.5, np.array([1.0, 4.0]),
                          np.arange(12.0).reshape(3, 4), Inner(0.5, big))


#: a ramp into the block above
EVERYTHING_DIAGRAM = {"blocksim": 1,
                      "blocks": {"src": {"type": "sources.ramp", "params": {"slope": 1.0}},
                                 "e": {"type": "tests.everything"}},
                      "connections": ["src.y -> e.u"],
                      "solver": {"method": "euler", "step": 0.1, "t_end": 1.0}}


def test_records_with_every_kind_of_field_reach_the_kernel(test_blocks):
    test_blocks("tests.everything", EverythingBlock)
    d = EVERYTHING_DIAGRAM
    ref = blocksim.run(d, backend="python")
    res = blocksim.run(d, backend="numba")
    same(ref, res)
    big = INLINE_BYTES // 8 + 10 - 1
    np.testing.assert_array_equal(res["e.y"][-1], [2.5, 7.0, 6.0 + 34.0, 0.5 * big])


@pytest.mark.parametrize("ir_inline_max", [0, 10_000])
def test_a_units_kernel_is_inlined_into_it(test_blocks, tmp_path, monkeypatch, ir_inline_max):
    """By LLVM (the kernel compiled on its own for the unit's argument types) or by numba
    (its IR copied): no call to the kernel is left in the unit's code (a record with
    nested and inline arrays)."""
    import re

    from blocksim import plan
    from blocksim.backends.numba import units
    from blocksim.backends.numba.cache import DiskCache
    from blocksim.backends.numba.compiler import Compiler
    from blocksim.backends.numba.program import program

    test_blocks("tests.everything", EverythingBlock)
    d = EVERYTHING_DIAGRAM
    monkeypatch.setattr(units, "IR_INLINE_MAX", ir_inline_max)
    prog = program(plan.make_plan(blocksim.load(d)))
    index = next(i for i, u in enumerate(prog.units) if "_everything_output" in u.label)
    compiler = Compiler(DiskCache(tmp_path))
    lib, name = compiler.compile_unit(prog.units[index], "k" * 24)
    body = re.search(r'define[^\n]*"?' + re.escape(name) + r'"?\(.*?\n}\n', lib.get_llvm_str(),
                     re.S).group(0)
    assert "_everything_output" not in "".join(re.findall(r"call [^\n]*", body))


# --- semantics ---------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["rk4", "RK45"])
def test_a_discrete_block_with_an_offset_outputs_its_initial_state_at_t0(method):
    """Before its first hit (offset > 0) a discrete block's output is computed at t = 0
    from its initial state, on both backends (the compiled loop once skipped it)."""
    d = {"blocksim": 1,
         "blocks": {"src": {"type": "sources.ramp", "params": {"slope": 1.0}},
                    "hold": {"type": "discrete.unit_delay",
                             "params": {"Ts": 1e-3, "offset": 5e-4, "y0": 3.0}},
                    "lag": {"type": "linear.first_order", "params": {"tau": 0.01}}},
         "connections": ["src.y -> hold.u", "hold.y -> lag.u"],
         "solver": {"method": method, "step": 1e-4, "t_end": 0.003},
         "log": {"interval": 1e-4, "signals": ["hold.y", "lag.y"]}}
    if method == "RK45":
        d["solver"] = {"method": "RK45", "t_end": 0.003, "rtol": 1e-9, "atol": 1e-12}
    ref = blocksim.run(d, backend="python")
    res = blocksim.run(d, backend="numba")
    assert res["hold.y"][0] == 3.0
    same(ref, res)


def test_large_diagrams_run_their_calls_from_tables(monkeypatch):
    """Above TABLE_CALLS call sites the loop is a few table loops (bounded compile time);
    the results are the same."""
    monkeypatch.setattr(codegen, "TABLE_CALLS", 3)
    blocks = {"src": {"type": "sources.sine", "params": {"amplitude": 1.0, "frequency": 5.0}},
              "pi": {"type": "discrete.pi", "params": {"Ts": 1e-3, "kp": 0.5, "ki": 2.0}},
              "delay": {"type": "discrete.unit_delay", "params": {"Ts": 2e-3}}}
    conns = ["src.y -> pi.e", "pi.y -> delay.u"]
    for i in range(6):
        blocks[f"lag{i}"] = {"type": "linear.first_order", "params": {"tau": 0.01 * (i + 1)}}
        blocks[f"sum{i}"] = {"type": "math.sum", "params": {"signs": "+-"}}
        conns += [f"{'delay' if i == 0 else f'sum{i - 1}'}.y -> lag{i}.u",
                  f"lag{i}.y -> sum{i}.u1", f"src.y -> sum{i}.u2"]
    d = {"blocksim": 1, "blocks": blocks, "connections": conns,
         "solver": {"method": "rk4", "step": 1e-4, "t_end": 0.02}}
    from blocksim import plan
    from blocksim.backends.numba.program import program

    assert codegen.table_mode(program(plan.make_plan(blocksim.load(d))))
    same(blocksim.run(d, backend="python"), blocksim.run(d, backend="numba"))


def test_a_long_run_links_every_unit_and_gives_the_same_results(monkeypatch):
    """Runs of at least LINK_ALL_STEPS base steps link every unit into the loop (LLVM
    inlines them all); the results stay bit for bit those of the called units."""
    from blocksim.backends.numba import compiler, units

    d = {"blocksim": 1,
         "blocks": {"v": {"type": "sources.ramp", "params": {"slope": 2.0}},
                    "rho": {"type": "sources.constant", "params": {"value": 1.2}},
                    "still": {"type": "sources.constant", "params": {"value": 0.0}},
                    "load": {"type": "vehicle.road_load",
                             "params": {"m": 1500.0, "C_d": 0.3, "A_f": 2.2}},
                    "lag": {"type": "linear.first_order", "params": {"tau": 0.05}}},
         "connections": ["v.y -> load.v", "rho.y -> load.rho",
                         "still.y -> load.v_wind, load.alpha", "load.F_res -> lag.u"],
         "solver": {"method": "rk4", "step": 1e-3, "t_end": 0.5},
         "log": {"interval": 1e-2, "signals": ["load.F_aero", "lag.y"]}}
    from blocksim import plan
    from blocksim.backends.numba.program import program

    monkeypatch.setattr(units, "LINK_MAX", 0)  # no unit small enough to be linked alone
    prog = program(plan.make_plan(blocksim.load(d)))
    assert not any(u.linked for u in prog.units)
    chosen = []

    def spy(*args):
        chosen.append(units.link_all(*args))
        return chosen[-1]

    monkeypatch.setattr(compiler, "link_all", spy)
    called = blocksim.run(d, backend="numba")
    monkeypatch.setattr(units, "LINK_ALL_STEPS", 100)
    linked = blocksim.run(d, backend="numba")
    assert chosen == [False, True]
    same(called, linked)
    same(blocksim.run(d, backend="python"), linked)


def _driver_on_a_cycle(cycle: str) -> dict:
    return {"blocksim": 1,
            "blocks": {"v": {"type": "sources.ramp", "params": {"slope": 0.5}},
                       "drv": {"type": "vehicle.driver_cycle",
                               "params": {"file": cycle, "m": 1500.0, "C_r": 0.01,
                                          "C_d": 0.3, "A_f": 2.2, "F_drive_max": 4000.0,
                                          "P_drive_max": 8.0e4, "F_brake_max": 9000.0,
                                          "Ts": 1e-2}}},
            "connections": ["v.y -> drv.v"],
            "solver": {"method": "rk4", "step": 1e-3, "t_end": 0.5},
            "log": {"interval": 0.05}}


def test_a_unit_compiled_after_a_loop_that_linked_its_helper_runs(tmp_path, monkeypatch):
    """A loop that links every unit links their helpers too (``cycle_command`` of the
    drivers); a unit compiled afterwards that calls the same helper must not be bound to
    the loop's private copy (it was: a segmentation fault). Cycles of new lengths make
    new units."""
    from blocksim.backends.numba import units

    files = []
    for n in (29, 31):
        t = np.arange(n, dtype=float)
        path = tmp_path / f"cycle_{n}.csv"
        np.savetxt(path, np.c_[t, 5.0 + np.sin(t / 4.0)], delimiter=",",
                   header="time (s),speed (m/s)", comments="")
        files.append(str(path))
    monkeypatch.setattr(units, "LINK_ALL_STEPS", 100)  # the first run links every unit
    first = blocksim.run(_driver_on_a_cycle(files[0]), backend="numba")
    monkeypatch.setattr(units, "LINK_ALL_STEPS", 10**12)
    second = blocksim.run(_driver_on_a_cycle(files[1]), backend="numba")
    same(blocksim.run(_driver_on_a_cycle(files[1]), backend="python"), second)
    same(blocksim.run(_driver_on_a_cycle(files[0]), backend="python"), first)


# --- failures ---------------------------------------------------------------------------
def _raising_output(t, x, z, u, p, y):
    if u[0] > 0.5:
        raise ValueError("input above 0.5")
    y[0] = u[0]


class Raising(blocksim.Block):
    """Test block whose kernel raises for inputs above 0.5."""

    inputs = (blocksim.Port("u", 1),)
    outputs = (blocksim.Port("y", 1),)
    output = staticmethod(_raising_output)


def test_a_kernel_that_raises_in_the_compiled_loop_names_its_block(test_blocks):
    test_blocks("tests.raising", Raising)
    d = {"blocksim": 1,
         "blocks": {"src": {"type": "sources.ramp", "params": {"slope": 1.0}},
                    "r": {"type": "tests.raising"}},
         "connections": ["src.y -> r.u"],
         "solver": {"method": "euler", "step": 0.1, "t_end": 1.0}}
    with pytest.raises(SimulationError, match="block 'r' .*input above 0.5"):
        blocksim.run(d, backend="python")
    with pytest.raises(SimulationError, match="block 'r' \\(tests.raising\\): its output "
                       "kernel raised .* t = 0.6") as info:
        blocksim.run(d, backend="numba")
    assert len(info.value.results.time) == 6  # the rows before the failing tick are kept


# --- what the user is told ---------------------------------------------------------------
def test_the_first_compile_is_announced_with_its_time(fresh_cache, caplog, run_cli, write):
    path = write("chain.yaml", """\
        blocksim: 1
        blocks:
          src: {type: sources.step, params: {t_step: 0.01, final: 2.0}}
          g1: {type: math.gain, params: {k: 3.0}}
          g2: {type: math.gain, params: {k: 0.25}}
          lag: {type: linear.first_order, params: {tau: 0.013}}
        connections: [src.y -> g1.u, g1.y -> g2.u, g2.y -> lag.u]
        solver: {method: heun, step: 1.0e-3, t_end: 0.05}
        """)
    with caplog.at_level(logging.INFO, logger="blocksim"):
        blocksim.run(path, backend="numba")
    messages = [r.getMessage() for r in caplog.records]
    assert "compiling chain.yaml (first run; cached afterwards)…" in messages
    assert any(m.startswith("compiled chain.yaml in ") for m in messages)
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="blocksim"):
        blocksim.run(path, backend="numba")  # loaded: nothing to announce
    assert not caplog.records
    code, out, _ = run_cli("run", path, "-o", path.with_suffix(".csv"), "--backend", "numba",
                           "--set", "g1.k=2.0")
    assert code == 0 and "compiled in" not in out  # same structure: nothing compiled


class Labelled(NamedTuple):
    label: str  # text has no fixed layout in memory
    k: float


def _labelled_output(t, x, z, u, p, y):
    y[0] = p.k * u[0]


class LabelledBlock(blocksim.Block):
    """Test block whose record holds a string."""

    inputs = (blocksim.Port("u", 1),)
    outputs = (blocksim.Port("y", 1),)
    output = staticmethod(_labelled_output)

    def record(self):
        return Labelled("gain", 2.0)


def test_a_record_that_cannot_be_laid_out_falls_back_naming_the_block(test_blocks):
    test_blocks("tests.labelled", LabelledBlock)
    d = {"blocksim": 1,
         "blocks": {"src": {"type": "sources.ramp", "params": {"slope": 1.0}},
                    "lab": {"type": "tests.labelled"}},
         "connections": ["src.y -> lab.u"],
         "solver": {"method": "euler", "step": 0.1, "t_end": 0.5}}
    with pytest.warns(UserWarning, match="block 'lab' .*parameter record cannot be laid out"):
        res = blocksim.run(d, backend="auto")
    assert res.metadata["backend"] == "python"
    np.testing.assert_array_equal(res["lab.y"], 2.0 * res["src.y"])
