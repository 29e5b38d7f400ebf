"""Multi-rate scheduling: exact hits over long runs, zero-order hold across rates."""

from __future__ import annotations

import numpy as np
import pytest

import blocksim
from blocksim import plan

COUNTERS = {
    "blocksim": 1,
    "blocks": {
        "one": {"type": "sources.constant", "params": {"value": 1.0}},
        # y[k+1] = y[k] + K·Ts·u with K·Ts = 1: counts its own hits
        "fast": {"type": "discrete.integrator", "params": {"Ts": 62.5e-6, "K": 16000.0}},
        "slow": {"type": "discrete.integrator", "params": {"Ts": 1e-3, "K": 1000.0}},
        "sine": {"type": "sources.sine", "params": {"amplitude": 1.0, "frequency": 37.0}},
        "hold": {"type": "discrete.zoh", "params": {"Ts": 1e-3}},
        "plant": {"type": "linear.first_order", "params": {"tau": 1e-3}},
    },
    "connections": ["one.y -> fast.u, slow.u", "sine.y -> hold.u", "hold.y -> plant.u"],
    "solver": {"method": "rk4", "step": 15.625e-6, "t_end": 0.01},
    "log": {"interval": 15.625e-6, "signals": ["fast.y", "slow.y", "sine.y", "hold.y"]},
}


def test_sixteen_fast_hits_per_slow_hit():
    res = blocksim.run(COUNTERS)
    fast, slow = res["fast.y"], res["slow.y"]
    at_ms = np.isclose(res.time % 1e-3, 0, atol=1e-12) | np.isclose(res.time % 1e-3, 1e-3)
    # at each 1 ms hit (before its own update) the fast block has run 16 times per slow hit
    np.testing.assert_array_equal(fast[at_ms], 16 * slow[at_ms])
    assert fast[-1] == 160  # hits at 0, 62.5 µs, ... before the update at 10 ms


def test_hits_do_not_drift_over_a_million_steps():
    checked = blocksim.load(COUNTERS)
    p = plan.make_plan(checked, t_end=1e6 * 15.625e-6)
    assert p.n_steps == 1_000_000
    fast = next(b for b in p.blocks if b.name == "fast")
    slow = next(b for b in p.blocks if b.name == "slow")
    assert (fast.period, slow.period) == (4, 64)
    k = np.arange(p.n_steps + 1)
    fast_hits = k[(k - fast.offset) % fast.period == 0]
    slow_hits = k[(k - slow.offset) % slow.period == 0]
    assert len(fast_hits) == 250_001 and len(slow_hits) == 15_626
    # every slow hit is a fast hit, exactly 16 fast hits apart, at t = n·1 ms exactly
    assert np.all(np.isin(slow_hits, fast_hits))
    assert np.all(np.diff(slow_hits) == 64)
    t_slow = slow_hits * p.h
    np.testing.assert_allclose(t_slow, np.arange(len(slow_hits)) * 1e-3, rtol=0, atol=1e-15 * 16)


def test_zero_order_hold_keeps_the_sample_of_the_hit():
    res = blocksim.run(COUNTERS)
    t, sine, hold = res.time, res["sine.y"], res["hold.y"]
    last_hit = np.floor(t / 1e-3 + 1e-9) * 1e-3
    np.testing.assert_allclose(hold, np.sin(2 * np.pi * 37.0 * last_hit), atol=1e-12)
    # and the hold changes only at hits
    changes = t[1:][np.diff(hold) != 0]
    np.testing.assert_allclose(changes / 1e-3, np.round(changes / 1e-3), atol=1e-9)
    assert np.all(np.abs(sine - hold) < 2 * np.pi * 37.0 * 1e-3)


def test_variable_step_with_discrete_blocks():
    res = blocksim.run(COUNTERS, solver={"method": "RK45", "rtol": 1e-9, "atol": 1e-12})
    fixed = blocksim.run(COUNTERS)
    np.testing.assert_allclose(res["hold.y"], fixed["hold.y"], atol=1e-12)
    assert res["fast.y"][-1] == fixed["fast.y"][-1]


@pytest.mark.parametrize("offset", [0.0, 0.25e-3])
def test_offset_first_hit(offset):
    d = {
        "blocksim": 1,
        "blocks": {
            "clock": {"type": "sources.clock"},
            "hold": {"type": "discrete.zoh", "params": {"Ts": 1e-3, "offset": offset}},
        },
        "connections": ["clock.y -> hold.u"],
        "solver": {"method": "euler", "step": 0.25e-3, "t_end": 3e-3},
        "log": {"signals": ["hold.y"]},
    }
    res = blocksim.run(d)
    hits = offset + np.arange(4) * 1e-3
    for t, y in zip(res.time, res["hold.y"], strict=True):
        past = hits[hits <= t + 1e-12]
        if past.size:
            assert y == pytest.approx(past[-1], abs=1e-12)
