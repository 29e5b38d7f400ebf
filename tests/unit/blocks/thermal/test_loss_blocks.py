"""thermal.copper_loss and thermal.iron_loss (eqs 2.22, 2.23) and the shipped iron-loss map."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydantic import ValidationError

import blocksim.diagrams
from blocksim.blocks.thermal import loss_blocks
from blocksim.blocks.thermal.loss_blocks import CopperLoss, IronLoss
from blocksim.blocks.thermal.losses import (
    ALPHA_CU,
    iron_loss_map_from_flux,
    load_iron_loss_map,
    write_iron_loss_map_csv,
)

PARAMS = Path(blocksim.diagrams.__file__).resolve().parent / "params"
MAP = PARAMS / "iron_loss_map_ref.csv"
IRON = {"p": 4, "k_h": 0.017, "k_c": 5.3e-5, "f_base": 217.8}


def out(block, u):
    y = np.zeros(1)
    type(block).output(0.0, np.zeros(0), np.zeros(0), np.asarray(u, float), block.record(), y)
    return y[0]


# --- copper loss --------------------------------------------------------------------------


def test_copper_loss_at_20_degC_is_eq_2_22():
    blk = CopperLoss("cu", CopperLoss.Params(R_s=0.0267))
    assert out(blk, [-120.0, 310.0, 20.0]) == pytest.approx(1.5 * (120**2 + 310**2) * 0.0267,
                                                            rel=1e-14)


def test_copper_loss_rises_with_temperature_as_alpha_predicts():
    blk = CopperLoss("cu", CopperLoss.Params(R_s=0.0267))
    P20 = out(blk, [0.0, 400.0, 20.0])
    for T in (-20.0, 65.0, 120.0, 180.0):
        assert out(blk, [0.0, 400.0, T]) / P20 == pytest.approx(1 + ALPHA_CU * (T - 20), rel=1e-13)
    # R_s given at 75 °C: the same loss at 75 °C, scaled back to 20 °C in the record
    hot = CopperLoss("cu", CopperLoss.Params(R_s=0.0267, T_ref=75.0))
    assert out(hot, [0.0, 400.0, 75.0]) == pytest.approx(1.5 * 400**2 * 0.0267, rel=1e-13)
    assert hot.record().R_s20 == pytest.approx(0.0267 / (1 + ALPHA_CU * 55), rel=1e-14)


def test_copper_loss_bad_parameters():
    with pytest.raises(ValidationError, match="R_s"):
        CopperLoss.Params(R_s=-0.01)
    with pytest.raises(ValidationError, match="non-positive resistance at 20 degC"):
        CopperLoss.Params(R_s=0.01, alpha_Cu=0.004, T_ref=-300.0)


# --- iron loss ----------------------------------------------------------------------------


def iron(**kw) -> IronLoss:
    return IronLoss("fe", IronLoss.Params(**{**IRON, "map": MAP, **kw}))


def w_of(f: float) -> float:
    return 2 * math.pi * f / 4  # w_M for electrical frequency f, p = 4


def test_iron_loss_at_f_base_is_the_map():
    blk = iron()
    i_d, i_q, table = load_iron_loss_map(MAP)
    j, k = 8, 15  # a grid point
    assert out(blk, [i_d[j], i_q[k], w_of(217.8)]) == pytest.approx(table[j, k], rel=1e-12)
    # between grid points: bilinear in the four neighbours
    d, q = 0.5 * (i_d[j] + i_d[j + 1]), 0.25 * i_q[k] + 0.75 * i_q[k + 1]
    bil = (0.5 * (0.25 * table[j, k] + 0.75 * table[j, k + 1])
           + 0.5 * (0.25 * table[j + 1, k] + 0.75 * table[j + 1, k + 1]))
    assert out(blk, [d, q, w_of(217.8)]) == pytest.approx(bil, rel=1e-12)


def test_iron_loss_scales_with_frequency_as_eq_2_23():
    blk = iron()
    u = [-150.0, 200.0]
    base = out(blk, [*u, w_of(217.8)])
    kh, kc, fb = 0.017, 5.3e-5, 217.8
    ratio = 2 * fb * (kh + 2 * fb * kc) / (fb * (kh + fb * kc))
    assert out(blk, [*u, w_of(2 * fb)]) / base == pytest.approx(ratio, rel=1e-12)
    assert 2 < ratio < 4  # between pure hysteresis (×2) and pure eddy current (×4)
    assert out(blk, [*u, -w_of(2 * fb)]) == out(blk, [*u, w_of(2 * fb)])  # sign of speed
    assert out(blk, [*u, 0.0]) == 0.0
    only_h = iron(k_c=0.0)
    assert out(only_h, [*u, w_of(2 * fb)]) / out(only_h, [*u, w_of(fb)]) == pytest.approx(2.0)


def test_shipped_map_is_the_documented_assumption():
    i_d, i_q, table = load_iron_loss_map(MAP)
    np.testing.assert_array_equal(i_d, np.arange(-600.0, 201.0, 50.0))
    np.testing.assert_array_equal(i_q, np.arange(-600.0, 601.0, 50.0))
    machine = yaml.safe_load((PARAMS / "machine_ref.yaml").read_text())["parameters"]
    thermal = yaml.safe_load((PARAMS / "pmsm_thermal_ref.yaml").read_text())["parameters"]
    expect = iron_loss_map_from_flux(i_d, i_q, machine["psi_f"], machine["L_d"], machine["L_q"],
                                     thermal["P_fe0"], thermal["x_sat"])
    np.testing.assert_allclose(table, expect, atol=1e-6)
    assert table[i_d.tolist().index(0.0), i_q.tolist().index(0.0)] == pytest.approx(200.0)
    # saturation bounds the loss at 1/tanh(1)² times the no-load value
    assert table.max() < 200.0 / math.tanh(1.0) ** 2


def test_user_map_formats_and_shape_errors(tmp_path):
    i_d, i_q = np.array([-100.0, 0.0]), np.array([0.0, 50.0, 100.0])
    table = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    write_iron_loss_map_csv(tmp_path / "m.csv", i_d, i_q, table, "my FEM map")
    np.savez(tmp_path / "m.npz", i_d=i_d, i_q=i_q, P_fe=table)
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(
        {"i_d": i_d.tolist(), "i_q": i_q.tolist(), "P_fe": table.tolist()}))
    for name in ("m.csv", "m.npz", "m.yaml"):
        d, q, t = load_iron_loss_map(tmp_path / name)
        np.testing.assert_array_equal(t, table)
    np.savez(tmp_path / "bad.npz", i_d=i_d, i_q=i_q, P_fe=table.T)
    with pytest.raises(ValidationError, match=r"P_fe table has shape \(3, 2\) but the axes "
                       r"give \(2, 3\)"):
        iron(map=tmp_path / "bad.npz")
    with pytest.raises(ValidationError, match="shape"):
        IronLoss.Params(**IRON, i_d=[0.0, 1.0], i_q=[0.0, 1.0], P_fe=[[1.0, 2.0]])
    with pytest.raises(ValidationError, match="not a rectangular table"):
        IronLoss.Params(**IRON, i_d=[0.0, 1.0], i_q=[0.0, 1.0], P_fe=[[1.0, 2.0], [3.0]])
    with pytest.raises(ValidationError, match="strictly increasing"):
        IronLoss.Params(**IRON, i_d=[1.0, 0.0], i_q=[0.0, 1.0], P_fe=[[1.0, 2.0], [3.0, 4.0]])
    with pytest.raises(ValidationError, match="P_fe must be >= 0"):
        IronLoss.Params(**IRON, i_d=[0.0, 1.0], i_q=[0.0, 1.0], P_fe=[[1.0, -2.0], [3.0, 4.0]])
    with pytest.raises(ValidationError, match="does not exist"):
        iron(map=tmp_path / "none.csv")
    with pytest.raises(ValidationError, match="not both"):
        iron(i_d=[0.0, 1.0], i_q=[0.0, 1.0], P_fe=[[1.0, 2.0], [3.0, 4.0]])
    with pytest.raises(ValidationError, match="no base-speed iron-loss map"):
        IronLoss.Params(**IRON)
    with pytest.raises(ValidationError, match="both 0"):
        iron(k_h=0.0, k_c=0.0)


def test_numba_kernels_equal_python(njit_tree):
    cu = CopperLoss("cu", CopperLoss.Params(R_s=0.0267, T_ref=40.0))
    fe = iron()
    for blk, fn, u in ((cu, loss_blocks.copper_loss_output, [-50.0, 220.0, 97.0]),
                       (fe, loss_blocks.iron_loss_output, [-130.0, 260.0, 812.0])):
        y_py, y_nb = np.zeros(1), np.zeros(1)
        args = (0.0, np.zeros(0), np.zeros(0), np.array(u), blk.record())
        fn(*args, y_py)
        njit_tree(fn)(*args, y_nb)
        assert y_nb[0] == pytest.approx(y_py[0], rel=1e-15) and y_py[0] > 0
