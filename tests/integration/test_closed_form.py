"""Closed-form systems through every solver: accuracy, convergence order, agreement."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.solvers import TABLEAUX
from blocksim.spec import VARIABLE_STEP

EXAMPLES = Path(__file__).parents[2] / "diagrams" / "examples"
MSD = EXAMPLES / "mass_spring_damper.yaml"


def msd_exact(t: np.ndarray, m=1.0, c=0.4, k=4.0, x0=1.0) -> np.ndarray:
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta**2)
    return x0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


def test_msd_rk4_matches_closed_form():
    res = blocksim.run(MSD)  # rk4, 1 ms, 10 s
    assert res.time[-1] == pytest.approx(10.0)
    err = np.max(np.abs(res["position.y"] - msd_exact(res.time)))
    assert err < 1e-6 * 1.0  # relative to the amplitude x0 = 1 m
    assert err > 0  # it is a numerical solution, not the formula


@pytest.mark.parametrize("method", list(TABLEAUX))
def test_fixed_step_convergence_order(method):
    errors = []
    for h in (5e-3, 2.5e-3):
        res = blocksim.run(MSD, t_end=2.0, solver={"method": method, "step": h})
        errors.append(np.max(np.abs(res["position.y"] - msd_exact(res.time))))
    order = np.log2(errors[0] / errors[1])
    assert order == pytest.approx(TABLEAUX[method].order, abs=0.25)


@pytest.mark.parametrize("method", ["RK45", "LSODA", "BDF"])
def test_variable_step_agrees_with_fixed_step(method):
    rtol, atol = 1e-8, 1e-10
    var = blocksim.run(MSD, solver={"method": method, "rtol": rtol, "atol": atol})
    fixed = blocksim.run(MSD)
    np.testing.assert_allclose(var.time, fixed.time, rtol=0, atol=1e-12)
    # both within their tolerance of the exact solution, hence of each other
    tol = 1e3 * rtol if method == "BDF" else 200 * rtol
    assert np.max(np.abs(var["position.y"] - msd_exact(var.time))) < tol
    assert np.max(np.abs(var["position.y"] - fixed["position.y"])) < tol + 1e-6


LAG = {
    "blocksim": 1,
    "parameters": {"tau": 0.3},
    "blocks": {
        "u": {"type": "sources.constant", "params": {"value": 1.0}},
        "lag": {"type": "linear.first_order", "params": {"tau": "tau"}},
    },
    "connections": ["u.y -> lag.u"],
    "solver": {"method": "rk4", "step": 1e-3, "t_end": 2.0},
    "log": {"signals": ["lag.y"]},
}


@pytest.mark.parametrize("solver", [{"method": "rk4"}, *({"method": m} for m in VARIABLE_STEP)])
def test_first_order_lag_step_response(solver):
    res = blocksim.run(LAG, solver={**solver, "rtol": 1e-9, "atol": 1e-12})
    exact = 1 - np.exp(-res.time / 0.3)
    tol = 1e-9 if solver["method"] == "rk4" else 1e-6
    np.testing.assert_allclose(res["lag.y"], exact, atol=tol)


def test_overrides_change_parameters():
    res = blocksim.run(LAG, overrides={"tau": 0.1}, t_end=0.5)
    np.testing.assert_allclose(res["lag.y"], 1 - np.exp(-res.time / 0.1), atol=1e-9)
    res = blocksim.run(LAG, overrides={"lag.tau": 0.2}, t_end=0.5)
    np.testing.assert_allclose(res["lag.y"], 1 - np.exp(-res.time / 0.2), atol=1e-9)


def test_time_is_integer_ticks():
    res = blocksim.run(LAG, t_end=1.0, solver={"method": "euler", "step": 0.1})
    np.testing.assert_array_equal(res.time, np.arange(11) * 0.1)
