"""The thesis' coupling methods and cases 2-4 (issue 10): the qualitative claims that must
hold, on short runs of the shipped diagrams (compiled backend). Both backends giving the
same numbers is tested for every shipped diagram in tests/unit/engine."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import blocksim

THESIS = Path(__file__).parents[2] / "diagrams" / "thesis"


def run(name: str, t_end: float, **overrides):
    return blocksim.run(THESIS / f"{name}.yaml", t_end=t_end, overrides=overrides or None,
                        backend="numba")


def test_open_loops_leave_the_vehicle_alone():
    """Open loop: the external powertrain only observes, so the vehicle is the same
    whichever coupling (torque or speed) it observes with."""
    torque = run("coupling_torque_open", 1.5)
    speed = run("coupling_speed_open", 1.5)
    for name in ("car.v", "car.w_rl", "car.T_w_rl"):
        np.testing.assert_array_equal(torque[name], speed[name])


def test_torque_closed_loop_the_drives_turn_the_rear_wheels():
    res = run("coupling_torque_closed", 1.5)
    # the vehicle's rear wheel is the drive's wheel, held over each 1 ms exchange
    assert np.abs(res["car.w_rl"] - res["drive_rl.w_w"]).max() < 0.002 * res["car.w_rl"].max()
    assert res["drive_rl.T_e"][-1] == pytest.approx(res["torque_lpf.y"][-1], rel=0.06)


def test_speed_open_loop_the_drives_follow_the_vehicle():
    res = run("coupling_speed_open", 1.5)
    w = res["car.w_rl"]
    assert np.abs(res["drive_rl.w_w"] - w)[res.time > 0.5].max() < 0.01 * w.max()


def test_case2_load_torque_below_electromagnetic_while_accelerating():
    res = run("case2_vehicle_models", 3.0)
    t = res.time
    acc = t > 1.0
    T_L = res["detailed.T_w_rl"][acc] / 7.0
    assert np.all(T_L < res["drive2_rl.T_e"][acc])
    # the two approaches describe the same car: speeds within 1 %
    v1, v2 = res["simple.v"][acc], res["detailed.v"][acc]
    assert np.abs(v1 - v2).max() < 0.01 * v2.max()
    assert res["drive2_rl.T_w"][-1] > 65.0  # the winding heats from its 65 degC start


def test_case4_slip_control_beats_no_control_on_ice(tmp_path):
    """Ice from 6 m (the shipped road has it at 30 m, 5.8 s in): 0.2 s after the rear
    wheels reach it the controlled slip is a fraction of the uncontrolled one."""
    road = tmp_path / "ice6.yaml"
    road.write_text("closed: false\ndistance_m: [0.0, 6.0, 100.0]\nmu: [1.0, 0.2, 0.2]\n")
    res = run("case4_slip_control", 3.2, **{"free.road.file": str(road),
                                            "controlled.road.file": str(road)})
    t = res.time
    edge = t[np.argmax(res["controlled.mu_rl"] < 0.5)]
    assert 1.0 < edge < 2.9
    at = np.argmin(abs(t - (edge + 0.2)))
    free, ctrl = res["free.slip_rl"][at], res["controlled.slip_rl"][at]
    assert free > 0.2 and ctrl < 0.08 and ctrl < free / 4
    assert res["controlled.slip_mode_rl"][t < edge].max() == 0.0
    assert res["ctrl_rl.T_e"][at] < 0.5 * res["free_rl.T_e"][at]


def test_case3_drivers_order_and_heat():
    res = run("case3_drivers", 25.0)
    x = {s: res[f"{s}.x"][-1] for s in ("aggressive", "normal", "defensive")}
    assert x["aggressive"] > x["normal"] > x["defensive"]
    for short in ("agg", "nor", "def"):
        assert res[f"{short}_rl.T_w"][-1] > 65.0


def test_case3_cars_side_by_side_equal_one_loop(monkeypatch):
    """The three cars run as three parts side by side (engine/side_by_side.py), bitwise
    as the diagram run as one loop: co-simulation sides at their step, thermal drives."""
    from blocksim import side_by_side

    monkeypatch.setattr(side_by_side, "MIN_STEPS", 0)
    monkeypatch.setenv("BLOCKSIM_THREADS", "2")
    parts = run("case3_drivers", 0.5)
    monkeypatch.setenv("BLOCKSIM_THREADS", "1")
    whole = run("case3_drivers", 0.5)
    assert parts.metadata["parts"] == 3 and "parts" not in whole.metadata
    assert parts.columns == whole.columns
    np.testing.assert_array_equal(parts.data, whole.data)
