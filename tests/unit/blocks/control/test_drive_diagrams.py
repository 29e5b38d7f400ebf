"""Control blocks through the engine: FOC + average inverter + PMSM, and a torque-mode drive.

These runs check the timing semantics end to end (the engine holds the discrete
controller's αβ output between hits, the inverter passes it through in the stationary
frame) and the cascade torque reference → MTPA → current loop → machine → rotor.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import blocksim

ROOT = Path(__file__).resolve().parents[4]
PARAMS = ROOT / "diagrams" / "params"
MACHINE = {"p": "p", "R_s": "R_s", "psi_f": "psi_f", "L_d": "L_d", "L_q": "L_q"}
TS = 62.5e-6


def current_loop(delay: int, rpm: float, t_end: float, iq_ref: float = 10.0) -> dict:
    return {
        "blocksim": 1,
        "include": [str(PARAMS / "machine_ref.yaml"), str(PARAMS / "control_ref.yaml"),
                    str(PARAMS / "dc_supply_ref.yaml")],
        "blocks": {
            "id_ref": {"type": "sources.constant", "params": {"value": 0.0}},
            "iq_ref": {"type": "sources.step",
                       "params": {"t_step": 0.0, "initial": 0.0, "final": iq_ref}},
            "ref": {"type": "routing.mux", "params": {"inputs": 2}},
            "speed": {"type": "sources.constant", "params": {"value": rpm * math.pi / 30}},
            "vdc": {"type": "sources.constant", "params": {"value": "E_dc"}},
            "foc": {"type": "control.foc_current",
                    "params": {**MACHINE, "f_sw": "f_ctrl", "alpha_c": "alpha_c",
                               "delay_periods": delay}},
            "inv": {"type": "electrical.inverter_average",
                    "params": {"device": str(PARAMS / "sic_mosfet_cab450m12xm3.yaml"),
                               "f_sw": "f_sw"}},
            "pmsm": {"type": "electrical.pmsm_linear", "params": dict(MACHINE)},
        },
        "connections": [
            "id_ref.y -> ref.u1", "iq_ref.y -> ref.u2", "ref.y -> foc.i_dq_ref",
            "pmsm.i_ab -> foc.i_ab, inv.i_ab", "pmsm.theta_e -> foc.theta_e",
            "speed.y -> foc.w_M, pmsm.w_M", "vdc.y -> foc.v_dc, inv.v_dc",
            "foc.v_ab_ref -> inv.v_ab_ref", "inv.v_ab -> pmsm.v_ab",
        ],
        "solver": {"method": "rk4", "step": TS / 10, "t_end": t_end},
        "log": {"interval": TS, "signals": ["pmsm.i_dq", "foc.v_ab_ref"]},
    }


def test_engine_current_step_standstill_delay_0():
    res = blocksim.run(current_loop(0, 0.0, 6e-3))
    t, i_q = res.time, res["pmsm.i_dq"][:, 1]
    k = int(np.argmax(i_q >= 6.32))
    t63 = t[k - 1] + (6.32 - i_q[k - 1]) / (i_q[k] - i_q[k - 1]) * TS
    assert abs(t63 * 1500.0 - 1.0) < 0.10, t63  # 0.636 ms, as the unit-level loop
    assert i_q[-1] == pytest.approx(10.0, abs=0.02)
    assert np.max(np.abs(res["pmsm.i_dq"][:, 0])) < 1e-9


def test_engine_current_step_at_speed_delay_1():
    """4000 rpm: the output changes only at hits (held between), one period late; the
    currents settle on their references with the d axis barely disturbed."""
    res = blocksim.run(current_loop(1, 4000.0, 8e-3))
    i_dq = res["pmsm.i_dq"]
    assert i_dq[-1, 1] == pytest.approx(10.0, abs=0.02)
    assert abs(i_dq[-1, 0]) < 0.05
    assert np.max(np.abs(i_dq[:, 0])) < 3.0  # 2.4 A with the 1.5-period advance
    v = res["foc.v_ab_ref"]
    assert np.all(v[0] == 0.0) and np.any(v[2] != 0.0)  # first voltage one period late


def test_engine_torque_mode_drive_case1_conditions():
    """T_ref = 20 N·m (MTPA), T_L = 15 N·m, J = 0.018 kg·m², from standstill: after the
    current transient T_e = 20 N·m and the rotor accelerates at 5/0.018 rad/s²."""
    d = current_loop(1, 0.0, 0.05)
    blocks = d["blocks"]
    for k in ("id_ref", "iq_ref", "ref", "speed"):
        del blocks[k]
    blocks.update({
        "Tref": {"type": "sources.constant", "params": {"value": 20.0}},
        "TL": {"type": "sources.constant", "params": {"value": 15.0}},
        "t2i": {"type": "control.torque_to_current",
                "params": {**MACHINE, "i_max": "i_max_ref",
                           "voltage_margin": "voltage_margin"}},
        "rotor": {"type": "mechanical.rotor", "params": {"J": "J_m", "B": 0.0}},
    })
    d["connections"] = [
        "Tref.y -> t2i.T_ref", "rotor.w_M -> t2i.w_M, foc.w_M, pmsm.w_M",
        "vdc.y -> t2i.v_dc, foc.v_dc, inv.v_dc", "t2i.i_dq_ref -> foc.i_dq_ref",
        "pmsm.i_ab -> foc.i_ab, inv.i_ab", "pmsm.theta_e -> foc.theta_e",
        "foc.v_ab_ref -> inv.v_ab_ref", "inv.v_ab -> pmsm.v_ab",
        "pmsm.T_e -> rotor.T_e", "TL.y -> rotor.T_L",
    ]
    d["log"] = {"interval": 1e-3, "signals": ["pmsm.T_e", "rotor.w_M", "pmsm.i_dq",
                                             "t2i.i_dq_ref"]}
    res = blocksim.run(d)
    t, T_e, w = res.time, res["pmsm.T_e"], res["rotor.w_M"]
    late = t > 0.01
    assert np.allclose(T_e[late], 20.0, atol=0.02)
    slope = np.polyfit(t[late], w[late], 1)[0]
    assert slope == pytest.approx(5.0 / 0.018, rel=2e-3)
    np.testing.assert_allclose(res["pmsm.i_dq"][late], res["t2i.i_dq_ref"][late], atol=0.05)
    assert res["t2i.i_dq_ref"][-1, 0] < 0  # MTPA: negative d current for reluctance torque


def test_engine_speed_mode_cascade():
    """speed_pi (α_s = 150 rad/s, tuned on J = 0.018, B = 0) → MTPA → FOC → machine →
    rotor: a 20 rad/s speed step is first order with ≈ 1/α_s (plus the current-loop lag)
    and a 10 N·m load step is rejected as the design predicts."""
    d = current_loop(1, 0.0, 0.04)
    blocks = d["blocks"]
    for k in ("id_ref", "iq_ref", "ref", "speed"):
        del blocks[k]
    blocks.update({
        "wref": {"type": "sources.constant", "params": {"value": 20.0}},
        "TL": {"type": "sources.step", "params": {"t_step": 0.025, "final": 10.0}},
        "spd": {"type": "control.speed_pi",
                "params": {"Ts": "Ts_speed", "J": "J_m", "B": "B_ctrl", "alpha_s": "alpha_s",
                           "T_max": "T_max_ref"}},
        "t2i": {"type": "control.torque_to_current",
                "params": {**MACHINE, "i_max": "i_max_ref", "Ts": 62.5e-6}},
        "rotor": {"type": "mechanical.rotor", "params": {"J": "J_m", "B": 0.0}},
    })
    d["connections"] = [
        "wref.y -> spd.w_ref", "rotor.w_M -> spd.w_M, t2i.w_M, foc.w_M, pmsm.w_M",
        "spd.T_ref -> t2i.T_ref",
        "vdc.y -> t2i.v_dc, foc.v_dc, inv.v_dc", "t2i.i_dq_ref -> foc.i_dq_ref",
        "pmsm.i_ab -> foc.i_ab, inv.i_ab", "pmsm.theta_e -> foc.theta_e",
        "foc.v_ab_ref -> inv.v_ab_ref", "inv.v_ab -> pmsm.v_ab",
        "pmsm.T_e -> rotor.T_e", "TL.y -> rotor.T_L",
    ]
    d["log"] = {"interval": TS, "signals": ["rotor.w_M", "pmsm.T_e"]}
    res = blocksim.run(d)
    t, w = res.time, res["rotor.w_M"]
    k = int(np.argmax(w >= 0.632 * 20.0))
    t63 = t[k]
    assert abs(t63 * 150.0 - 1.0) < 0.15, t63
    assert np.max(w[t < 0.025]) < 20.0 * 1.05
    # superposition for an ideal torque loop: first-order step response plus the load
    # response −(T_L/J)·τ·e^{−α_s·τ}, τ = t − t_step (double pole at −α_s)
    tau = np.maximum(t - 0.025, 0.0)
    w_theory = 20.0 * (1 - np.exp(-150.0 * t)) - 10.0 / 0.018 * tau * np.exp(-150.0 * tau)
    # the current loop (≈ 0.7 ms) and the sampling delays make the drive lag the ideal
    # response a little: compare where the ideal response is slow
    late = t > 0.035
    assert np.max(np.abs(w - w_theory)[late]) < 0.1
    after = t > 0.025
    assert np.min(w[after]) == pytest.approx(np.min(w_theory[after]), abs=0.3)
    # torque = load + J·dω/dt of the ideal response (speed still recovering)
    tl = tau[-1]
    dw = -10.0 / 0.018 * np.exp(-150.0 * tl) * (1 - 150.0 * tl) + 20.0 * 150.0 * np.exp(
        -150.0 * t[-1])
    assert res["pmsm.T_e"][-1] == pytest.approx(10.0 + 0.018 * dw, abs=0.3)
