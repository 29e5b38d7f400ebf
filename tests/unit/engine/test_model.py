"""Flattening: parameter files, namespaces, subsystem overrides and port rewiring."""

from __future__ import annotations

import pytest

import blocksim
from blocksim import DiagramError

MACHINE = """\
blocksim: 1
description: a parameter set used by several diagrams
parameters:
  R_s: 0.0267
  L_q: 1.3e-3
  tau_q: "L_q/R_s"
"""


def lag_diagram(include: str, tau: str) -> str:
    return f"""\
blocksim: 1
include: {include}
parameters:
  gain: 2.0
blocks:
  u: {{type: sources.constant, params: {{value: 1.0}}}}
  lag: {{type: linear.first_order, params: {{tau: "{tau}", K: gain}}}}
connections:
  - u.y -> lag.u
solver: {{method: rk4, step: 1.0e-3, t_end: 0.01}}
"""


def test_parameter_file_included(write):
    write("params/machine.yaml", MACHINE)
    checked = blocksim.load(write("d.yaml", lag_diagram("[params/machine.yaml]", "tau_q")))
    assert checked.model.blocks["lag"].params.tau == pytest.approx(1.3e-3 / 0.0267)
    assert checked.model.parameters["gain"] == 2.0


def test_parameter_file_in_a_namespace(write):
    write("params/machine.yaml", MACHINE)
    d = write("d.yaml", lag_diagram("{machine: params/machine.yaml}", "machine.tau_q"))
    checked = blocksim.load(d)
    assert checked.model.blocks["lag"].params.tau == pytest.approx(1.3e-3 / 0.0267)


@pytest.mark.parametrize(
    "include, key",
    [("[params/machine.yaml]", "R_s"), ("{machine: params/machine.yaml}", "machine.R_s")],
)
def test_override_of_an_included_parameter_propagates(write, include, key):
    write("params/machine.yaml", MACHINE)
    tau = "machine.tau_q" if key.startswith("machine") else "tau_q"
    d = write("d.yaml", lag_diagram(include, tau))
    checked = blocksim.load(d, overrides={key: 0.013, "gain": 3.0})
    assert checked.model.blocks["lag"].params.tau == pytest.approx(0.1)  # L_q / new R_s
    assert checked.model.blocks["lag"].params.K == 3.0


def test_bad_parameter_file_names_its_line(write):
    write("params/machine.yaml", MACHINE.replace('"L_q/R_s"', '"L_q/R_ss"'))
    with pytest.raises(DiagramError, match=r"machine.yaml:6: parameter 'tau_q'.*unknown name"):
        blocksim.load(write("d.yaml", lag_diagram("[params/machine.yaml]", "tau_q")))


SUB = """\
blocksim: 1
parameters: {tau: 1.0}
blocks:
  lag: {type: linear.first_order, params: {tau: tau}}
inports: {u: [lag.u]}
outports: {y: lag.y}
"""


def test_subsystem_instances_and_overrides(write):
    write("sub.yaml", SUB)
    d = write(
        "d.yaml",
        """\
    blocksim: 1
    blocks:
      u: {type: sources.constant, params: {value: 1.0}}
      left: {subsystem: sub.yaml}
      right: {subsystem: sub.yaml, params: {tau: 0.5}}
    connections:
      - u.y -> left.u, right.u
    solver: {method: rk4, step: 1.0e-3, t_end: 0.01}
    log: {signals: [left.y, right.lag.y]}
    """,
    )
    checked = blocksim.load(d)
    assert set(checked.model.blocks) == {"u", "left.lag", "right.lag"}
    assert checked.model.blocks["right.lag"].params.tau == 0.5
    res = blocksim.run(checked)
    assert res.columns == ["left.y", "right.lag.y"]
    with pytest.raises(DiagramError, match="'tua' is not a parameter of sub.yaml.*'tau'"):
        blocksim.load(d, overrides={"right.tua": 1.0})
    checked = blocksim.load(d, overrides={"left.tau": 0.25})
    assert checked.model.blocks["left.lag"].params.tau == 0.25


def test_unknown_subsystem_port(write):
    write("sub.yaml", SUB)
    d = write(
        "d.yaml",
        """\
    blocksim: 1
    blocks:
      u: {type: sources.constant, params: {value: 1.0}}
      left: {subsystem: sub.yaml}
    connections:
      - u.y -> left.x
    """,
    )
    with pytest.raises(DiagramError, match="d.yaml:6: subsystem 'left' has no inport 'x'"):
        blocksim.load(d)


def test_instance_swaps_a_block_type(write):
    write("sub.yaml", SUB)
    text = """\
    blocksim: 1
    blocks:
      u: {type: sources.constant, params: {value: 1.0}}
      a: {subsystem: sub.yaml}
      b: {subsystem: sub.yaml, params: {lag.type: linear.integrator}}
    connections:
      - u.y -> a.u, b.u
    solver: {method: rk4, step: 1.0e-3, t_end: 0.01}
    """
    with pytest.raises(DiagramError, match="block 'b.lag' .linear.integrator.*tau"):
        blocksim.load(write("d.yaml", text))  # the integrator takes no tau
    # `null` drops the parameter the new type does not take
    text = text.replace("lag.type: linear.integrator", "lag.type: linear.integrator, lag.tau: null")
    checked = blocksim.load(write("d.yaml", text))
    assert checked.model.blocks["b.lag"].type_name == "linear.integrator"
    assert checked.model.blocks["a.lag"].type_name == "linear.first_order"
    checked = blocksim.load(write("d.yaml", text), overrides={"a.lag.tau": 0.25})
    assert checked.model.blocks["a.lag"].params.tau == 0.25


def test_overrides_for_an_already_loaded_model_are_refused_not_ignored():
    d = {
        "blocksim": 1, "parameters": {"tau": 0.5},
        "blocks": {"c": {"type": "sources.constant", "params": {"value": 1.0}},
                   "lag": {"type": "linear.first_order", "params": {"tau": "tau"}}},
        "connections": ["c.y -> lag.u"], "solver": {"method": "rk4", "step": 0.01, "t_end": 0.1}}
    checked = blocksim.load(d)
    with pytest.raises(blocksim.BlocksimError, match="blocksim.load"):
        blocksim.run(checked, overrides={"tau": 0.1})
    with pytest.raises(blocksim.BlocksimError, match="solver settings"):
        blocksim.run(checked, solver={"method": "euler"})
    assert blocksim.run(blocksim.load(d, overrides={"tau": 0.1})).ok
