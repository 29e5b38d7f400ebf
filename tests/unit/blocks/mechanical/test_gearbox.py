"""mechanical.gearbox: power balance in both directions of power flow; eqs 2.19-2.21."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

import blocksim
from blocksim.blocks.mechanical.gearbox import (
    Gearbox,
    gearbox_output,
    reflected_inertia,
    total_inertia,
)

K_G = 14.0
MAP = dict(map_w=[0.0, 500.0, 1000.0], map_T=[0.0, 100.0, 200.0],
           map_loss=[[0.5, 1.5, 2.5], [1.0, 2.0, 3.0], [1.5, 2.5, 4.0]])


def make(**kw) -> Gearbox:
    params = dict(k_g=K_G)
    params.update(kw)
    return Gearbox("gear", Gearbox.Params(**params))


def out(blk, w_M, T_w):
    y = np.zeros(3)
    gearbox_output(0.0, None, None, np.array([w_M, T_w]), blk.record(), y)
    return y


CASES = [  # (w_M, T_w): motoring forward, braking forward, motoring reverse, braking reverse
    (800.0, 1400.0), (800.0, -1400.0), (-800.0, -1400.0), (-800.0, 1400.0),
]
LOSSES = [dict(loss="none"), dict(loss="constant", T_c=2.0),
          dict(loss="proportional", eta=0.95), dict(loss="map", **MAP)]


@pytest.mark.parametrize("loss", LOSSES, ids=lambda d: d["loss"])
@pytest.mark.parametrize("w_M, T_w", CASES)
def test_power_balance_both_directions(loss, w_M, T_w):
    """Power in (from whichever side drives) = power out + loss, loss ≥ 0."""
    T_L, w_w, P_loss = out(make(**loss), w_M, T_w)
    assert w_w == pytest.approx(w_M / K_G)
    P_motor = T_L * w_M  # > 0: the motor gives power to the gearbox
    P_wheel = T_w * w_w  # > 0: the gearbox gives power to the wheel
    assert P_motor - P_wheel == pytest.approx(P_loss, rel=1e-12, abs=1e-9)
    assert P_loss >= 0.0
    if loss["loss"] != "none":
        assert P_loss > 0.0
    if P_wheel > 0:  # motoring: the motor supplies more than the wheel receives
        assert P_motor >= P_wheel
    else:  # regeneration: the motor receives less than the wheel gives
        assert -P_motor <= -P_wheel


def test_proportional_loss_is_an_efficiency_both_ways():
    blk = make(loss="proportional", eta=0.9)
    T_L, w_w, _ = out(blk, 500.0, 700.0)  # motoring
    assert 700.0 * w_w == pytest.approx(0.9 * T_L * 500.0, rel=1e-12)
    T_L, w_w, _ = out(blk, 500.0, -700.0)  # regeneration
    assert -T_L * 500.0 == pytest.approx(0.9 * 700.0 * w_w, rel=1e-12)


def test_eq_2_21_ideal_and_constant_loss():
    assert out(make(), 100.0, 280.0)[0] == pytest.approx(20.0)
    assert out(make(loss="constant", T_c=1.5), 100.0, 280.0)[0] == pytest.approx(21.5)
    assert out(make(loss="constant", T_c=1.5), -100.0, -280.0)[0] == pytest.approx(-21.5)


def test_map_loss_is_interpolated_and_smoothed_at_standstill():
    blk = make(loss="map", **MAP)
    # |w| = 250 rad/s, |T_w/k_g| = 50 N·m: bilinear in 0.5, 1.5 (w = 0), 1.0, 2.0 → 1.25
    assert out(blk, 250.0, 50.0 * K_G)[0] - 50.0 == pytest.approx(1.25)
    T_L, _, P = out(blk, 0.05, 50.0 * K_G)  # below w_eps = 0.1 rad/s: half the loss
    assert T_L - 50.0 == pytest.approx(0.5 * (1.0 + 0.05 / 500.0 * 0.5), rel=1e-12)
    assert out(blk, 0.0, 50.0 * K_G)[2] == 0.0


@pytest.mark.parametrize("bad, msg", [
    (dict(loss="constant"), "T_c"),
    (dict(loss="proportional", eta=1.2), "eta"),
    (dict(loss="proportional"), "eta"),
    (dict(loss="map", map_w=[0.0, 1.0], map_T=[0.0, 1.0], map_loss=[[0, 1, 2], [1, 2, 3]]),
     r"shape \(2, 3\) but the axes give \(2, 2\)"),
    (dict(loss="map", map_w=[0.0, 0.0], map_T=[0.0, 1.0], map_loss=[[0, 1], [1, 2]]),
     "strictly increasing"),
    (dict(loss="map", map_w=[0.0, 1.0], map_T=[0.0, 1.0], map_loss=[[0, -1], [1, 2]]),
     "non-negative"),
    (dict(k_g=0.0), "k_g"),
])
def test_bad_parameters(bad, msg):
    with pytest.raises(ValidationError, match=msg):
        make(**bad)


def test_reflected_inertia_eqs_2_19_2_20():
    """Two stages 3.5 × 4 = 14: J'_g = J1 + (J2 + J3)/k1² + J4/(k1·k2)², J'_w = J_w/k_g²."""
    J = [1e-3, 4e-3, 2e-3, 3e-2]
    r = reflected_inertia(J, [3.5, 4.0], J_w=2.673, k_g=14.0)
    assert r.J_g == pytest.approx(1e-3 + 6e-3 / 3.5**2 + 3e-2 / 14.0**2, rel=1e-14)
    assert r.J_w == pytest.approx(2.673 / 196.0, rel=1e-14)
    assert total_inertia(0.018, J, [3.5, 4.0], 2.673, 14.0) == pytest.approx(
        0.018 + r.J_g + r.J_w, rel=1e-14)
    single = reflected_inertia([], [], J_w=2.673, k_g=14.0)
    assert single.J_g == 0.0 and single.J_w == pytest.approx(2.673 / 196.0)
    # one stage: J1 + J2/k²
    assert reflected_inertia([1e-3, 5e-2], [14.0], 0.0, 14.0).J_g == pytest.approx(
        1e-3 + 5e-2 / 196.0)


def test_reflected_inertia_is_kinetic_energy_invariant():
    """½·J'·ω_M² equals the sum of ½·J_i·ω_i² over the shafts (the definition of 2.19)."""
    J, k = [2e-3, 3e-3, 1e-3, 4e-2, 2e-2, 6e-2], [2.0, 3.0, 2.5]
    w_M = 700.0
    speeds = [w_M, w_M / 2, w_M / 2, w_M / 6, w_M / 6, w_M / 15]
    E = sum(0.5 * j * w**2 for j, w in zip(J, speeds, strict=True)) + 0.5 * 2.0 * (w_M / 15)**2
    r = reflected_inertia(J, k, J_w=2.0, k_g=15.0)
    assert 0.5 * (r.J_g + r.J_w) * w_M**2 == pytest.approx(E, rel=1e-13)


