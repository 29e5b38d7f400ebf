"""core.logic: kernels (plain and numba-compiled), truth tables, memory blocks, errors, and a
relay with hysteresis driven by a sine through the engine."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from pydantic import ValidationError

import blocksim
from blocksim import SampleTime
from blocksim.blocks.core import logic as lg

# fixtures from conftest.py: build, outputs, update, step_through
# (kernels run plain and numba-compiled, compared)


PY_OPS = {"==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
          "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}
VALUES = [-1.0, 0.0, 0.5, 2.0, math.nan, math.inf]


# --- compare, relational ---------------------------------------------------------------
@pytest.mark.parametrize("op", lg.OPS)
def test_compare_to_constant(op, build, outputs):
    b = build(lg.Compare, {"u": len(VALUES)}, op=op, constant=0.5)
    expected = [float(PY_OPS[op](v, 0.5)) for v in VALUES]
    np.testing.assert_array_equal(outputs(b, VALUES), expected)
    assert b.output_ports()[0].unit == "1"


@pytest.mark.parametrize("op", lg.OPS)
def test_relational(op, build, outputs):
    pairs = list(itertools.product(VALUES, repeat=2))
    a, c = [p[0] for p in pairs], [p[1] for p in pairs]
    b = build(lg.Relational, {"u1": len(a), "u2": len(a)}, op=op)
    np.testing.assert_array_equal(outputs(b, a + c), [float(PY_OPS[op](x, y)) for x, y in pairs])


def test_compare_errors():
    with pytest.raises(ValidationError, match="'=='"):
        lg.Compare.Params(op="=<")
    with pytest.raises(ValidationError, match="op"):
        lg.Relational.Params()


# --- logical ---------------------------------------------------------------------------
TRUTH = {"and": all, "or": any, "xor": lambda v: sum(v) % 2 == 1,
         "nand": lambda v: not all(v), "nor": lambda v: not any(v)}


@pytest.mark.parametrize("op", sorted(TRUTH))
@pytest.mark.parametrize("n", [2, 3])
def test_logical_truth_tables(op, n, build, outputs):
    rows = list(itertools.product([False, True], repeat=n))
    w = len(rows)
    b = build(lg.Logical, {f"u{k + 1}": w for k in range(n)}, op=op, n=n)
    levels = {False: 0.0, True: -2.5}  # any non-zero value is true
    u = [levels[row[k]] for k in range(n) for row in rows]
    np.testing.assert_array_equal(outputs(b, u), [float(TRUTH[op](row)) for row in rows])


def test_logical_not_and_reduction_over_elements(build, outputs):
    b = build(lg.Logical, {"u1": 4}, op="not")
    assert b.widths["y"] == 4 and [p.name for p in b.input_ports()] == ["u1"]
    np.testing.assert_array_equal(outputs(b, [0.0, 1.0, -3.0, 0.0]), [1.0, 0.0, 0.0, 1.0])
    b = build(lg.Logical, {"u1": 3}, op="xor", n=1)
    assert b.widths["y"] == 1
    np.testing.assert_array_equal(outputs(b, [1.0, 1.0, 1.0]), [1.0])
    b = build(lg.Logical, {"u1": 3}, op="and", n=1)
    np.testing.assert_array_equal(outputs(b, [1.0, 0.0, 1.0]), [0.0])


def test_logical_errors():
    with pytest.raises(ValidationError, match="op 'not' takes one input"):
        lg.Logical.Params(op="not", n=2)
    with pytest.raises(ValidationError, match="'and', 'or'"):
        lg.Logical.Params(op="implies")
    with pytest.raises(ValidationError, match="greater than or equal to 1"):
        lg.Logical.Params(op="or", n=0)


# --- relay -----------------------------------------------------------------------------
def test_relay_hysteresis_and_one_step_output_delay(build, step_through):
    b = build(lg.Relay, {"u": 1}, on_point=1.0, off_point=-1.0, on_value=5.0, off_value=-5.0)
    assert b.sample_time() == SampleTime.inherited()
    assert b.direct_feedthrough() == {"y": ()}
    u = [0.0, 0.99, 1.0, 0.0, -0.99, -1.0, 0.0, 3.0, 0.5]
    y = step_through(b, [[v] for v in u])[:, 0]
    # state after step k: on from u >= 1 (k = 2) until u <= -1 (k = 5), on again at k = 7;
    # y at step k shows the state after step k - 1
    np.testing.assert_array_equal(y, [-5, -5, -5, 5, 5, 5, -5, -5, 5])


def test_relay_initial_on_and_vector(build, step_through):
    b = build(lg.Relay, {"u": 2}, on_point=0.5, off_point=0.0, initial="on")
    assert b.n_dstates() == 2
    y = step_through(b, [[0.2, -1.0], [0.2, 0.2], [0.7, 0.2]])
    np.testing.assert_array_equal(y, [[1, 1], [1, 0], [1, 0]])


def test_relay_errors():
    with pytest.raises(ValidationError, match=r"on_point \(0\) must be greater than off_point"):
        lg.Relay.Params(on_point=0.0, off_point=0.0)
    with pytest.raises(ValidationError, match="'off' or 'on'"):
        lg.Relay.Params(on_point=1.0, off_point=0.0, initial="up")


def test_relay_driven_by_a_sine_switches_at_the_analytical_instants():
    """u = sin(2π f t); on at sin = 0.5 (t = (1/12 + n)/f), off at sin = −0.5
    (t = (7/12 + n)/f). The output follows one major step after the first tick past."""
    f, h = 2.0, 1e-3
    diagram = {
        "blocksim": 1,
        "blocks": {
            "u": {"type": "sources.sine", "params": {"frequency": f}},
            "relay": {"type": "logic.relay",
                      "params": {"on_point": 0.5, "off_point": -0.5, "off_value": -1.0}},
        },
        "connections": ["u.y -> relay.u"],
        "solver": {"method": "rk4", "step": h, "t_end": 1.5},
    }
    res = blocksim.run(diagram)
    t, y = res.time, res["relay.y"]
    k = np.round(t / h).astype(int)
    n = np.arange(4)
    on, off = (1 / 12 + n) / f, (7 / 12 + n) / f
    events = sorted([(tt, 1.0) for tt in on] + [(tt, -1.0) for tt in off])
    expected = np.full(t.shape, -1.0)
    for t_ev, level in events:  # state set at the first tick at or after the event ...
        k_ev = math.ceil(t_ev / h - 1e-9)
        expected[k >= k_ev + 1] = level  # ... and seen at the next one
    np.testing.assert_array_equal(y, expected)
    edges = t[1:][np.diff(y) != 0]
    np.testing.assert_allclose(edges, [e[0] for e in events if e[0] < 1.5], atol=2 * h)


# --- latch -----------------------------------------------------------------------------
def test_latch_set_reset_reset_dominant(build, step_through):
    b = build(lg.Latch, {"S": 1, "R": 1})
    assert b.direct_feedthrough() == {"Q": ("S", "R")}
    sr = [(0, 0), (1, 0), (0, 0), (1, 1), (0, 0), (2.0, 0), (0, -1.0), (0, 0)]
    q = step_through(b, [list(v) for v in sr])[:, 0]
    np.testing.assert_array_equal(q, [0, 1, 1, 0, 0, 1, 0, 0])


def test_latch_initial_set_vector(build, step_through):
    b = build(lg.Latch, {"S": 2, "R": 2}, initial="set")
    assert b.n_dstates() == 2
    q = step_through(b, [[0, 0, 0, 1], [0, 0, 0, 0], [0, 1, 0, 0]])
    np.testing.assert_array_equal(q, [[1, 0], [1, 0], [1, 1]])
    assert "share one width" in b.check_widths({"S": 2, "R": 1, "Q": 2})
