"""thermal.inverter_lptn: Table 2.6 network + junction–case from the device data file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from pydantic import ValidationError

import blocksim.diagrams
from blocksim.blocks.thermal.inverter_lptn import (
    InverterLPTN,
    InverterThermalParams,
    foster_to_cauer,
    inverter_network,
    junction_case,
)
from blocksim.blocks.thermal.lptn import build_network

PARAMS = Path(blocksim.diagrams.__file__).resolve().parent / "params"
REF = PARAMS / "inverter_thermal_ref.yaml"
DEVICE = PARAMS / "sic_mosfet_cab450m12xm3.yaml"


def ref(**kw) -> InverterThermalParams:
    return InverterThermalParams(**{"data": REF, "device": DEVICE, **kw})


def device_data() -> dict:
    return yaml.safe_load(DEVICE.read_text())["parameters"]


def test_table_2_6_and_device_data_are_used():
    p = ref()
    assert (p.R_sa, p.R_cs, p.C_sink, p.T_amb, p.n_sw) == (0.0073, 0.0043, 1238, 25, 6)
    d = device_data()
    assert p.R_th_jc == d["R_th_jc"] and p.zth_jc_tau == d["zth_jc_tau"]


@pytest.mark.parametrize("model", ["lumped", "cauer"])
def test_steady_junction_temperature_is_the_series_resistance_times_loss(model):
    p = ref(jc_model=model)
    net = inverter_network(p)
    P = 1800.0
    hand = 25.0 + P * (p.R_th_jc / 6 + 0.0043 + 0.0073)  # six switches in parallel, then series
    T = net.steady_state([P])
    assert T[net.index("junction")] == pytest.approx(hand, rel=1e-9)
    assert T[net.index("case")] == pytest.approx(25.0 + P * (0.0043 + 0.0073), rel=1e-9)
    assert T[net.index("sink")] == pytest.approx(25.0 + P * 0.0073, rel=1e-9)


def test_lumped_junction_capacitance_is_the_foster_first_moment():
    d = device_data()
    R, tau = np.array(d["zth_jc_R"]), np.array(d["zth_jc_tau"])
    Rj, Cj = junction_case(ref())
    assert Rj[0] == d["R_th_jc"]
    assert Cj[0] * Rj[0] == pytest.approx((R * tau).sum() / R.sum(), rel=1e-12)
    net = inverter_network(ref())
    assert net.C[net.index("junction")] == pytest.approx(6 * Cj[0], rel=1e-12)


def test_cauer_ladder_reproduces_the_foster_curve():
    d = device_data()
    R, tau = np.array(d["zth_jc_R"]), np.array(d["zth_jc_tau"])
    Rc, Cc = foster_to_cauer(R, tau)
    assert np.all(Rc > 0) and np.all(Cc > 0)
    assert Rc.sum() == pytest.approx(R.sum(), rel=1e-12)
    # step response of the ladder with the case held fixed = Z_th(t) of the datasheet
    names = [f"n{k}" for k in range(len(Rc))]
    nodes = [{"name": nm, "C": c} for nm, c in zip(names, Cc, strict=True)]
    nodes.append({"name": "case", "T": 0.0})
    chain = names + ["case"]
    edges = [{"a": chain[k], "b": chain[k + 1], "R": r} for k, r in enumerate(Rc)]
    net = build_network(nodes, edges, ["n0"])
    lam, V = np.linalg.eig(net.A)
    T_ss = net.steady_state([1.0])
    c = np.linalg.solve(V, -T_ss)
    for t in (1e-4, 1e-3, 1e-2, 0.05, 0.2, 1.0):
        Z_ladder = (T_ss + (V @ (c * np.exp(lam * t))).real)[0]
        Z_foster = float((R * (1 - np.exp(-t / tau))).sum())
        assert Z_ladder == pytest.approx(Z_foster, rel=1e-9)


def test_junction_varies_much_faster_than_the_sink():
    tc = inverter_network(ref()).time_constants()
    assert tc[0] == pytest.approx(10.08, rel=1e-3)  # sink: ≈ C_sink·(R_sa + …)
    assert tc[-1] < 0.1  # junction: tens of milliseconds
    assert tc[0] / tc[-1] > 100


def test_block_ports_and_initial_state(Runner):
    blk = InverterLPTN("inv", ref(Ts=0.01))
    assert [(q.name, q.width, q.unit) for q in blk.input_ports()] == [("P", 1, "W")]
    assert [(q.name, q.width) for q in blk.output_ports()] == [("T", 3), ("T_j", 1)]
    run = Runner(blk)
    np.testing.assert_array_equal(run.output([0.0]), [25.0, 25.0, 25.0, 25.0])
    run.update([1000.0])
    y = run.output([1000.0])
    assert y[3] == y[0] > 25.0 and y[1] < y[0]


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"zth_jc_R": [0.05, 0.05, 0.05, 0.05]}, "sum to 0.2 K/W but R_th_jc = 0.11"),
        ({"zth_jc_tau": [0.001, 0.01]}, "one time constant per resistance"),
        ({"R_sa": -0.0073}, "R_sa"),
        ({"C_sink": 0.0}, "C_sink"),
        ({"device": None, "R_th_jc": 0.11}, "no junction capacitance"),
        ({"device": None, "R_th_jc": 0.11, "jc_model": "cauer"}, "needs the Foster terms"),
    ],
)
def test_bad_parameters_are_clear_errors(kw, message):
    with pytest.raises(ValidationError, match=message):
        ref(**kw)


def test_explicit_junction_capacitance_without_device_file():
    p = InverterThermalParams(data=REF, R_th_jc=0.11, C_jc=0.5)
    net = inverter_network(p)
    assert net.C[0] == 3.0 and net.time_constants()[-1] > 0


def test_numba_kernels_equal_python(Runner, lptn_compiled, compare_compiled):
    for params in (ref(Ts=1e-3, jc_model="cauer"), ref()):
        py = Runner(InverterLPTN("inv", params))
        nb = Runner(InverterLPTN("inv", params), lptn_compiled)
        x = np.linspace(30.0, 60.0, py.block.network().n)
        compare_compiled(py, nb, [1500.0], x)


def test_ambient_temperature_as_an_input(Runner):
    blk = InverterLPTN("inv", ref(ambient_input=True, Ts=0.5))
    assert [q.name for q in blk.input_ports()] == ["P", "T_amb"]
    run = Runner(blk)
    for _ in range(400):  # 200 s ≫ 10 s
        run.update([1000.0, 45.0])
    hand = 45.0 + 1000.0 * (0.11 / 6 + 0.0043 + 0.0073)
    assert run.output([1000.0, 45.0])[3] == pytest.approx(hand, rel=1e-9)


def test_junction_feedback_through_r_ds_on_reaches_the_fixed_point():
    """inverter_average (T_j input) → P_loss → inverter_lptn → T_j, at a fixed operating
    point: the steady junction temperature solves T_j = T_amb + R_tot·P_loss(T_j)."""
    from scipy.optimize import brentq

    import blocksim
    from blocksim.blocks.electrical.inverter import InverterAverage

    inv_params = {"device": str(DEVICE), "f_sw": 16000.0, "T_j_input": True}
    u_op = [120.0, 40.0, 360.0, 250.0, -150.0]  # v_ab_ref [V], v_dc [V], i_ab [A]
    diagram = {
        "blocksim": 1,
        "blocks": {
            "vref": {"type": "sources.constant", "params": {"value": u_op[:2]}},
            "vdc": {"type": "sources.constant", "params": {"value": u_op[2]}},
            "iab": {"type": "sources.constant", "params": {"value": u_op[3:]}},
            "inv": {"type": "electrical.inverter_average", "params": inv_params},
            "th": {"type": "thermal.inverter_lptn", "params": {
                "data": str(REF), "device": str(DEVICE), "Ts": 0.25}},
        },
        "connections": ["vref.y -> inv.v_ab_ref", "vdc.y -> inv.v_dc", "iab.y -> inv.i_ab",
                        "inv.P_loss -> th.P", "th.T_j -> inv.T_j"],
        "solver": {"method": "rk4", "step": 0.25, "t_end": 400.0},
        "log": {"interval": 5.0, "signals": ["th.T_j", "inv.P_loss"]},
    }
    res = blocksim.run(diagram)
    blk = InverterAverage("inv", InverterAverage.Params(**inv_params))
    rec = blk.record()

    def p_loss(T_j: float) -> float:
        y = np.zeros(7)
        InverterAverage.output(0.0, np.zeros(0), np.zeros(0), np.array([*u_op, T_j]), rec, y)
        return y[3]

    R_tot = 0.11 / 6 + 0.0043 + 0.0073
    T_star = brentq(lambda T: T - 25.0 - R_tot * p_loss(T), 25.0, 175.0, xtol=1e-13)
    assert p_loss(T_star) > p_loss(25.0)  # R_ds,on rises with T_j
    assert res["th.T_j"][-1] == pytest.approx(T_star, rel=1e-9)
    assert res["inv.P_loss"][-1] == pytest.approx(p_loss(T_star), rel=1e-9)
