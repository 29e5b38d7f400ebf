"""Thermal drive (diagrams/subsystems/thermal_drive.yaml): a full drive at constant torque
and speed heats its networks to the steady state the networks predict for its losses.

The thermal capacitances are scaled down 1000× (densities, sink and case) so the
540 s machine time constant becomes 0.54 s: steady states do not depend on C."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import blocksim

THERMAL_DRIVE = str(Path(__file__).parents[2] / "diagrams" / "subsystems" / "thermal_drive.yaml")
FAST = {
    f"machine_thermal.rho_{m}": v
    for m, v in (("cu", 8.93), ("fe", 7.9), ("ins", 1.2), ("pm", 7.5), ("air", 1e-3))
}
FAST.update({"inverter_thermal.C_sink": 1.238, "inverter_thermal.C_case": 0.131})


@pytest.fixture(scope="module")
def heated():
    diagram = {
        "blocksim": 1,
        "blocks": {
            "torque": {"type": "sources.constant", "params": {"value": 120.0}},
            "zero": {"type": "sources.constant", "params": {"value": 0.0}},
            "drive": {
                "subsystem": THERMAL_DRIVE,
                "params": {
                    "k_g": 1.0,
                    "J_total": 1e7,
                    "rotor.w0": 300.0,
                    "dc_link.ideal": True,
                    **FAST,
                },
            },
        },
        "connections": ["torque.y -> drive.T_ref", "zero.y -> drive.T_w, drive.w_ref"],
        "solver": {"method": "rk4", "step": 62.5e-6, "t_end": 10.0},
        "log": {
            "interval": 1e-3,
            "signals": [
                "drive.P_cu",
                "drive.P_fe",
                "drive.P_inv_loss",
                "drive.T_w",
                "drive.T_machine",
                "drive.T_j",
                "drive.T_inverter",
            ],
        },
    }
    checked = blocksim.load(diagram)
    return checked, blocksim.run(checked, backend="auto")


def test_winding_reaches_the_network_steady_state(heated):
    checked, res = heated
    net = checked.model.blocks["drive.machine_thermal"].network()
    assert net.time_constants().max() < 1.0  # the scaling worked: 10 s is > 10 τ
    losses = [res["drive.P_cu"][-1], res["drive.P_fe"][-1]]
    expected = net.steady_state(losses)
    np.testing.assert_allclose(res["drive.T_machine"][-1], expected, atol=1e-3)
    assert res["drive.T_w"][-1] > 100.0  # it did heat up (coolant 65 °C)
    # copper loss rose with the winding temperature as R_s(T) says
    T_w, P_cu = res["drive.T_w"], res["drive.P_cu"]
    early = np.argmax(res.time >= 0.05)  # currents settled, winding still near 65 °C
    alpha = 0.00393
    expected_ratio = (1 + alpha * (T_w[-1] - 20)) / (1 + alpha * (T_w[early] - 20))
    assert P_cu[-1] / P_cu[early] == pytest.approx(expected_ratio, rel=2e-3)


def test_junction_reaches_the_inverter_steady_state(heated):
    checked, res = heated
    net = checked.model.blocks["drive.inverter_thermal"].network()
    # the switching loss ∝ Σ|i_k| ripples at 6·f_e; the network (exact ZOH at 1 ms) sees
    # it sampled, so compare means over the last second (linear network: mean in, mean out)
    last = res.time > res.time[-1] - 1.0
    expected = net.steady_state([res["drive.P_inv_loss"][last].mean()])
    np.testing.assert_allclose(res["drive.T_inverter"][last].mean(axis=0), expected, atol=2e-3)
    assert res["drive.T_j"][last].mean() == pytest.approx(expected[0], abs=2e-3)
    assert res["drive.T_j"][-1] > 30.0
