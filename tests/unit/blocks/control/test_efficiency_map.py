"""Efficiency maps from the drive's blocks: operating points, envelope, files, command.

The maps against a detailed-drive simulation held at operating points are in
tests/diagrams/test_efficiency_validation.py.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from blocksim.blocks.control import efficiency_map as E
from blocksim.blocks.control.mtpa import capability_curve
from blocksim.blocks.control.operating_point import BEYOND_TORQUE
from blocksim.blocks.core.lookup import load_table_2d
from blocksim.blocks.thermal.losses import ALPHA_CU

ROOT = Path(__file__).parents[4]
DRIVE = ROOT / "diagrams" / "subsystems" / "drive.yaml"
PARAMS = ROOT / "diagrams" / "params"
IRON = {"machine.iron_loss_map": str(PARAMS / "iron_loss_map_ref.csv"), "machine.f_base": 217.8,
        "machine.k_h": 0.017, "machine.k_c": 5.3e-5}
LINEAR = {"machine.type": "electrical.pmsm_linear", "machine.flux_map": None,
          "machine.psi_f": 0.064, "machine.L_d": 0.46e-3, "machine.L_q": 1.3e-3}
W_MAX = 9000 * math.pi / 30


@pytest.fixture(scope="module")
def drive() -> E.DriveKernels:
    return E.load_drive(DRIVE, {**IRON, "gear.loss": "proportional", "gear.eta": 0.97})


@pytest.fixture(scope="module")
def ref_map(drive) -> E.EfficiencyMap:
    return E.build_efficiency_map(drive, W_MAX, 31, 41)


def test_compiled_solver_equals_the_python_one(drive):
    T = np.array([0.0, 60.0, -40.0, 100.0, 30.0])
    w = np.array([0.0, 300.0, 600.0, 150.0, 900.0])
    a = E.operating_points(drive, T, w, compiled=True)
    b = E.operating_points(drive, T, w, compiled=False)
    for name in E.FIELDS:
        np.testing.assert_allclose(a[name], b[name], rtol=1e-10, atol=1e-9, err_msg=name)
    assert np.all(a["status"] == E.OK)
    np.testing.assert_allclose(a["T_e"], T, atol=1e-7)


def test_both_solvers_agree_on_every_kind_of_point_and_the_gear_torque_is_a_root(drive):
    """Compiled and plain-Python solver (the same functions) at points of every status: the
    flux-map machine, its references with the whole voltage (the inverter limits them in
    field weakening) and the constant-parameter machine with a gearbox loss map; the wheel
    torque solves the gearbox kernel's T_L(w, T_w) = T_e."""
    lin = E.load_drive(DRIVE, {**LINEAR, "gear.loss": "map", "gear.map_w": [0.0, 1000.0],
                               "gear.map_T": [0.0, 300.0],
                               "gear.map_loss": [[0.2, 1.0], [0.5, 2.5]]})
    full_voltage = E.load_drive(DRIVE, {"references.voltage_margin": 1.0})
    T = np.array([0.0, 60.0, -40.0, np.inf, -np.inf, 1e4, 100.0, -150.0])
    w = np.array([0.0, 300.0, 600.0, 900.0, 900.0, 200.0, 150.0, 50.0])
    seen = set()
    for d in (drive, lin, full_voltage):
        a = E.operating_points(d, T, w, compiled=True)
        b = E.operating_points(d, T, w, compiled=False)
        for name in E.FIELDS:
            np.testing.assert_allclose(a[name], b[name], rtol=1e-12, atol=1e-12, err_msg=name)
        seen |= set(a["status"].astype(int))
        y = np.zeros(3)
        for k in np.flatnonzero(a["status"] != BEYOND_TORQUE):
            d.gear_kernel(0.0, None, None, np.array([w[k], a["T_w"][k]]), d.gear_record, y)
            assert abs(y[0] - a["T_e"][k]) <= 1e-9 * max(abs(a["T_e"][k]), 1.0)
            assert y[2] == a["P_gear"][k]
    assert seen == {E.OK, BEYOND_TORQUE, E.VOLTAGE_LIMIT}


