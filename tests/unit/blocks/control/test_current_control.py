"""control.foc_current: gains (Table 2.3), step response, timing/angle advance, anti-windup.

The plant is a constant-parameter PMSM in dq at locked speed, integrated here by RK4 with
20 sub-steps per PWM period; the voltage the controller outputs at a hit is held constant
in the stationary (αβ) frame until the next hit, as the average inverter does.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from blocksim.blocks.control.current_control import (
    FocCurrent,
    active_damping_gains,
    foc_law,
    foc_output,
    foc_update,
)

# Table 2.1 (no-load) and Table 2.3 (published gains)
P, R_S, PSI_F, L_D, L_Q = 4, 0.0267, 0.064, 0.46e-3, 1.3e-3
ALPHA = 1500.0
TABLE_2_3 = {"kp_d": 0.6843, "kp_q": 1.881, "Ra_d": 0.6576, "Ra_q": 1.8543,
             "ki_d": 1026.0, "ki_q": 2821.0}


def make(**kw) -> FocCurrent:
    params = dict(f_sw=16e3, p=P, R_s=R_S, L_d=L_D, L_q=L_Q, psi_f=PSI_F, alpha_c=ALPHA)
    params.update(kw)
    return FocCurrent("foc", FocCurrent.Params(**params))


def simulate(blk: FocCurrent, ref, t_end: float, rpm: float = 0.0, v_dc: float = 360.0,
             n_sub: int = 20, plant=(R_S, L_D, L_Q, PSI_F)):
    """Closed loop; returns hit times, sampled i_dq (at the hits), integrator states."""
    R, Ld, Lq, psi = plant
    p = blk.record()
    z = blk.initial_dstates()
    Ts, h = p.Ts, p.Ts / n_sub
    w_M = rpm * 2 * math.pi / 60
    w_e = P * w_M
    i = np.zeros(2)
    th = 0.3
    y = np.zeros(2)

    def f(th, i, v):
        c, s = math.cos(th), math.sin(th)
        vd, vq = c * v[0] + s * v[1], -s * v[0] + c * v[1]
        return np.array([(vd - R * i[0] + w_e * Lq * i[1]) / Ld,
                         (vq - R * i[1] - w_e * (Ld * i[0] + psi)) / Lq])

    n = int(round(t_end / Ts))
    ts, isamp, integ = np.zeros(n), np.zeros((n, 2)), np.zeros((n, 2))
    for k in range(n):
        t = k * Ts
        c, s = math.cos(th), math.sin(th)
        u = np.array([*ref(t), c * i[0] - s * i[1], s * i[0] + c * i[1], th, w_M, v_dc])
        ts[k], isamp[k], integ[k] = t, i, z[:2]
        foc_output(t, None, z, u, p, y)
        v = y.copy()
        foc_update(t, None, z, u, p)
        for _ in range(n_sub):
            k1 = f(th, i, v)
            k2 = f(th + w_e * h / 2, i + h / 2 * k1, v)
            k3 = f(th + w_e * h / 2, i + h / 2 * k2, v)
            k4 = f(th + w_e * h, i + h * k3, v)
            i = i + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            th += w_e * h
    return ts, isamp, integ


def t_63(ts, x, final):
    k = int(np.argmax(x >= 0.632 * final))
    return ts[k - 1] + (0.632 * final - x[k - 1]) / (x[k] - x[k - 1]) * (ts[k] - ts[k - 1])


# --------------------------------------------------------------------------------------
# gains
# --------------------------------------------------------------------------------------
def test_gains_follow_eqs_2_16_to_2_18():
    gd, gq = make().gains()
    assert gd.kp == pytest.approx(ALPHA * L_D) and gq.kp == pytest.approx(ALPHA * L_Q)
    assert gd.Ra == pytest.approx(ALPHA * L_D - R_S) and gq.Ra == pytest.approx(ALPHA * L_Q - R_S)
    assert gd.ki == pytest.approx(ALPHA**2 * L_D) and gq.ki == pytest.approx(ALPHA**2 * L_Q)


def test_table_2_3_reproduced_with_L_from_the_published_kp():
    """L_d = 0.6843/1500 = 0.4562 mH and L_q = 1.881/1500 = 1.254 mH (not Table 2.1's
    0.46 / 1.3 mH) reproduce every current gain of Table 2.3 to its printed digits."""
    L_d, L_q = TABLE_2_3["kp_d"] / ALPHA, TABLE_2_3["kp_q"] / ALPHA
    gd, gq = make(L_d=L_d, L_q=L_q).gains()
    got = {"kp_d": gd.kp, "kp_q": gq.kp, "Ra_d": gd.Ra, "Ra_q": gq.Ra, "ki_d": gd.ki,
           "ki_q": gq.ki}
    for name, published in TABLE_2_3.items():
        # printed with 4-5 significant digits; integral gains printed as integers
        tol = 1.0 if name.startswith("ki") else 0.5e-4
        assert abs(got[name] - published) <= tol, (name, got[name], published)


def test_table_2_1_inductances_do_not_give_table_2_3():
    """Documented discrepancy: 1500·0.46 mH = 0.69 (table 0.6843), 1500·1.3 mH = 1.95
    (table 1.881)."""
    gd, gq = make().gains()
    assert gd.kp / TABLE_2_3["kp_d"] - 1 == pytest.approx(0.00833, abs=1e-4)
    assert gq.kp / TABLE_2_3["kp_q"] - 1 == pytest.approx(0.0367, abs=1e-4)


def test_overrides_replace_single_gains():
    gd, gq = make(kp_q=1.881, ki_d=1026.0).gains()
    assert gq.kp == 1.881 and gq.Ra == pytest.approx(ALPHA * L_Q - R_S)
    assert gd.ki == 1026.0 and gd.kp == pytest.approx(ALPHA * L_D)


def test_active_damping_helper_speed_loop():
    g = active_damping_gains(150.0, 0.018, 0.0)
    assert (g.kp, g.Ra, g.ki) == pytest.approx((2.7, 2.7, 405.0))


@pytest.mark.parametrize("bad, field", [({"L_d": -1e-3}, "L_d"), ({"alpha_c": 0.0}, "alpha_c"),
                                        ({"delay_periods": 2}, "delay_periods"),
                                        ({"f_sw": 16e3, "offset": 1e-3}, "offset"),
                                        ({"kp_d": 0.0}, "kp_d")])
def test_bad_parameters(bad, field):
    with pytest.raises(ValidationError, match=field):
        make(**bad)


# --------------------------------------------------------------------------------------
# closed loop
# --------------------------------------------------------------------------------------
def test_q_step_reaches_63_percent_in_one_over_alpha_without_steady_state_error():
    ts, i, _ = simulate(make(delay_periods=0), lambda t: (0.0, 10.0), 8e-3)
    t63 = t_63(ts, i[:, 1], 10.0)
    assert abs(t63 * ALPHA - 1.0) < 0.10, t63  # measured 0.636 ms (-4.6 %)
    assert abs(i[-1, 1] - 10.0) < 1e-3 and abs(i[-1, 0]) < 1e-3
    assert np.max(i[:, 1]) < 10.0 + 1e-3  # first order: no overshoot


def test_q_step_with_one_period_delay():
    """With the one-period computational delay the response is still first-order-like;
    63 % at 0.596 ms (−10.6 %), as the exact sampled-data loop predicts (test below)."""
    ts, i, _ = simulate(make(delay_periods=1), lambda t: (0.0, 10.0), 8e-3)
    t63 = t_63(ts, i[:, 1], 10.0)
    assert abs(t63 * ALPHA - 1.0) < 0.15, t63
    assert abs(i[-1, 1] - 10.0) < 1e-3
    assert np.max(i[:, 1]) < 10.05


@pytest.mark.parametrize("delay", [0, 1])
def test_step_response_equals_the_exact_sampled_data_loop(delay):
    """At standstill the loop is linear and sampled: with the exact ZOH discretisation of
    L_q·di/dt = v − R_s·i (φ = e^(−R_s·T_s/L_q), γ = (1 − φ)/R_s), the controller law of
    the docstring (k_p·e + I − R_a·i; I += T_s·k_i·e; output delayed by d periods) gives
    i[k] by a scalar recursion. The block in the loop must follow it: this is also why 63 %
    comes 4.6 % (d = 0) and 10.6 % (d = 1) before 1/α: a property of the sampled IMC
    design at α·T_s = 0.094, not of the simulation."""
    blk = make(delay_periods=delay)
    p = blk.record()
    ts, i, _ = simulate(blk, lambda t: (0.0, 10.0), 4e-3)
    phi = math.exp(-R_S * p.Ts / L_Q)
    gamma = (1.0 - phi) / R_S
    kp, Ra, ki = ALPHA * L_Q, ALPHA * L_Q - R_S, ALPHA**2 * L_Q
    i_q, integ, pending = 0.0, 0.0, [0.0] * delay
    exact = []
    for _ in range(len(ts)):
        exact.append(i_q)
        e = 10.0 - i_q
        v = kp * e + integ - Ra * i_q
        integ += p.Ts * ki * e
        pending.append(v)
        i_q = phi * i_q + gamma * pending.pop(0)
    np.testing.assert_allclose(i[:, 1], exact, rtol=1e-9, atol=1e-9)
    t63 = t_63(ts, np.asarray(exact), 10.0)
    assert t63 * ALPHA == pytest.approx(0.954 if delay == 0 else 0.894, abs=0.01)


@pytest.mark.parametrize("delay", [0, 1])
def test_decoupling_and_advance_keep_d_axis_quiet_at_speed(delay):
    """At 4000 rpm a 10 A q step disturbs i_d little with the matching advance and much
    more without it; both settle with zero sampled error."""
    quiet = simulate(make(delay_periods=delay), lambda t: (0.0, 10.0), 6e-3, rpm=4000)[1]
    loud = simulate(make(delay_periods=delay, angle_advance=0.0), lambda t: (0.0, 10.0), 6e-3,
                    rpm=4000)[1]
    assert np.max(np.abs(quiet[:, 0])) < 0.25 * np.max(np.abs(loud[:, 0]))
    for i in (quiet, loud):
        assert abs(i[-1, 1] - 10.0) < 0.02 and abs(i[-1, 0]) < 0.02


def test_parameter_mismatch_still_zero_steady_state_error():
    """Controller on no-load values, plant with 30 % lower inductances: the integrators
    remove the error (bandwidth changes, steady state does not)."""
    ts, i, _ = simulate(make(delay_periods=1), lambda t: (-20.0, 30.0), 20e-3, rpm=3000,
                        plant=(R_S * 1.2, 0.7 * L_D, 0.7 * L_Q, 0.9 * PSI_F))
    assert np.allclose(i[-1], [-20.0, 30.0], atol=1e-3)


def test_anti_windup_bounded_integrator_and_fast_recovery():
    """q reference far above what 360 V allows at 4000 rpm, then back to 10 A: the
    realised voltage stays on the limit, the integrators stay bounded, and the current
    returns to the new reference within a few 1/α_c without windup overshoot."""
    V = 360.0 / math.sqrt(3)

    def ref(t):
        return (0.0, 400.0 if t < 5e-3 else 10.0)

    blk = make(delay_periods=1)
    ts, i, integ = simulate(blk, ref, 10e-3, rpm=4000)
    assert np.max(np.hypot(integ[:, 0], integ[:, 1])) < 2.5 * V
    after = ts >= 5e-3 + 4.0 / ALPHA
    assert np.max(np.abs(i[after, 1] - 10.0)) < 0.5
    # the saturated phase really saturates: the steady current is far below 400 A
    assert np.max(i[ts < 5e-3, 1]) < 300.0


def test_voltage_is_limited_to_the_circle():
    blk = make(delay_periods=0)
    p = blk.record()
    y = np.zeros(2)
    foc_output(0.0, None, np.zeros(2), np.array([0.0, 1e4, 0, 0, 0.7, 300.0, 300.0]), p, y)
    assert math.hypot(*y) == pytest.approx(300.0 / math.sqrt(3), rel=1e-12)


# --------------------------------------------------------------------------------------
# timing semantics
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("delay", [0, 1])
def test_angle_advance_makes_period_mean_equal_the_commanded_dq_voltage(delay):
    """The voltage is applied over [t_k + d·T_s, t_k + (d+1)·T_s] and held in αβ; its mean
    in the rotating dq frame has the commanded angle exactly (magnitude ×sinc)."""
    rpm = 9000.0
    w_M = rpm * 2 * math.pi / 60
    w_e = P * w_M
    Ts = 1 / 16e3
    th0 = 1.1
    u = np.array([-50.0, 80.0, 3.0, -2.0, th0, w_M, 360.0])
    z = np.array([5.0, 40.0, 0.0, 0.0])
    p_adv = make(delay_periods=delay).record()
    p_none = make(delay_periods=delay, angle_advance=0.0).record()
    va, vb, _, _ = foc_law(z, u, p_adv)
    v0a, v0b, _, _ = foc_law(z, u, p_none)
    v_cmd = complex(v0a, v0b) * np.exp(-1j * th0)  # commanded dq voltage
    # mean of e^{-jθ(t)}·v_αβ over the application interval (exact integral)
    a, b = th0 + delay * w_e * Ts, th0 + (delay + 1) * w_e * Ts
    mean = complex(va, vb) * (np.exp(-1j * a) - np.exp(-1j * b)) / (1j * (b - a))
    assert abs(np.angle(mean / v_cmd)) < 1e-12
    sinc = math.sin(w_e * Ts / 2) / (w_e * Ts / 2)
    assert abs(mean) == pytest.approx(abs(v_cmd) * sinc, rel=1e-12)
    # the 6.8° of a rotor-frame hold at 9000 rpm / 16 kHz
    assert math.degrees(0.5 * w_e * Ts) == pytest.approx(6.75, abs=0.01)


def test_delay_one_outputs_previous_hit_and_no_feedthrough():
    blk = make(delay_periods=1)
    assert blk.direct_feedthrough() == {"v_ab_ref": ()}
    assert make(delay_periods=0).direct_feedthrough()["v_ab_ref"][0] == "i_dq_ref"
    p = blk.record()
    z = blk.initial_dstates()
    assert z.shape == (4,) and make(delay_periods=0).initial_dstates().shape == (2,)
    u = np.array([0.0, 10.0, 0, 0, 0.0, 0.0, 360.0])
    y = np.zeros(2)
    foc_output(0.0, None, z, u, p, y)
    assert np.all(y == 0.0)  # nothing computed yet
    foc_update(0.0, None, z, u, p)
    foc_output(p.Ts, None, z, u, p, y)
    assert y[1] == pytest.approx(p.kp_q * 10.0)  # v_q at θ_e = 0, ω = 0 → β axis
    assert blk.sample_time().period == pytest.approx(62.5e-6)


# --------------------------------------------------------------------------------------
# numba
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("delay", [0, 1])
def test_numba_kernels_equal_python(njit_tree, delay):
    blk = make(delay_periods=delay)
    p = blk.record()
    out_c, upd_c = njit_tree(foc_output), njit_tree(foc_update)
    rng = np.random.default_rng(3)
    for _ in range(5):
        u = np.concatenate([rng.normal(0, 100, 4), [rng.uniform(-7, 7), rng.normal(0, 500),
                                                    rng.uniform(0, 400)]])
        z1 = rng.normal(0, 50, blk.n_dstates())
        z2 = z1.copy()
        y1, y2 = np.zeros(2), np.zeros(2)
        foc_output(0.0, None, z1, u, p, y1)
        out_c(0.0, np.zeros(0), z2, u, p, y2)
        np.testing.assert_allclose(y1, y2, rtol=1e-13, atol=1e-12)
        foc_update(0.0, None, z1, u, p)
        upd_c(0.0, np.zeros(0), z2, u, p)
        np.testing.assert_allclose(z1, z2, rtol=1e-13, atol=1e-12)
