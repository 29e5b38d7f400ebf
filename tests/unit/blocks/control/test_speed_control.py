"""control.speed_pi on an ideal torque loop and the rigid rotor J·dω/dt + B·ω = T − T_L.

The rotor is integrated exactly over each sample period (the torque is held: ZOH).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from blocksim.blocks.control.speed_control import SpeedPI, speed_pi_output, speed_pi_update

J, ALPHA_S, TS = 0.018, 150.0, 62.5e-6
TABLE_2_3_SPEED = {"kp": 1.316, "Ra": 0.175, "ki": 197.43}


def make(**kw) -> SpeedPI:
    params = dict(Ts=TS, J=J, B=0.0, alpha_s=ALPHA_S, T_max=190.0)
    params.update(kw)
    return SpeedPI("speed", SpeedPI.Params(**params))


def simulate(blk, w_ref, T_L, t_end, J_plant=J, B_plant=0.0):
    p = blk.record()
    z = blk.initial_dstates()
    y = np.zeros(1)
    n = int(round(t_end / p.Ts))
    w = 0.0
    ws, Ts_ = np.zeros(n), np.zeros(n)
    for k in range(n):
        t = k * p.Ts
        u = np.array([w_ref(t), w])
        speed_pi_output(t, None, z, u, p, y)
        speed_pi_update(t, None, z, u, p)
        ws[k], Ts_[k] = w, y[0]
        a = B_plant / J_plant
        drive = y[0] - T_L(t)
        if a > 0:
            w = w * math.exp(-a * p.Ts) + drive / B_plant * (1 - math.exp(-a * p.Ts))
        else:
            w += p.Ts * drive / J_plant
    return np.arange(n) * p.Ts, ws, Ts_


def test_gains():
    p = make().record()
    assert (p.kp, p.Ra, p.ki) == pytest.approx((ALPHA_S * J, ALPHA_S * J, ALPHA_S**2 * J))
    p = make(B=0.5).record()
    assert p.Ra == pytest.approx(ALPHA_S * J - 0.5) and p.ki == pytest.approx(ALPHA_S**2 * J)


def test_table_2_3_speed_gains_imply_another_inertia_and_damping():
    """kp = α·J → J = 1.316/150 = 8.77e-3 kg·m² (Table 2.1: 0.018); Ra = α·J − B → B =
    1.141 N·m·s/rad (the thesis: B = 0); ki = α·(B + Ra) = α·kp = 197.4 is consistent."""
    kp, Ra, ki = TABLE_2_3_SPEED.values()
    J_implied = kp / ALPHA_S
    B_implied = kp - Ra
    assert J_implied == pytest.approx(8.773e-3, rel=1e-3)
    assert B_implied == pytest.approx(1.141, rel=1e-3)
    assert ALPHA_S * (B_implied + Ra) == pytest.approx(ki, abs=0.05)
    p = make(J=J_implied, B=B_implied).record()
    assert (p.kp, p.Ra, p.ki) == pytest.approx((kp, Ra, ki), abs=0.05)


def test_speed_step_is_first_order_with_bandwidth_alpha_s():
    t, w, T = simulate(make(), lambda t: 10.0, lambda t: 0.0, 0.06)  # unsaturated: 27 N·m
    assert np.max(np.abs(T)) < 190.0
    k = int(np.argmax(w >= 6.32))
    t63 = t[k - 1] + (6.32 - w[k - 1]) / (w[k] - w[k - 1]) * (t[k] - t[k - 1])
    assert t63 == pytest.approx(1.0 / ALPHA_S, rel=0.02)
    assert w[-1] == pytest.approx(10.0, rel=1e-3) and np.max(w) < 10.0 + 1e-6


def test_load_step_rejected_with_zero_steady_state_error():
    t, w, T = simulate(make(), lambda t: 100.0, lambda t: 50.0 if t > 0.05 else 0.0, 0.15)
    assert w[-1] == pytest.approx(100.0, abs=1e-3)
    assert T[-1] == pytest.approx(50.0, abs=1e-3)


def test_torque_limit_and_anti_windup():
    """A large step saturates the torque: the speed ramps at T_max/J and reaches the
    reference without windup overshoot (< 1 % of the step)."""
    t, w, T = simulate(make(T_max=20.0), lambda t: 200.0, lambda t: 0.0, 0.4)
    assert np.max(np.abs(T)) <= 20.0
    ramp = (t > 0.01) & (t < 0.1)
    assert np.allclose(np.diff(w[ramp]) / TS, 20.0 / J, rtol=1e-9)
    assert np.max(w) < 202.0 and w[-1] == pytest.approx(200.0, abs=0.01)


def test_bad_parameters():
    with pytest.raises(ValidationError, match="J"):
        make(J=0.0)
    with pytest.raises(ValidationError, match="T_max"):
        make(T_max=-1.0)


def test_numba_kernels_equal_python(njit_tree):
    p = make(T_max=50.0).record()
    out_c, upd_c = njit_tree(speed_pi_output), njit_tree(speed_pi_update)
    for u, z0 in ((np.array([100.0, 20.0]), 3.0), (np.array([-500.0, 20.0]), -1.0),
                  (np.array([1.0, 0.9]), 0.2)):
        z1, z2 = np.array([z0]), np.array([z0])
        y1, y2 = np.zeros(1), np.zeros(1)
        speed_pi_output(0.0, None, z1, u, p, y1)
        out_c(0.0, np.zeros(0), z2, u, p, y2)
        speed_pi_update(0.0, None, z1, u, p)
        upd_c(0.0, np.zeros(0), z2, u, p)
        np.testing.assert_allclose(y1, y2, rtol=1e-14)
        np.testing.assert_allclose(z1, z2, rtol=1e-14)
