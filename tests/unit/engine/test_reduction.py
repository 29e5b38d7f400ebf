"""Constants folded at plan time (blocksim.reduction): a switch with a constant control is
a copy of the input it passes, what feeds only the other input is not computed, and every
logged value is bit for bit what the whole diagram computes (both backends, sweeps)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import blocksim
from blocksim.blocks.core import routing as r
from blocksim.errors import SimulationError
from blocksim.plan import plan_for


def diagram(control: dict, *, log: list[str] | None = None, u2: str = "delay",
            t_end: float = 0.05) -> dict:
    """u1 = a sine through a gain; u2 = a second sine through a gain and a block chosen by
    ``u2`` (a unit delay: discrete state; a first-order lag: continuous state; a division
    by zero: not finite); the switch picks by ``control``'s value; its output integrated."""
    tail = {"delay": {"type": "discrete.unit_delay", "params": {"Ts": 1e-3}},
            "lag": {"type": "linear.first_order", "params": {"tau": 0.01}},
            "nan": {"type": "math.product", "params": {"ops": "*/"}}}[u2]
    blocks = {
        "c": control,
        "src1": {"type": "sources.sine", "params": {"amplitude": 2.0, "frequency": 7.0}},
        "src2": {"type": "sources.sine", "params": {"amplitude": 3.0, "frequency": 5.0}},
        "g1": {"type": "math.gain", "params": {"k": 1.5}},
        "g2": {"type": "math.gain", "params": {"k": -0.5}},
        "tail": tail,
        "sw": {"type": "routing.switch", "params": {"criterion": ">=", "threshold": 0.5}},
        "int": {"type": "linear.integrator"},
    }
    conns = ["src1.y -> g1.u", "src2.y -> g2.u", "g1.y -> sw.u1", "c.y -> sw.control",
             "tail.y -> sw.u2", "sw.y -> int.u"]
    if u2 == "nan":
        blocks["zero"] = {"type": "sources.constant", "params": {"value": 0.0}}
        conns += ["g2.y -> tail.u1", "zero.y -> tail.u2"]
    else:
        conns.append("g2.y -> tail.u")
    return {"blocksim": 1, "blocks": blocks, "connections": conns,
            "solver": {"method": "rk4", "step": 1e-4, "t_end": t_end},
            "log": {"interval": 1e-3, "signals": log or ["sw.y", "int.y"]}}


def constant(value: float) -> dict:
    return {"type": "sources.constant", "params": {"value": value}}


def held(value: float) -> dict:
    """The same value from a block that is not constant (a step after the end)."""
    return {"type": "sources.step", "params": {"t_step": 10.0, "initial": value,
                                               "final": value}}


def run(d: dict, backend: str) -> np.ndarray:
    res = blocksim.run(d, backend=backend)
    return np.column_stack([res[c] for c in res.columns])


@pytest.mark.parametrize("backend", ["python", "numba"])
@pytest.mark.parametrize("value, skipped", [
    (1.0, {"src2", "g2", "tail"}),   # u1 passed: the u2 chain is not computed
    (0.0, {"src1", "g1"}),           # u2 passed
])  # fmt: skip
def test_the_branch_never_passed_is_not_computed_and_results_are_the_same(
        backend, value, skipped):
    d = diagram(constant(value))
    p = plan_for(blocksim.load(d))
    assert set(p.not_computed) == skipped | {"c"}  # the control: read by nothing now
    assert {"c", "sw"} <= p.reduced_on
    sw = next(bp for bp in p.blocks if bp.name == "sw")
    assert sw.block.output is r.copy_output and sw.block.type_name == "routing.switch"
    reference = diagram(held(value))  # the same values through a switch that switches
    assert not plan_for(blocksim.load(reference)).not_computed
    np.testing.assert_array_equal(run(d, backend), run(reference, backend))


def test_constants_are_evaluated_through_constant_blocks():
    """A control computed from constants (constant → gain → switch) folds too."""
    d = diagram(constant(0.2))
    d["blocks"]["scale"] = {"type": "math.gain", "params": {"k": 5.0}}
    d["connections"] = [c.replace("c.y -> sw.control", "c.y -> scale.u") for c in
                        d["connections"]] + ["scale.y -> sw.control"]
    p = plan_for(blocksim.load(d))
    assert {"src2", "g2", "tail", "c", "scale"} <= set(p.not_computed)  # 0.2·5 ≥ 0.5


