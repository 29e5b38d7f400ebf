"""core.routing: kernels (plain and numba-compiled), width inference and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

import blocksim
from blocksim.blocks.core import routing as r

# fixtures from conftest.py: build, outputs, update (kernels run plain and numba-compiled, compared)


# --- mux -------------------------------------------------------------------------------
def test_mux_count_concatenates_inherited_inputs(build, outputs):
    b = build(r.Mux, {"u1": 2, "u2": 1, "u3": 3}, inputs=3)
    assert [p.name for p in b.input_ports()] == ["u1", "u2", "u3"]
    assert b.widths["y"] == 6
    u = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    np.testing.assert_array_equal(outputs(b, u), u)


def test_mux_given_widths():
    b = r.Mux("m", r.Mux.Params(inputs=[2, None]))
    assert [(p.name, p.width) for p in b.input_ports()] == [("u1", 2), ("u2", None)]
    assert b.infer_output_widths({"u1": 2}) == {}
    assert b.infer_output_widths({"u1": 2, "u2": 3}) == {"y": 5}
    assert "inputs add up to 5" in b.check_widths({"u1": 2, "u2": 3, "y": 4})


@pytest.mark.parametrize("inputs, message", [
    (0, "must be >= 1"), ([], "empty list"), ([2, 0], "every width must be >= 1"),
])  # fmt: skip
def test_mux_errors(inputs, message):
    with pytest.raises(ValidationError, match=message):
        r.Mux.Params(inputs=inputs)


# --- demux -----------------------------------------------------------------------------
def test_demux_equal_parts(build, outputs):
    b = build(r.Demux, {"u": 6}, outputs=3)
    assert [b.widths[f"y{k}"] for k in (1, 2, 3)] == [2, 2, 2]
    np.testing.assert_array_equal(outputs(b, np.arange(6.0)), np.arange(6.0))


def test_demux_given_widths_with_one_rest(build):
    b = build(r.Demux, {"u": 5}, outputs=[1, None, 2])
    assert [b.widths[f"y{k}"] for k in (1, 2, 3)] == [1, 2, 2]
    assert b.infer_output_widths({}) == {"y1": 1, "y3": 2}


def test_demux_errors():
    b = r.Demux("d", r.Demux.Params(outputs=2))
    assert "does not split into 2 equal parts" in b.check_widths({"u": 5, "y1": 2, "y2": 3})
    b = r.Demux("d", r.Demux.Params(outputs=[2, 2]))
    assert "add up to 4 but input u has width 5" in b.check_widths({"u": 5, "y1": 2, "y2": 2})
    b = r.Demux("d", r.Demux.Params(outputs=[4, None]))
    assert "too small" in b.check_widths({"u": 4, "y1": 4, "y2": 1})
    with pytest.raises(ValidationError, match="more than one null"):
        r.Demux.Params(outputs=[None, None])


# --- selector --------------------------------------------------------------------------
def test_selector_picks_reorders_and_repeats(build, outputs):
    b = build(r.Selector, {"u": 4}, indices=[3, 0, 0])
    assert b.widths["y"] == 3
    np.testing.assert_array_equal(outputs(b, [10.0, 11.0, 12.0, 13.0]), [13.0, 10.0, 10.0])
    b = build(r.Selector, {"u": 3}, indices=1)
    np.testing.assert_array_equal(outputs(b, [10.0, 11.0, 12.0]), [11.0])


def test_selector_errors():
    b = r.Selector("s", r.Selector.Params(indices=[0, 3, 5]))
    msg = b.check_widths({"u": 3, "y": 3})
    assert "indices [3, 5] are out of range for input u of width 3" in msg
    assert "0..2" in msg
    with pytest.raises(ValidationError, match="negative"):
        r.Selector.Params(indices=[0, -1])
    with pytest.raises(ValidationError, match="empty"):
        r.Selector.Params(indices=[])


# --- switch ----------------------------------------------------------------------------
@pytest.mark.parametrize("criterion, threshold, control, expected", [
    (">=", 1.0, [0.5, 1.0, 2.0], [20.0, 1.0, 1.0]),
    (">", 1.0, [0.5, 1.0, 2.0], [20.0, 20.0, 1.0]),
    ("!=0", 0.0, [0.0, -1e-9, math.nan], [20.0, 1.0, 1.0]),
    (">=", 0.0, [math.nan, 0.0, -1.0], [20.0, 1.0, 20.0]),
])  # fmt: skip
def test_switch_scalar_control(criterion, threshold, control, expected, build, outputs):
    b = build(r.Switch, {"u1": 2, "control": 1, "u2": 2}, criterion=criterion,
              threshold=threshold)
    for c, e in zip(control, expected, strict=True):
        y = outputs(b, [1.0, 2.0, c, 20.0, 40.0])
        np.testing.assert_array_equal(y, [e, 2.0 * e])


def test_switch_elementwise_control(build, outputs):
    b = build(r.Switch, {"u1": 3, "control": 3, "u2": 3}, threshold=0.5)
    y = outputs(b, [1.0, 2.0, 3.0, 0.0, 1.0, 0.5, -1.0, -2.0, -3.0])
    np.testing.assert_array_equal(y, [-1.0, 2.0, 3.0])


def test_switch_widths_and_errors():
    b = r.Switch("s", r.Switch.Params())
    assert b.infer_output_widths({"control": 1}) == {}
    assert b.infer_output_widths({"u2": 4}) == {"y": 4}
    assert "u1 has width 2 but u2 has width 3" in b.check_widths(
        {"u1": 2, "control": 1, "u2": 3, "y": 2})
    assert "control has width 2" in b.check_widths({"u1": 3, "control": 2, "u2": 3, "y": 3})
    with pytest.raises(ValidationError, match="does not use threshold"):
        r.Switch.Params(criterion="!=0", threshold=1.0)
    with pytest.raises(ValidationError, match="'>='"):
        r.Switch.Params(criterion="<")


# --- engine level ----------------------------------------------------------------------
def test_mux_selector_demux_chain_through_the_engine():
    diagram = {
        "blocksim": 1,
        "blocks": {
            "a": {"type": "sources.constant", "params": {"value": [1.0, 2.0]}},
            "b": {"type": "sources.clock"},
            "mux": {"type": "routing.mux", "params": {"inputs": 2}},
            "sel": {"type": "routing.selector", "params": {"indices": [2, 0, 1, 2]}},
            "dmx": {"type": "routing.demux", "params": {"outputs": [1, None]}},
            "sw": {"type": "routing.switch", "params": {"threshold": 0.5}},
            "c": {"type": "sources.constant", "params": {"value": -1.0}},
        },
        "connections": ["a.y -> mux.u1", "b.y -> mux.u2", "mux.y -> sel.u", "sel.y -> dmx.u",
                        "dmx.y1 -> sw.u1", "b.y -> sw.control", "a.y -> sw.u2"],
        "solver": {"method": "euler", "step": 0.25, "t_end": 1.0},
    }
    with pytest.raises(blocksim.DiagramError, match="u1 has width 1 but u2 has width 2"):
        blocksim.run(diagram)
    diagram["connections"][-1] = "c.y -> sw.u2"
    res = blocksim.run(diagram)
    t = res.time
    np.testing.assert_allclose(res["sel.y"], np.column_stack([t, 1 + 0 * t, 2 + 0 * t, t]))
    np.testing.assert_allclose(res["dmx.y2"], np.column_stack([1 + 0 * t, 2 + 0 * t, t]))
    np.testing.assert_allclose(res["sw.y"], np.where(t >= 0.5, t, -1.0))
