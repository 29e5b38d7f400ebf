"""vehicle.motor_simple: P_elec = P_mech + P_loss both ways, capability limit, torque lag."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

import blocksim
from blocksim.blocks.control.mtpa import capability_from_params
from blocksim.blocks.vehicle.capability_table import capability_torque
from blocksim.blocks.vehicle.powertrain import (
    MotorSimple,
    motor_simple_derivative,
    motor_simple_output,
    wheel_inertia,
)
from blocksim.model import load_parameters

PARAMS = Path(__file__).parents[4] / "diagrams" / "params"
MACHINE = PARAMS / "machine_ref.yaml"
K_G = 7.0
BASE = dict(machine=MACHINE, v_dc=360.0, k_g=K_G, tau=0.005)


def make(**kw) -> MotorSimple:
    p = dict(BASE)
    p.update(kw)
    if "map_file" not in p:
        p.setdefault("eta_m", 0.92)
    return MotorSimple("m", MotorSimple.Params(**p))


def write_map(path: Path, w: list[float], T: list[float], table: np.ndarray) -> Path:
    rows = ["w\\T," + ",".join(f"{x:g}" for x in T)]
    rows += [f"{wi:g}," + ",".join(f"{v:.17g}" for v in row) for wi, row in zip(w, table,
                                                                               strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.fixture(scope="module")
def maps(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("maps")
    w = [0.0, 300.0, 600.0, 1300.0]
    T = [0.0, 100.0, 200.0]
    eta = np.array([[0.80, 0.85, 0.82], [0.88, 0.94, 0.92], [0.86, 0.95, 0.93],
                    [0.84, 0.90, 0.88]])
    loss = np.array([[0.0, 900.0, 3500.0], [400.0, 1500.0, 4200.0], [900.0, 2200.0, 5000.0],
                     [2000.0, 3500.0, 6500.0]])
    Ts = [-200.0, 0.0, 200.0]  # four-quadrant loss map: generating cheaper than motoring
    loss4 = np.array([[3000.0, 0.0, 3500.0], [3500.0, 400.0, 4200.0], [4000.0, 900.0, 5000.0],
                      [5500.0, 2000.0, 6500.0]])
    return {"efficiency_map": write_map(d / "eta.csv", w, T, eta),
            "loss_map": write_map(d / "loss.csv", w, T, loss),
            "loss4": write_map(d / "loss4.csv", w, Ts, loss4)}


@pytest.fixture(scope="module")
def records(maps) -> dict[str, object]:
    base = make(eta_g=0.96, B=0.01).record()
    return {
        "constant": base,
        "efficiency_map": make(eta_g=0.96, B=0.01, electric="efficiency_map",
                               map_file=maps["efficiency_map"]).record(),
        "loss_map": make(eta_g=0.96, B=0.01, electric="loss_map",
                         map_file=maps["loss_map"]).record(),
        "loss4": make(eta_g=0.96, B=0.01, electric="loss_map", map_file=maps["loss4"]).record(),
        "ideal": make(eta_g=1.0, B=0.0, eta_m=1.0).record(),
    }


def out(p, T_e, w_w, T_ref=0.0):
    y = np.zeros(5)
    motor_simple_output(0.0, np.array([T_e]), None, np.array([T_ref, w_w]), p, y)
    return y


@settings(max_examples=300, deadline=None)
@given(kind=st.sampled_from(["constant", "efficiency_map", "loss_map", "loss4", "ideal"]),
       T_e=st.floats(-250.0, 250.0), w_w=st.floats(-200.0, 200.0))
def test_power_balance_all_quadrants_property(records, kind, T_e, w_w):
    """P_elec = T_w·ω_w + P_loss exactly, P_loss ≥ 0, |T_e| ≤ T_max(ω_M), in all four
    quadrants (motoring, regenerating, reversing) and every loss model."""
    p = records[kind]
    T_w, T_out, w_M, P_elec, P_loss = out(p, T_e, w_w)
    assert w_M == K_G * w_w
    P_mech = T_w * w_w
    scale = abs(T_out * w_M) + abs(P_loss) + 1.0
    assert P_elec == pytest.approx(P_mech + P_loss, rel=0, abs=1e-12 * scale)
    assert P_loss >= -1e-12 * scale
    cap = capability_torque(p.cap_w, p.cap_T, w_M)
    assert abs(T_out) <= cap and T_out == min(max(T_e, -cap), cap)
    if kind == "ideal":
        assert P_loss == 0.0 and T_w == K_G * T_out


@pytest.mark.parametrize("w_w, T_e", [(60.0, 120.0), (60.0, -120.0), (-60.0, -120.0),
                                      (-60.0, 120.0)])
def test_efficiencies_both_power_flow_directions(records, w_w, T_e):
    """Motoring the wheel gets η_g of the shaft power and the motor draws P_m/η_m;
    regenerating the shaft gets η_g of the wheel power and the battery η_m of P_m."""
    p = make(eta_g=0.96).record()  # B = 0
    T_w, _, w_M, P_elec, P_loss = out(p, T_e, w_w)
    P_m, P_wheel = T_e * w_M, T_w * w_w
    if P_m > 0:
        assert P_wheel == pytest.approx(0.96 * P_m, rel=1e-14)
        assert P_elec == pytest.approx(P_m / 0.92, rel=1e-14)
    else:
        assert P_m == pytest.approx(0.96 * P_wheel, rel=1e-14)
        assert P_elec == pytest.approx(0.92 * P_m, rel=1e-14)
        assert T_w == pytest.approx(K_G * T_e / 0.96, rel=1e-14)
    assert P_loss == pytest.approx(P_elec - P_wheel, rel=1e-13)


def test_maps_are_interpolated_and_mirrored(maps):
    def ideal_gear(kind, file):  # B = 0, η_g = 1
        return make(electric=kind, map_file=maps[file]).record()

    p = ideal_gear("loss_map", "loss_map")  # |ω_M| = |T| = 150: mean of 900, 3500, 1500, 4200
    _, _, _, P_elec, P_loss = out(p, -150.0, -150.0 / K_G)
    assert P_elec - (-150.0 * -150.0) == pytest.approx(2525.0, rel=1e-12)
    q = ideal_gear("loss_map", "loss4")  # signed torque axis
    gen = out(q, -100.0, 300.0 / K_G)
    mot = out(q, 100.0, 300.0 / K_G)
    assert gen[3] - (-100.0 * 300.0) == pytest.approx(0.5 * (3500.0 + 400.0), rel=1e-12)
    assert mot[3] - 100.0 * 300.0 == pytest.approx(0.5 * (400.0 + 4200.0), rel=1e-12)
    e = ideal_gear("efficiency_map", "efficiency_map")
    _, _, _, P_elec, _ = out(e, 100.0, 300.0 / K_G)
    assert P_elec == pytest.approx(100.0 * 300.0 / 0.94, rel=1e-12)


def test_capability_limit_is_the_machine_curve(records):
    p = records["ideal"]
    for rpm in (1000.0, 4000.0, 8000.0):
        w_M = rpm * math.pi / 30.0
        T_max = capability_from_params(load_parameters(MACHINE), 360.0, [rpm],
                                       margin=0.95)["T_max"][0]
        assert out(p, 1e4, w_M / K_G)[1] == pytest.approx(T_max, rel=1e-3)
        assert out(p, -1e4, w_M / K_G)[1] == pytest.approx(-T_max, rel=1e-3)
        dx = np.zeros(1)
        motor_simple_derivative(0.0, np.array([0.0]), None, np.array([1e4, w_M / K_G]), p, dx)
        assert dx[0] == pytest.approx(T_max / p.tau, rel=1e-3)


def test_standstill_no_loss_sign_jump(records):
    """Below ω_ε the gear-loss sign is smoothed linearly: no jump through ω = 0."""
    p = make(eta_g=0.96, eta_m=1.0).record()  # B = 0
    T_w = [out(p, 100.0, w / K_G)[0] for w in (-0.2, -0.05, 0.0, 0.05, 0.2)]
    assert T_w[2] == K_G * 100.0
    assert T_w[1] == pytest.approx(K_G * 100.0 * (1.0 + 0.5 * (1 / 0.96 - 1)), rel=1e-12)
    assert T_w[3] == pytest.approx(K_G * 100.0 * (1.0 - 0.5 * (1 - 0.96)), rel=1e-12)
    assert T_w[0] == pytest.approx(K_G * 100.0 / 0.96, rel=1e-12)
    assert T_w[4] == pytest.approx(K_G * 100.0 * 0.96, rel=1e-12)


def test_numba_kernels_equal_python(njit_tree, records):
    comp_o = njit_tree(motor_simple_output)
    comp_d = njit_tree(motor_simple_derivative)
    rng = np.random.default_rng(7)
    for p in records.values():
        for T_e, T_ref, w_w in rng.uniform([-260, -400, -200], [260, 400, 200], (200, 3)):
            x, u = np.array([T_e]), np.array([T_ref, w_w])
            y1, y2, d1, d2 = np.zeros(5), np.zeros(5), np.zeros(1), np.zeros(1)
            motor_simple_output(0.0, x, None, u, p, y1)
            comp_o(0.0, x, np.zeros(0), u, p, y2)
            motor_simple_derivative(0.0, x, None, u, p, d1)
            comp_d(0.0, x, np.zeros(0), u, p, d2)
            np.testing.assert_array_equal(y1, y2)
            np.testing.assert_array_equal(d1, d2)


def test_first_order_response_in_a_diagram():
    """A torque step at constant wheel speed: T_e = T_ref·(1 − e^(−t/τ)), T_e0 = 0."""
    res = blocksim.run({
        "blocksim": 1,
        "blocks": {
            "T": {"type": "sources.step", "params": {"t_step": 0.0, "final": 80.0}},
            "w": {"type": "sources.constant", "params": {"value": 30.0}},
            "m": {"type": "vehicle.motor_simple", "params": {
                "machine": str(MACHINE), "v_dc": 360.0, "k_g": K_G, "tau": 0.005,
                "eta_m": 0.9}},
        },
        "connections": ["T.y -> m.T_ref", "w.y -> m.w_w"],
        "solver": {"method": "rk4", "step": 2.5e-4, "t_end": 0.03},
    }, backend="python")
    t = res.time
    np.testing.assert_allclose(res["m.T_e"], 80.0 * (1 - np.exp(-t / 0.005)), rtol=0,
                               atol=80.0 * 2e-6)
    np.testing.assert_allclose(res["m.w_M"], 210.0)


def test_wheel_inertia_eq_3_7():
    assert wheel_inertia(2.673, 0.018, 7.0) == pytest.approx(2.673 + 0.018 * 49.0)
    assert wheel_inertia(2.673, 0.018, 14.0, J_g=0.002) == pytest.approx(
        2.673 + 0.020 * 196.0)


def test_bad_parameters(tmp_path, maps):
    with pytest.raises(ValidationError, match="needs eta_m"):
        MotorSimple.Params(**BASE)
    with pytest.raises(ValidationError, match="needs map_file"):
        MotorSimple.Params(**BASE, electric="loss_map")
    with pytest.raises(ValidationError, match="eta_m is used only"):
        MotorSimple.Params(**BASE, electric="loss_map", map_file=maps["loss_map"], eta_m=0.9)
    with pytest.raises(ValidationError, match="efficiencies must be in"):
        MotorSimple.Params(**BASE, electric="efficiency_map", map_file=maps["loss_map"])
    neg = write_map(tmp_path / "neg.csv", [0.0, 1.0], [0.0, 1.0], np.array([[0, -1], [1, 2]]))
    with pytest.raises(ValidationError, match="losses must be >= 0"):
        MotorSimple.Params(**BASE, electric="loss_map", map_file=neg)
    dup = write_map(tmp_path / "dup.csv", [0.0, 0.0], [0.0, 1.0], np.array([[0, 1], [1, 2]]))
    with pytest.raises(ValidationError, match="strictly increasing"):
        MotorSimple.Params(**BASE, electric="loss_map", map_file=dup)
    with pytest.raises(ValidationError, match="does not exist"):
        MotorSimple.Params(**BASE, electric="loss_map", map_file=tmp_path / "none.csv")
    for bad, msg in ((dict(tau=0.0), "tau"), (dict(eta_g=1.1), "eta_g"),
                     (dict(k_g=-7.0), "k_g"), (dict(eta_m=0.0), "eta_m")):
        with pytest.raises(ValidationError, match=msg):
            make(**bad)