@pytest.mark.parametrize("case", ["logged", "continuous state", "shared"])
def test_what_is_needed_otherwise_is_computed(case):
    if case == "logged":
        d = diagram(constant(1.0), log=["sw.y", "g2.y"])
        expected = {"tail", "c"}  # g2 logged (and src2, which it reads)
    elif case == "continuous state":
        d = diagram(constant(1.0), u2="lag")
        expected = {"c"}  # the lag keeps its RK slice: it and its inputs run
    else:  # src2 also feeds the integrated branch
        d = diagram(constant(1.0))
        d["connections"][0] = "src2.y -> g1.u"
        d["blocks"].pop("src1")
        expected = {"g2", "tail", "c"}
    p = plan_for(blocksim.load(d))
    assert set(p.not_computed) == expected
    np.testing.assert_array_equal(run(d, "numba"), run(d, "python"))


def test_a_non_finite_value_in_a_branch_not_computed_does_not_stop_the_run():
    """Documented: the branch is not computed, so its division by zero never happens;
    the same diagram whose control is not constant stops at t = 0 naming the block."""
    res = blocksim.run(diagram(constant(1.0), u2="nan"), backend="numba")
    assert np.all(np.isfinite(res["int.y"]))
    with pytest.raises(SimulationError, match="tail"):
        blocksim.run(diagram(held(1.0), u2="nan"), backend="numba")


def test_elementwise_control_picking_both_inputs_is_not_reduced():
    d = {"blocksim": 1, "blocks": {
        "c": {"type": "sources.constant", "params": {"value": [1.0, 0.0]}},
        "a": {"type": "sources.constant", "params": {"value": [1.0, 2.0]}},
        "b": {"type": "sources.constant", "params": {"value": [3.0, 4.0]}},
        "sw": {"type": "routing.switch", "params": {"threshold": 0.5}}},
        "connections": ["a.y -> sw.u1", "c.y -> sw.control", "b.y -> sw.u2"],
        "solver": {"method": "euler", "step": 1e-3, "t_end": 0.01}, "log": {"signals": ["sw.y"]}}
    p = plan_for(blocksim.load(d))
    assert not p.not_computed and not p.reduced_on
    np.testing.assert_array_equal(blocksim.run(d)["sw.y"][-1], [1.0, 4.0])


@settings(max_examples=300, deadline=None)
@given(criterion=st.sampled_from([">=", ">", "!=0"]),
       threshold=st.floats(-2.0, 2.0),
       control=st.lists(st.one_of(st.floats(-3.0, 3.0), st.sampled_from(
           [0.0, -0.0, math.inf, -math.inf, math.nan])), min_size=1, max_size=3),
       data=st.data())
def test_the_simpler_switch_gives_the_kernels_output(criterion, threshold, control, data):
    w = len(control) if len(control) > 1 else data.draw(st.integers(1, 3))
    params = {"criterion": criterion} | ({} if criterion == "!=0" else
                                         {"threshold": threshold})
    sw = r.Switch("sw", r.Switch.Params(**params))
    u1 = np.array(data.draw(st.lists(st.floats(-1e3, 1e3), min_size=w, max_size=w)))
    u2 = np.array(data.draw(st.lists(st.floats(-1e3, 1e3), min_size=w, max_size=w)))
    c = np.array(control)
    y = np.zeros(w)
    r.switch_output(0.0, None, None, np.concatenate([u1, c, u2]), sw.record(), y)
    form = sw.reduced({"control": c})
    if form is None:  # both inputs passed, each for some element
        assert len({sw.passes_u1(v) for v in c}) == 2
        return
    reads, kernel = form
    y2 = np.zeros(w)
    kernel(0.0, None, None, u1 if reads == ("u1",) else u2, None, y2)
    np.testing.assert_array_equal(y2, y)


def test_check_lists_the_blocks_not_computed(run_cli, write):
    import yaml

    path = write("d.yaml", yaml.safe_dump(diagram(constant(1.0))))
    code, out, _ = run_cli("check", path)
    assert code == 0 and "not computed (4)" in out
    assert "tail: 'sw' (routing.switch) does not read its input 'u2' (its control is " \
           "constant)" in out