def test_reflected_inertia_errors():
    with pytest.raises(ValueError, match="multiply to 12"):
        reflected_inertia([1, 1, 1, 1], [3.0, 4.0], 0.0, 14.0)
    with pytest.raises(ValueError, match="need 4 gear inertias"):
        reflected_inertia([1, 1, 1], [3.5, 4.0], 0.0, 14.0)


@pytest.mark.parametrize("loss", LOSSES, ids=lambda d: d["loss"])
def test_numba_kernel_equals_python(njit_tree, loss):
    blk = make(**loss)
    p = blk.record()
    comp = njit_tree(gearbox_output)
    for w_M, T_w in CASES + [(0.03, 500.0), (0.0, 0.0)]:
        u = np.array([w_M, T_w])
        y1, y2 = np.zeros(3), np.zeros(3)
        gearbox_output(0.0, None, None, u, p, y1)
        comp(0.0, np.zeros(0), np.zeros(0), u, p, y2)
        np.testing.assert_allclose(y1, y2, rtol=1e-14, atol=0)


def test_diagram_rotor_with_lossy_gearbox_energy_balance():
    """Rotor + gearbox + constant wheel load: ∫(T_e·ω) = ΔE_kin + ∫(T_w·ω_w) + ∫P_loss."""
    J, T_e, T_w = 0.05, 30.0, 140.0
    res = blocksim.run({
        "blocksim": 1,
        "blocks": {
            "Te": {"type": "sources.constant", "params": {"value": T_e}},
            "Tw": {"type": "sources.constant", "params": {"value": T_w}},
            "rotor": {"type": "mechanical.rotor", "params": {"J": J, "B": 0.0, "w0": 50.0}},
            "gear": {"type": "mechanical.gearbox",
                     "params": {"k_g": K_G, "loss": "proportional", "eta": 0.96}},
        },
        "connections": ["Te.y -> rotor.T_e", "Tw.y -> gear.T_w", "rotor.w_M -> gear.w_M",
                        "gear.T_L -> rotor.T_L"],
        "solver": {"method": "rk4", "step": 1e-4, "t_end": 1.0},
    })
    t, w = res.time, res["rotor.w_M"]
    # motoring: T_L = T_w/(k_g·η) constant → uniform acceleration
    a = (T_e - T_w / (K_G * 0.96)) / J
    np.testing.assert_allclose(w, 50.0 + a * t, rtol=1e-10)
    P_in = np.trapezoid(T_e * w, t)
    P_out = np.trapezoid(T_w * res["gear.w_w"], t)
    E_loss = np.trapezoid(res["gear.P_loss"], t)
    dE = 0.5 * J * (w[-1] ** 2 - w[0] ** 2)
    assert P_in == pytest.approx(dE + P_out + E_loss, rel=1e-9)
