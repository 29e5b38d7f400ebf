"""A run that fails part-way stops with block, output and time, and keeps what it computed."""

from __future__ import annotations

import numpy as np
import pytest

import blocksim
from blocksim import SimulationError
from blocksim.results import read

# 1/(1 − t) becomes infinite at t = 1 s
BLOWS_UP = """\
blocksim: 1
blocks:
  one: {type: sources.constant, params: {value: 1.0}}
  ramp: {type: sources.ramp, params: {slope: -1.0, initial: 1.0}}
  ratio: {type: math.product, params: {ops: "*/"}}
  lag: {type: linear.first_order, params: {tau: 0.1}}
connections:
  - one.y -> ratio.u1
  - ramp.y -> ratio.u2
  - ratio.y -> lag.u
solver: {method: rk4, step: 0.01, t_end: 2.0}
log: {signals: [ratio.y, lag.y]}
"""


def test_non_finite_output_names_block_output_and_time(write):
    path = write("d.yaml", BLOWS_UP)
    with np.errstate(all="ignore"), pytest.raises(SimulationError) as err:
        blocksim.run(path)
    msg = str(err.value)
    assert "output 'ratio.y' of block 'ratio' (math.product)" in msg
    assert "t = 1 s" in msg
    res = err.value.results
    assert res.status == "failed"
    assert res.time[-1] == pytest.approx(0.99)  # every step before the failing one
    np.testing.assert_allclose(res["ratio.y"], 1 / (1 - res.time), rtol=1e-9)


def test_cli_writes_partial_results_and_exits_3(write, run_cli):
    path = write("d.yaml", BLOWS_UP)
    out = path.with_suffix(".npz")
    with np.errstate(all="ignore"):
        code, stdout, err = run_cli("run", path, "-o", out, "--plot", path.with_suffix(".png"))
    assert code == 3
    assert "run stopped" in err and "ratio" in err
    assert "partial" in stdout
    res = read(out)
    assert res.status == "failed" and len(res.time) == 100
    assert path.with_suffix(".png").exists()


def test_exception_in_a_kernel_names_the_block(write):
    from blocksim.plan import make_plan

    checked = blocksim.load(write("d.yaml", BLOWS_UP))
    p = make_plan(checked)
    lag = next(b for b in p.blocks if b.name == "lag")

    def broken(t, x, z, u, p, y):
        raise ZeroDivisionError("boom")

    from blocksim.backends.python import Interpreter

    it = Interpreter(p)
    for call in it._major:
        if call.bp is lag:
            call.out = broken
    with pytest.raises(SimulationError, match="block 'lag' .* raised ZeroDivisionError: boom"):
        it.outputs(0, 0.0, major=True)


def test_ctrl_c_keeps_what_was_computed(write):
    path = write("d.yaml", BLOWS_UP.replace("value: 1.0}", "value: 0.0}"))

    def interrupt(t, t_end):
        if t >= 0.5:
            raise KeyboardInterrupt

    with pytest.raises(SimulationError, match="interrupted by the user") as err:
        blocksim.run(path, progress=interrupt)
    res = err.value.results
    assert res.status == "interrupted"
    assert 0.5 <= res.time[-1] < 2.0


def test_nan_mid_run_is_reported(write):
    # sqrt(1 − t) is NaN from t > 1 s
    text = """\
    blocksim: 1
    blocks:
      ramp: {type: sources.ramp, params: {slope: -1.0, initial: 1.0}}
      root: {type: math.function, params: {function: sqrt}}
    connections:
      - ramp.y -> root.u
    solver: {method: euler, step: 0.25, t_end: 3.0}
    """
    with np.errstate(all="ignore"), pytest.raises(SimulationError) as err:
        blocksim.run(write("d.yaml", text))
    assert "non-finite value (nan) in output 'root.y' of block 'root'" in str(err.value)
    assert "t = 1.25 s" in str(err.value)
    res = err.value.results
    np.testing.assert_allclose(res.time, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(res["root.y"], np.sqrt(1 - res.time))