@pytest.mark.parametrize("batched", [False, True])
def test_a_sweep_of_the_constant_plans_each_run_again(batched):
    """Runs of a sweep reuse the loaded diagram for parameter changes; a change of a
    constant the plan folded is planned again: each run equals its separate run."""
    values = [1.0, 0.0, 1.0, 0.0]
    spec = {"blocksim": 1, "diagram": diagram(constant(1.0)), "backend": "numba",
            "vary": [{"list": [{"c.value": v} for v in values]}],
            "metrics": {"y_end": {"signal": "int.y", "kind": "final"}}}
    table = blocksim.sweep(spec, jobs=1, progress=False, batched=batched)
    separate = [blocksim.run(diagram(constant(v)), backend="numba")["int.y"][-1]
                for v in values]
    assert list(table["y_end"]) == separate
    assert separate[0] != separate[1]


#: the blocks of the random diagrams: (type, params, inputs)
_KINDS = [
    ("math.gain", {"k": -0.7}, ["u"]),
    ("math.sum", {"signs": "+-"}, ["u1", "u2"]),
    ("math.product", {"ops": "**"}, ["u1", "u2"]),
    ("discrete.unit_delay", {"Ts": 2e-3}, ["u"]),
    ("linear.first_order", {"tau": 0.02}, ["u"]),
    ("math.saturation", {"lower": -1.0, "upper": 1.0}, ["u"]),
]


@st.composite
def switched_diagrams(draw) -> tuple[dict, dict]:
    """A random DAG of sources, switches with a constant control and other blocks, and
    the same diagram with every control from a block that is not constant."""
    n = draw(st.integers(3, 12))
    blocks: dict = {"s0": {"type": "sources.sine", "params": {"frequency": 3.0}},
                    "s1": {"type": "sources.step", "params": {"t_step": 0.01}}}
    conns: list[str] = []
    names = ["s0", "s1"]
    controls = []
    for i in range(n):
        name = f"b{i}"
        if draw(st.booleans()):
            criterion = draw(st.sampled_from([">=", "!=0"]))
            blocks[name] = {"type": "routing.switch", "params": {"criterion": criterion}}
            c = f"c{i}"
            controls.append((c, draw(st.sampled_from([-1.0, 0.0, 1.0]))))
            conns += [f"{draw(st.sampled_from(names))}.y -> {name}.u1",
                      f"{c}.y -> {name}.control",
                      f"{draw(st.sampled_from(names))}.y -> {name}.u2"]
        else:
            typ, params, ports = draw(st.sampled_from(_KINDS))
            blocks[name] = {"type": typ, "params": dict(params)}
            conns += [f"{draw(st.sampled_from(names))}.y -> {name}.{p}" for p in ports]
        names.append(name)
    logged = draw(st.lists(st.sampled_from(names), min_size=1, max_size=3, unique=True))
    base = {"blocksim": 1, "connections": conns,
            "solver": {"method": "heun", "step": 1e-3, "t_end": 0.03},
            "log": {"signals": [f"{b}.y" for b in logged]}}
    folded = {**base, "blocks": {**blocks, **{c: constant(v) for c, v in controls}}}
    whole = {**base, "blocks": {**blocks, **{c: held(v) for c, v in controls}}}
    return folded, whole


@settings(max_examples=60, deadline=None)
@given(pair=switched_diagrams())
def test_random_diagrams_log_what_the_whole_diagram_computes(pair):
    """Whatever is folded or not computed, the logged values are bit for bit those of the
    same diagram whose controls are not constant (python backend; no block there is
    reduced)."""
    folded, whole = pair
    assert not plan_for(blocksim.load(whole)).not_computed
    np.testing.assert_array_equal(run(folded, "python"), run(whole, "python"))


def test_a_block_type_whose_reduced_form_is_wrong_gets_a_clear_error(monkeypatch):
    from blocksim.errors import BlocksimError

    monkeypatch.setattr(r.Switch, "reduced", lambda self, constant: (("u3",), r.copy_output))
    with pytest.raises(BlocksimError, match=r"block 'sw' \(routing.switch\): its reduced\(\) "
                       r"gave inputs it does not have \('u3'; its inputs: u1, control, u2\)"):
        plan_for(blocksim.load(diagram(constant(1.0))))
