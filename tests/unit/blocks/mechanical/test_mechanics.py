"""mechanical.rotor: closed-form response of J·dω/dt + B·ω = T_e − T_L and its angle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

import blocksim
from blocksim.blocks.mechanical.mechanics import Rotor, rotor_derivative, rotor_output


def make(**kw) -> Rotor:
    params = dict(J=0.018, B=0.0)
    params.update(kw)
    return Rotor("rotor", Rotor.Params(**params))


def rk4(blk, T_e, T_L, t_end, h):
    p = blk.record()
    x = blk.initial_cstates()
    dx = np.zeros(2)

    def f(x):
        rotor_derivative(0.0, x, None, np.array([T_e, T_L]), p, dx)
        return dx.copy()

    for _ in range(int(round(t_end / h))):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_constant_torque_no_damping_is_uniform_acceleration():
    x = rk4(make(w0=10.0), 20.0, 15.0, 0.5, 1e-3)
    a = 5.0 / 0.018
    assert x[0] == pytest.approx(10.0 + a * 0.5, rel=1e-12)
    assert x[1] == pytest.approx(10.0 * 0.5 + 0.5 * a * 0.25, rel=1e-12)


def test_viscous_damping_first_order_response():
    J, B, T = 0.018, 0.05, 2.0
    x = rk4(make(B=B), T, 0.0, 1.0, 1e-3)
    tau = J / B
    w = T / B * (1 - math.exp(-1.0 / tau))
    th = T / B * (1.0 - tau * (1 - math.exp(-1.0 / tau)))
    assert x[0] == pytest.approx(w, rel=1e-9)
    assert x[1] == pytest.approx(th, rel=1e-9)


def test_outputs_are_states_without_feedthrough():
    blk = make(w0=3.0, theta0=-1.0)
    y = np.zeros(2)
    rotor_output(0.0, blk.initial_cstates(), None, np.array([1e3, 0.0]), blk.record(), y)
    assert list(y) == [3.0, -1.0]
    assert blk.direct_feedthrough() == {"w_M": (), "theta_M": ()}


def test_bad_parameters():
    with pytest.raises(ValidationError, match="J"):
        make(J=0.0)
    with pytest.raises(ValidationError, match="B"):
        make(B=-1.0)


def test_numba_kernels_equal_python(njit_tree):
    blk = make(B=0.1)
    p = blk.record()
    x, u = np.array([12.0, 3.0]), np.array([20.0, 7.0])
    y1, y2, d1, d2 = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    rotor_output(0.0, x, None, u, p, y1)
    njit_tree(rotor_output)(0.0, x, np.zeros(0), u, p, y2)
    rotor_derivative(0.0, x, None, u, p, d1)
    njit_tree(rotor_derivative)(0.0, x, np.zeros(0), u, p, d2)
    np.testing.assert_array_equal(y1, y2)
    np.testing.assert_allclose(d1, d2, rtol=1e-15)


def test_diagram_case1_mechanics_20_Nm_drive_15_Nm_load():
    """Case 1's mechanics (T_e = 20 N·m, T_L = 15 N·m, J = 0.018): ω = 5/0.018·t."""
    res = blocksim.run({
        "blocksim": 1,
        "blocks": {
            "Te": {"type": "sources.constant", "params": {"value": 20.0}},
            "TL": {"type": "sources.constant", "params": {"value": 15.0}},
            "rotor": {"type": "mechanical.rotor", "params": {"J": 0.018, "B": 0.0}},
        },
        "connections": ["Te.y -> rotor.T_e", "TL.y -> rotor.T_L"],
        "solver": {"method": "rk4", "step": 1e-3, "t_end": 0.2},
    })
    t = res.time
    np.testing.assert_allclose(res["rotor.w_M"], 5.0 / 0.018 * t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(res["rotor.theta_M"], 0.5 * 5.0 / 0.018 * t**2, rtol=1e-12,
                               atol=1e-12)