def test_powers_balance_and_efficiency_is_a_fraction(ref_map):
    t = ref_map.tables
    T, w = np.meshgrid(ref_map.T, ref_map.w)
    P_loss = t["P_cu"] + t["P_fe"] + t["P_cond"] + t["P_sw"]
    np.testing.assert_allclose(t["P_loss"], P_loss)
    f = ref_map.feasible  # outside: the values at the envelope
    np.testing.assert_allclose(t["P_dc"][f], (T * w + P_loss)[f], rtol=1e-8, atol=1e-6)
    assert np.all(P_loss >= 0) and np.all(t["P_gear"] >= 0)
    assert np.all((t["eta"] >= 0) & (t["eta"] <= 1))
    assert np.all(t["eta_total"] <= t["eta"] + 1e-12)  # the gearbox only loses
    inside = ref_map.feasible & (np.abs(T) > 10) & (w > 100)
    assert 0.85 < t["eta"][inside].min() and t["eta"][inside].max() < 0.97
    # proportional gearbox, eta 0.97: motoring P_wheel = 0.97 P_mech
    mot = inside & (T > 0)
    np.testing.assert_allclose(t["T_w"][mot], 14 * 0.97 * T[mot], rtol=1e-9)


def test_winding_temperature_scales_the_copper_loss_only():
    T, w = np.array([50.0, 90.0]), np.array([200.0, 500.0])
    cold = E.operating_points(E.load_drive(DRIVE, IRON), T, w)
    hot = E.operating_points(E.load_drive(DRIVE, IRON, T_wind=120.0), T, w)
    np.testing.assert_allclose(hot["i_d"], cold["i_d"], rtol=1e-9)
    np.testing.assert_allclose(hot["P_cu"] / cold["P_cu"], 1 + ALPHA_CU * 100.0, rtol=1e-9)
    np.testing.assert_allclose(hot["P_fe"], cold["P_fe"], rtol=1e-9)
    assert np.all(hot["v"] > cold["v"])  # more resistive drop


def test_constant_parameter_machine_follows_its_controller_and_capability_curve():
    d = E.load_drive(DRIVE, LINEAR)
    op = E.operating_points(d, np.array([20.0, 150.0, -120.0]), np.array([100.0, 150.0, 150.0]))
    np.testing.assert_allclose(op["T_ref"], op["T_e"], rtol=1e-7)  # same model: T_ref = T
    w = np.array([100.0, 400.0, 600.0, 800.0])
    m = E.build_efficiency_map(d, 900.0, 10, 21)
    env = np.interp(w, m.w, m.T_max)
    cap, _ = capability_curve({"p": 4, "R_s": 0.0267, "psi_f": 0.064, "L_d": 0.46e-3,
                               "L_q": 1.3e-3}, 223.62, 360.0, w, margin=0.95)
    np.testing.assert_allclose(env, cap, rtol=0.02)  # linear interpolation between 100 rad/s


def test_flux_map_controller_gives_the_requested_torque():
    d = E.load_drive(DRIVE, {"references.psi_f": None, "references.L_d": None,
                             "references.L_q": None, "references.reference_flux_map": True,
                             "references.i_max": 302.6})
    op = E.operating_points(d, np.array([50.0, 150.0]), np.array([200.0, 200.0]))
    np.testing.assert_allclose(op["T_ref"], op["T_e"], rtol=2e-3)  # the reference's map


