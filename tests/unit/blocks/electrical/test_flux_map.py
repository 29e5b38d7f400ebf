"""Flux maps: interpolation, inductances, inverse map, loaders and their errors, and the
shipped reference map against Table 2.1 and the physics it must satisfy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import savemat

from blocksim.blocks.electrical import flux_map as fm

PSI_F, L_D, L_Q = 0.064, 0.46e-3, 1.3e-3  # Table 2.1


@pytest.fixture(scope="module")
def ref() -> fm.FluxMap:
    return fm.reference_flux_map()


@pytest.fixture(scope="module")
def lin() -> fm.FluxMap:
    return fm.linear_flux_map(PSI_F, L_D, L_Q, 500.0, n=11)


# --- linear map: everything is exact -------------------------------------------------------
def test_linear_map_psi_and_inductances_are_exact(lin):
    i_d = np.array([-480.0, -13.3, 0.0, 250.0, 700.0])  # last point outside: extrapolated
    i_q = np.array([490.0, 0.0, -77.0, 1.0, -650.0])
    psi_d, psi_q = lin.psi(i_d, i_q)
    np.testing.assert_allclose(psi_d, PSI_F + L_D * i_d, rtol=1e-13)
    np.testing.assert_allclose(psi_q, L_Q * i_q, rtol=1e-13, atol=1e-15)
    L_dd, L_dq, L_qd, L_qq = lin.incremental_inductances(i_d, i_q)
    np.testing.assert_allclose(L_dd, L_D, rtol=1e-12)
    np.testing.assert_allclose(L_qq, L_Q, rtol=1e-12)
    np.testing.assert_allclose([L_dq, L_qd], 0.0, atol=1e-15)
    L_da, L_qa = lin.apparent_inductances(i_d, i_q)  # includes i_q = 0: the limit
    np.testing.assert_allclose(L_da, L_D, rtol=1e-10)
    np.testing.assert_allclose(L_qa, L_Q, rtol=1e-10)
    assert lin.psi_f == pytest.approx(PSI_F, rel=1e-14)
    T = lin.torque(i_d, i_q, 4)
    expected = 6 * (PSI_F * i_q + (L_D - L_Q) * i_d * i_q)
    np.testing.assert_allclose(T, expected, rtol=1e-12, atol=1e-12)


def test_inverse_of_linear_map_is_exact(lin):
    inv = lin.inverse()
    pd = np.linspace(-0.3, 0.4, 13)
    pq = np.linspace(-0.7, 0.7, 13)
    i_d, i_q = inv.i(pd, pq)
    np.testing.assert_allclose(i_d, (pd - PSI_F) / L_D, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(i_q, pq / L_Q, rtol=1e-10, atol=1e-9)


def test_scalar_arguments_give_scalars(lin):
    psi_d, psi_q = lin.psi(10.0, 20.0)
    assert np.ndim(psi_d) == 0 and float(psi_q) == pytest.approx(L_Q * 20.0)


# --- reference (shipped) map --------------------------------------------------------------
def test_reference_map_no_load_values_match_table_2_1(ref):
    assert ref.psi_f == pytest.approx(PSI_F, rel=1e-9)
    assert ref.psi_q0 == pytest.approx(0.0, abs=1e-12)
    L_dd, L_dq, L_qd, L_qq = (float(v) for v in ref.incremental_inductances(0.0, 0.0))
    # second-order differences on the 20 A grid: within 0.2 % of the model's exact values
    assert L_dd == pytest.approx(L_D, rel=2e-3)
    assert L_qq == pytest.approx(L_Q, rel=2e-3)
    assert abs(L_dq) < 1e-9 and abs(L_qd) < 1e-9
    # and the analytic model has them exactly
    g_dd, g_dq, g_qq = fm.reference_saturation_model().jacobian(PSI_F, 0.0)
    assert 1 / g_dd == pytest.approx(L_D, rel=1e-12)
    assert 1 / g_qq == pytest.approx(L_Q, rel=1e-12)
    assert g_dq == 0.0


def test_shipped_file_equals_the_generated_map(ref):
    path = fm.reference_map_path()
    shipped = fm.load_flux_map(path)
    for key in fm.KEYS:
        np.testing.assert_allclose(getattr(shipped, key), getattr(ref, key), rtol=1e-12, atol=1e-15)


def test_reference_map_saturates_as_documented(ref):
    # q axis: apparent inductance -45 % at 300 A (design target), monotone falling
    iq = np.array([100.0, 200.0, 300.0, 400.0, 600.0])
    L_qa = ref.apparent_inductances(np.zeros(5), iq)[1]
    assert float(L_qa[2]) == pytest.approx(0.55 * L_Q, rel=1e-3)
    assert np.all(np.diff(L_qa) < 0)
    # incremental below apparent on a saturating curve
    L_qq = ref.incremental_inductances(np.zeros(5), iq)[3]
    assert np.all(L_qq < L_qa)
    # cross-saturation: magnet flux linkage down 8 % at i_q = 300 A
    assert float(ref.psi(0.0, 300.0)[0]) == pytest.approx(0.92 * PSI_F, rel=2e-3)
    # the d axis desaturates where the magnet flux is cancelled (psi_d ~ 0)
    L_dd_0 = float(ref.incremental_inductances(-132.0, 0.0)[0])
    assert L_dd_0 == pytest.approx(1.08 * L_D, rel=0.01)
    # symmetry: psi_d even and psi_q odd in i_q
    np.testing.assert_allclose(ref.psi_d, ref.psi_d[:, ::-1], atol=1e-12)
    np.testing.assert_allclose(ref.psi_q, -ref.psi_q[:, ::-1], atol=1e-12)


def test_reference_map_is_reciprocal(ref):
    # lossless magnetic model: dpsi_d/di_q == dpsi_q/di_d (energy function exists)
    _, L_dq, L_qd, L_qq = ref.inductance_tables()
    assert np.max(np.abs(L_dq - L_qd)) < 0.02 * np.max(np.abs(L_dq))
    assert np.max(np.abs(L_dq)) > 1e-5  # the cross terms are really there (10 uH scale)


def test_reference_map_rated_torque_needs_plausible_current(ref):
    # 190 N*m under MTPA: the smallest current magnitude that reaches it (grid search)
    p = 4
    beta = np.linspace(np.pi / 2, np.pi, 721)
    found = None
    for i_s in np.arange(200.0, 500.0, 1.0):
        i_d, i_q = i_s * np.cos(beta), i_s * np.sin(beta)
        if np.max(ref.torque(i_d, i_q, p)) >= 190.0:
            found = i_s
            break
    assert found == pytest.approx(303.0, abs=3.0)  # docs/flux_maps.md


def test_reference_inverse_round_trip(ref):
    inv = ref.inverse()
    assert inv.max_residual < 1e-6
    i_d, i_q = np.meshgrid(np.linspace(-590, 590, 31), np.linspace(-590, 590, 31))
    back_d, back_q = inv.i(*ref.psi(i_d, i_q))
    # interpolation error of the tabulated inverse: < 0.1 % of the 600 A range
    assert np.max(np.abs(back_d - i_d)) < 0.6
    assert np.max(np.abs(back_q - i_q)) < 0.6
    # the no-load point is a node of the inverse grid: exact
    assert [float(v) for v in inv.i(PSI_F, 0.0)] == pytest.approx([0.0, 0.0], abs=1e-9)


def test_saturation_model_flux_inverts_current():
    m = fm.reference_saturation_model()
    i_d, i_q = np.array([-500.0, 0.0, 120.0]), np.array([300.0, -600.0, 5.0])
    psi_d, psi_q = m.flux(i_d, i_q, PSI_F)
    cd, cq = m.current(psi_d, psi_q)
    np.testing.assert_allclose(cd, i_d, atol=1e-8)
    np.testing.assert_allclose(cq, i_q, atol=1e-8)


# --- loaders ----------------------------------------------------------------------------------
def test_npz_csv_mat_round_trip(ref, tmp_path):
    small = fm.FluxMap(ref.i_d[::6], ref.i_q[::6], ref.psi_d[::6, ::6], ref.psi_q[::6, ::6])
    small.save_npz(tmp_path / "m.npz")
    small.save_csv(tmp_path / "m.csv")
    savemat(tmp_path / "m.mat", {k: getattr(small, k) for k in fm.KEYS})
    for name in ("m.npz", "m.csv", "m.mat"):
        got = fm.load_flux_map(tmp_path / name)
        for key in fm.KEYS:
            np.testing.assert_allclose(getattr(got, key), getattr(small, key), rtol=1e-11)
        assert name in got.source


def test_csv_rows_in_any_order(lin, tmp_path):
    lin.save_csv(tmp_path / "a.csv")
    lines = (tmp_path / "a.csv").read_text().splitlines()
    body = lines[1:]
    np.random.default_rng(1).shuffle(body)
    header = "psi_q,i_q,i_d,psi_d"  # other column order
    cols = [lines[0].split(",").index(c) for c in header.split(",")]
    rows = [",".join(r.split(",")[k] for k in cols) for r in body]
    (tmp_path / "b.csv").write_text("# comment\n" + header + "\n" + "\n".join(rows) + "\n")
    got = fm.load_flux_map(tmp_path / "b.csv")
    np.testing.assert_allclose(got.psi_d, lin.psi_d)
    np.testing.assert_allclose(got.psi_q, lin.psi_q)


def _npz(tmp_path, name="bad.npz", **over):
    ax = np.array([-100.0, 0.0, 100.0])
    I_d, I_q = np.meshgrid(ax, ax, indexing="ij")
    data = {"i_d": ax, "i_q": ax, "psi_d": PSI_F + L_D * I_d, "psi_q": L_Q * I_q}
    data.update(over)
    path = tmp_path / name
    np.savez(path, **{k: v for k, v in data.items() if v is not None})
    return path


@pytest.mark.parametrize(
    "over, words",
    [
        ({"i_d": np.array([-100.0, 100.0, 0.0])}, ["i_d", "strictly increasing", "100"]),
        ({"i_q": np.array([0.0, 0.0, 1.0])}, ["i_q", "strictly increasing"]),
        ({"psi_d": np.zeros((2, 3))}, ["psi_d", "shape (2, 3)", "(3, 3)"]),
        ({"psi_q": np.ones((3, 3)) * np.nan}, ["psi_q", "non-finite", "i_d = -100"]),
        ({"psi_d": np.tile([[0.1], [0.05], [0.2]], (1, 3))}, ["negative", "L_dd", "psi_d"]),
        ({"psi_q": np.zeros((3, 3))}, ["zero", "L_qq", "psi_q"]),
        ({"psi_q": None}, ["missing", "psi_q"]),
    ],
)
def test_loader_errors_name_file_and_fix(tmp_path, over, words):
    path = _npz(tmp_path, **over)
    with pytest.raises(fm.FluxMapError) as err:
        fm.load_flux_map(path)
    msg = str(err.value)
    assert str(path) in msg
    for w in words:
        assert w in msg, (w, msg)


def test_transposed_table_is_called_out(tmp_path):
    ax_d, ax_q = np.array([-1.0, 0.0, 1.0]), np.array([-1.0, 1.0])
    path = _npz(tmp_path, i_d=ax_d, i_q=ax_q, psi_d=np.zeros((2, 3)), psi_q=np.zeros((2, 3)))
    with pytest.raises(fm.FluxMapError, match="transposed"):
        fm.load_flux_map(path)


def test_csv_errors(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("i_d,i_q,psi_d\n0,0,0.1\n")
    with pytest.raises(fm.FluxMapError, match="lacks column"):
        fm.load_flux_map(p)
    p.write_text("i_d,i_q,psi_d,psi_q\n0,0,0.06,0\n1,0,0.07,0\n0,1,0.06,0.1\n")
    with pytest.raises(fm.FluxMapError, match="full grid"):
        fm.load_flux_map(p)
    p.write_text("i_d,i_q,psi_d,psi_q\n0,0,0.06,0\n0,0,0.06,0\n1,0,0.07,0\n1,1,0.07,0.1\n")
    with pytest.raises(fm.FluxMapError, match="full grid|appears"):
        fm.load_flux_map(p)
    with pytest.raises(fm.FluxMapError, match="not found"):
        fm.load_flux_map(tmp_path / "nope.npz")
    (tmp_path / "m.txt").write_text("")
    with pytest.raises(fm.FluxMapError, match="unknown map format"):
        fm.load_flux_map(tmp_path / "m.txt")


def test_iron_loss_map_matrix_csv(tmp_path):
    p = tmp_path / "fe.csv"
    p.write_text("# base-speed loss\ni_d \\ i_q [A],-100,0,100\n-100,5,4,5\n0,2,1,2\n")
    i_d, i_q, tab = fm.load_iron_loss_map(p)
    np.testing.assert_allclose(i_d, [-100, 0])
    np.testing.assert_allclose(i_q, [-100, 0, 100])
    assert tab.shape == (2, 3) and tab[1, 1] == 1.0
    p.write_text("x,-100,0,100\n-100,5,4,-5\n0,2,1,2\n")
    with pytest.raises(fm.FluxMapError, match=">= 0"):
        fm.load_iron_loss_map(p)


def test_linear_flux_map_rejects_bad_inductance():
    with pytest.raises(fm.FluxMapError, match="L_d > 0"):
        fm.linear_flux_map(PSI_F, -1e-3, L_Q, 100.0)
