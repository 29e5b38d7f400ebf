"""thermal.pmsm_lptn: R and C from the thesis tables, geometry effects, steady state, drive."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

import blocksim
import blocksim.diagrams
from blocksim.blocks.thermal.losses import ALPHA_CU
from blocksim.blocks.thermal.pmsm_lptn import PMSMLPTN, PMSMThermalParams, pmsm_network, pmsm_rc

PARAMS = Path(blocksim.diagrams.__file__).resolve().parent / "params"
REF = PARAMS / "pmsm_thermal_ref.yaml"


def ref(**kw) -> PMSMThermalParams:
    return PMSMThermalParams(data=REF, **kw)


def test_reference_file_holds_the_thesis_tables():
    p = ref()
    # Table 2.4 (mm → m) and Table 2.5 (g/cm³ → kg/m³, J/g/K → J/kg/K)
    assert (p.g_ag, p.l_stk, p.D_so, p.D_si, p.D_ro, p.D_ri) == (
        0.7e-3, 0.120, 0.175, 0.123, 0.1216, 0.042)
    assert (p.h_slot, p.b_slot, p.w_pm, p.t_pm) == (14.2e-3, 4.3e-3, 14.0e-3, 4.1e-3)
    assert (p.lambda_cu, p.rho_cu, p.cp_cu) == (384, 8930, 385)
    assert (p.lambda_fe, p.rho_fe, p.cp_fe) == (50, 7900, 466)
    assert (p.lambda_ins, p.rho_ins, p.cp_ins) == (0.5, 1200, 1100)
    assert (p.lambda_pm, p.rho_pm, p.cp_pm) == (8, 7500, 450)
    assert (p.lambda_air, p.rho_air, p.cp_air) == (0.28, 1.0, 1000)
    assert p.T_coolant == 65


def test_two_nodes_by_hand():
    C, R = pmsm_rc(ref())
    # magnets: C = ρ·V·c_p (2.26), V = 16 magnets · 14 mm · 4.1 mm · 120 mm
    assert C["magnet"] == pytest.approx(7500 * 16 * 0.014 * 0.0041 * 0.120 * 450, rel=1e-12)
    # frame–coolant: half the 8 mm steel wall radially (2.24) + jacket convection
    r_so, r_fo = 0.0875, 0.0875 + 0.008
    r_frm = r_so + 0.004
    R_fc = (math.log(r_fo / r_frm) / (2 * math.pi * 0.12 * 50)
            + 1 / (1000 * 2 * math.pi * r_fo * 0.12))
    assert R[("stator_frame", "coolant")] == pytest.approx(R_fc, rel=1e-12)
    # air gap–tooth: half the air gap (2.27, h = Nu·λ/(2δ)) + half the 48 teeth (2.25)
    A_ag = 2 * math.pi * (0.0608 + 0.0615) / 2 * 0.12
    h = 2 * 0.28 / (2 * 0.7e-3)
    b_t = 2 * math.pi * (0.0615 + 0.0071) / 48 - 0.0043
    R_at = 0.5 / (A_ag * h) + 0.0071 / (50 * 48 * b_t * 0.12)
    assert R[("air_gap", "stator_tooth")] == pytest.approx(R_at, rel=1e-12)
    # air-gap air: C = ρ·c_p·π(r_si² − r_ro²)·l
    C_air = 1.0 * 1000 * math.pi * (0.0615**2 - 0.0608**2) * 0.12
    assert C["air_gap"] == pytest.approx(C_air, rel=1e-12)


def test_geometry_changes_act_as_the_formulas_say():
    C0, R0 = pmsm_rc(ref())
    # twice the stack: every path area doubles (R halves); every volume doubles except
    # the end-winding copper, which does not grow with the stack
    C2, R2 = pmsm_rc(ref(l_stk=0.24))
    for k in R0:
        assert R2[k] == pytest.approx(R0[k] / 2, rel=1e-12)
    for k in C0:
        if k != "winding":
            assert C2[k] == pytest.approx(2 * C0[k], rel=1e-12)
    p = ref()
    A = p.k_fill * p.h_slot * p.b_slot * p.Q_s
    V_ins = (1 - p.k_fill) * p.h_slot * p.b_slot * p.Q_s
    cu, ins = p.rho_cu * p.cp_cu, p.rho_ins * p.cp_ins
    assert C2["winding"] - C0["winding"] == pytest.approx((cu * A + ins * V_ins) * 0.12, rel=1e-12)
    # a better coolant jacket changes only the frame–coolant convection term
    Ch, Rh = pmsm_rc(ref(h_cool=2000))
    for k in R0:
        if k == ("stator_frame", "coolant"):
            d = 1 / (2 * math.pi * 0.0955 * 0.12)
            assert R0[k] - Rh[k] == pytest.approx(d / 1000 - d / 2000, rel=1e-12)
        else:
            assert Rh[k] == R0[k]
    # a thicker slot liner raises both winding resistances by Δt/(λ_ins·area)
    Cl, Rl = pmsm_rc(ref(t_liner=0.5e-3))
    side = 2 * 48 * 14.2e-3 * 0.12
    bottom = 48 * 4.3e-3 * 0.12
    assert Rl[("winding", "stator_tooth")] - R0[("winding", "stator_tooth")] == pytest.approx(
        0.2e-3 / 0.5 / side, rel=1e-9)
    assert Rl[("winding", "stator_yoke")] - R0[("winding", "stator_yoke")] == pytest.approx(
        0.2e-3 / 0.5 / bottom, rel=1e-9)


def test_steady_state_by_hand_with_copper_loss():
    p = ref()
    _, R = pmsm_rc(p)
    net = pmsm_network(p)
    P = 1500.0
    T_fr = 65 + P * R[("stator_frame", "coolant")]
    T_y = T_fr + P * R[("stator_yoke", "stator_frame")]
    R_wy, R_wt, R_ty = R[("winding", "stator_yoke")], R[("winding", "stator_tooth")], R[
        ("stator_tooth", "stator_yoke")]
    R_par = 1 / (1 / R_wy + 1 / (R_wt + R_ty))
    T_w = T_y + P * R_par
    T_t = T_y + P * R_wy / (R_wy + R_wt + R_ty) * R_ty  # share of P through the teeth
    T = net.steady_state([P, 0.0])
    assert T[net.index("winding")] == pytest.approx(T_w, rel=1e-9)
    assert T[net.index("stator_yoke")] == pytest.approx(T_y, rel=1e-9)
    for rotor in ("rotor_core", "magnet", "air_gap", "stator_tooth"):  # no heat into the rotor
        assert T[net.index(rotor)] == pytest.approx(T_t, rel=1e-9)


def test_seven_node_variant_and_iron_loss_split():
    p = ref(winding_node=False, k_fe_tooth=0.3)
    net = pmsm_network(p)
    assert net.free == ("rotor_core", "magnet", "air_gap", "stator_tooth", "stator_yoke",
                        "stator_frame") and net.fixed == ("coolant",)
    C7, R7 = pmsm_rc(p)
    C8, _ = pmsm_rc(ref())
    assert C7["stator_tooth"] == pytest.approx(C8["stator_tooth"] + C8["winding"], rel=1e-12)
    P_cu, P_fe = 800.0, 400.0
    T = net.steady_state([P_cu, P_fe])
    T_fr = 65 + (P_cu + P_fe) * R7[("stator_frame", "coolant")]
    T_y = T_fr + (P_cu + P_fe) * R7[("stator_yoke", "stator_frame")]
    T_t = T_y + (P_cu + 0.3 * P_fe) * R7[("stator_tooth", "stator_yoke")]
    np.testing.assert_allclose(T[[3, 4, 5]], [T_t, T_y, T_fr], rtol=1e-9)
    blk = PMSMLPTN("m", p)
    assert blk.selected_outputs()[0][1] == "stator_tooth"


def test_block_ports_initial_state_and_overrides():
    blk = PMSMLPTN("m", ref(Ts=1.0))
    assert [(q.name, q.width) for q in blk.input_ports()] == [("P_cu", 1), ("P_fe", 1)]
    assert [(q.name, q.width) for q in blk.output_ports()] == [("T", 7), ("T_w", 1)]
    assert blk.direct_feedthrough() == {"T": (), "T_w": ()}
    np.testing.assert_array_equal(blk.initial_dstates(), np.full(14, 65.0))
    assert ref(Q_s=36).Q_s == 36  # explicit value beats the file
    # the default tooth/yoke split is by steel mass
    net = pmsm_network(ref())
    C, _ = pmsm_rc(ref())
    share = net.E[net.index("stator_tooth"), 1]
    assert share == pytest.approx(C["stator_tooth"] / (C["stator_tooth"] + C["stator_yoke"]))


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"g_ag": 1.0e-3}, "air gap g_ag = 0.001 m but"),
        ({"Q_s": 120}, "leave no tooth"),
        ({"D_ro": 0.130}, "D_ri < D_ro < D_si < D_so"),
        ({"h_slot": 0.03}, "no yoke"),
        ({"n_pm": 40}, "do not fit"),
        ({"k_fill": 1.2}, "k_fill"),
        ({"h_cool": -5.0}, "h_cool"),
        ({"data": "missing.yaml"}, "does not exist"),
    ],
)
def test_bad_parameters_are_clear_errors(kw, message):
    with pytest.raises(ValidationError, match=message):
        PMSMThermalParams(**{"data": REF, **kw})


def test_missing_parameters_without_file():
    with pytest.raises(ValidationError, match="l_stk"):
        PMSMThermalParams(g_ag=0.7e-3)


def test_numba_kernels_equal_python(Runner, lptn_compiled, compare_compiled):
    for params in (ref(Ts=2.0), ref()):
        py = Runner(PMSMLPTN("m", params))
        nb = Runner(PMSMLPTN("m", params), lptn_compiled)
        u = np.array([900.0, 250.0])
        compare_compiled(py, nb, u, np.linspace(70.0, 90.0, 7))
        assert py.output(u)[7] == py.output(u)[4]  # T_w is the winding node


def test_drive_at_constant_torque_and_speed_reaches_the_network_steady_state():
    """Constant i_dq and w_M → copper loss (fed back from T_w) and iron loss → PMSM LPTN.

    At steady state T_w = T_c + r_cu·P_cu(T_w) + r_fe·P_fe with P_cu = k·(1 + α(T_w − 20)),
    r_cu, r_fe the network's steady-state gains: T_w follows in closed form.
    """
    i_dq = [-60.0, 150.0]
    w_M = 400.0
    R_s = 0.0267  # at 20 degC
    th = ref()
    diagram = {
        "blocksim": 1,
        "blocks": {
            "i": {"type": "sources.constant", "params": {"value": i_dq}},
            "w": {"type": "sources.constant", "params": {"value": w_M}},
            "cu": {"type": "thermal.copper_loss", "params": {"R_s": R_s}},
            "fe": {"type": "thermal.iron_loss", "params": {
                "p": 4, "k_h": 0.017, "k_c": 5.3e-5, "f_base": 217.8,
                "map": str(PARAMS / "iron_loss_map_ref.csv")}},
            "motor": {"type": "thermal.pmsm_lptn", "params": {"data": str(REF), "Ts": 10.0}},
        },
        "connections": ["i.y -> cu.i_dq", "i.y -> fe.i_dq", "w.y -> fe.w_M",
                        "cu.P_cu -> motor.P_cu", "fe.P_fe -> motor.P_fe",
                        "motor.T_w -> cu.T_wind"],
        "solver": {"method": "rk4", "step": 10.0, "t_end": 15000.0},
        "log": {"interval": 100.0, "signals": ["motor.T_w", "cu.P_cu", "fe.P_fe"]},
    }
    res = blocksim.run(diagram)
    net = pmsm_network(th)
    iw = net.index("winding")
    r_cu = net.steady_state([1.0, 0.0])[iw] - 65.0
    r_fe = net.steady_state([0.0, 1.0])[iw] - 65.0
    k = 1.5 * (i_dq[0] ** 2 + i_dq[1] ** 2) * R_s
    P_fe = res["fe.P_fe"][-1]
    T_w = (65.0 + r_cu * k * (1 - 20 * ALPHA_CU) + r_fe * P_fe) / (1 - r_cu * k * ALPHA_CU)
    assert res["motor.T_w"][0] == 65.0
    assert res["motor.T_w"][-1] == pytest.approx(T_w, rel=1e-9)
    assert res["cu.P_cu"][-1] == pytest.approx(k * (1 + ALPHA_CU * (T_w - 20)), rel=1e-9)
    assert T_w - 65.0 > 20.0  # it did heat up


def test_coolant_temperature_as_an_input(Runner):
    blk = PMSMLPTN("m", ref(coolant_input=True))
    assert [q.name for q in blk.input_ports()] == ["P_cu", "P_fe", "T_cool"]
    run = Runner(blk)
    net = blk.network()
    T_ss = net.steady_state([900.0, 200.0], [40.0])
    # rounding: the air-gap node has |A| ≈ 1800 1/s, so 1e-8 K/s is ~1e-16 relative
    assert np.max(np.abs(run.derivative(T_ss, [900.0, 200.0, 40.0]))) < 1e-8
    np.testing.assert_allclose(T_ss, net.steady_state([900.0, 200.0]) - 25.0, rtol=1e-12)


def test_pmsm_network_is_stiff_exact_form_at_1s_is_exact(Runner):
    net = pmsm_network(ref())
    tc = net.time_constants()
    assert tc[0] > 300.0 and tc[-1] < 1e-3  # minutes vs the 0.03 J/K air-gap node
    u = np.array([1000.0, 300.0])
    x = np.full(net.n, 65.0)
    for _ in range(20):
        x = x + 1.0 * net.derivative(x, u)
    assert np.max(np.abs(x)) > 1e6  # explicit Euler at 1 s diverges
    run = Runner(PMSMLPTN("m", ref(Ts=1.0)))
    lam, V = np.linalg.eig(net.A)
    T_ss = net.steady_state(u)
    c = np.linalg.solve(V, np.full(net.n, 65.0) - T_ss)
    for _ in range(600):
        run.update(u)
    exact = T_ss + (V @ (c * np.exp(lam * 600.0))).real
    np.testing.assert_allclose(run.output(u)[:7], exact, rtol=1e-9)