def test_envelope_holds_the_inverters_voltage_limit(drive, ref_map):
    op = E.operating_points(drive, ref_map.T_max[1:], ref_map.w[1:])
    assert np.all(op["status"] == E.OK)
    assert np.all(op["v"] <= 360 / math.sqrt(3) * (1 + 1e-9))
    beyond = E.operating_points(drive, ref_map.T_max[1:] + 1.0, ref_map.w[1:])
    assert np.all(beyond["status"] != E.OK)
    assert ref_map.T_max[0] == pytest.approx(135.4, abs=0.1)  # 223.6 A on the saturating map
    assert np.all(np.diff(ref_map.T_max[ref_map.w > 3000 * math.pi / 30]) < 0)


def test_envelope_stops_where_the_inverter_would_limit_the_voltage():
    # references with the whole voltage (margin 1) on the no-load model: on the saturating
    # machine the voltage would exceed v_dc/√3 in field weakening; the envelope stops there
    d = E.load_drive(DRIVE, {"references.voltage_margin": 1.0})
    w = np.linspace(600.0, 900.0, 4)
    sat = E.operating_points(d, np.full(w.size, np.inf), w)
    assert np.all(sat["status"] == E.VOLTAGE_LIMIT)
    m = E.build_efficiency_map(d, 900.0, 10, 21)
    k = m.w >= 600.0
    op = E.operating_points(d, m.T_max[k], m.w[k])
    assert np.all(op["status"] == E.OK)
    np.testing.assert_allclose(op["v"], 360 / math.sqrt(3), rtol=1e-3)  # at the limit
    assert np.all(E.operating_points(d, m.T_max[k] + 0.5, m.w[k])["status"] != E.OK)


def test_npz_and_csv_load_into_the_lookup_block(ref_map, tmp_path):
    import blocksim

    npz = ref_map.save(tmp_path / "map.npz")[0]
    x0, x1, tab = load_table_2d(npz)
    np.testing.assert_array_equal(tab, ref_map.tables["P_loss"])
    files = ref_map.save(tmp_path / "map.csv", table="eta")
    assert len(files) == 2 + len(E.QUANTITIES)
    c0, c1, ceta = load_table_2d(tmp_path / "map.csv")
    np.testing.assert_allclose(ceta, ref_map.tables["eta"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(c1, ref_map.T, rtol=1e-9)
    back = E.load_efficiency_map(npz)
    np.testing.assert_array_equal(back.T_max, ref_map.T_max)
    assert back.k_g == 14.0
    i, j = 12, 30
    res = blocksim.run({
        "blocksim": 1,
        "blocks": {"w": {"type": "sources.constant", "params": {"value": float(x0[i])}},
                   "T": {"type": "sources.constant", "params": {"value": float(x1[j])}},
                   "loss": {"type": "lookup.table_2d", "params": {"file": str(npz)}}},
        "connections": ["w.y -> loss.u0", "T.y -> loss.u1"],
        "solver": {"method": "euler", "step": 1e-3, "t_end": 2e-3},
        "log": {"signals": ["loss.y"]}})
    assert res["loss.y"][-1] == pytest.approx(tab[i, j])


def test_command_writes_map_and_figure(run_cli, tmp_path):
    out, fig = tmp_path / "m.npz", tmp_path / "m.png"
    code, text, err = run_cli("efficiency-map", DRIVE, "-o", out, "--plot", fig,
                              "--n-speed", 13, "--n-torque", 17, "--rpm-max", 6000,
                              "--set", f"machine.iron_loss_map={IRON['machine.iron_loss_map']}",
                              "--set", "machine.f_base=217.8", "--set", "machine.k_h=0.017",
                              "--set", "machine.k_c=5.3e-5", "--T-wind", 80)
    assert code == 0, err
    assert "best efficiency" in text and out.is_file() and fig.stat().st_size > 20_000
    m = E.load_efficiency_map(out)
    assert m.T_wind == 80.0 and m.w.size == 13
    code, _, err = run_cli("efficiency-map", DRIVE, "-o", tmp_path / "x.npz", "--set",
                           "machine.type=electrical.inverter_average")
    assert code == 2 and "machine" in err
