"""The vehicle kernels' fast paths give bitwise the values of what they replace.

Reference: blocksim.kernels.interp1 (bisection), the zero-order hold on find_interval's
cell, the clamped quotient min(max(v/eps, −1), 1). Points: every breakpoint and its
neighbouring doubles, midpoints, random points, before the first and after the last
breakpoint, ±inf and nan; axes: every shipped drive cycle (uniform, 1 s), the WLTC class
3b tolerance band (non-uniform), the road driver's plan grid (linspace), the lap's road
breakpoints; in Python and compiled.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from blocksim.blocks.core.sources import cycle_names, read_cycle
from blocksim.blocks.electrical.grid import axis_index, cell
from blocksim.blocks.vehicle import capability_table as ct
from blocksim.blocks.vehicle.battery import Battery, battery_state
from blocksim.blocks.vehicle.driver import DriverRoad, pad_table
from blocksim.blocks.vehicle.road import Road, constant_column, load_road, road_output
from blocksim.blocks.vehicle.speed_plan import tolerance_band
from blocksim.kernels import (
    cos0,
    find_interval,
    interp1,
    interp1_cell,
    previous_cell,
    sat_ratio,
    sin0,
)

ROOT = Path(__file__).parents[4]
ROADS = ROOT / "diagrams" / "params" / "roads"
LAP = ROADS / "lap_2200m.csv"


def bits(v: float) -> bytes:
    return np.float64(v).tobytes()


def held(axis: np.ndarray, values: np.ndarray, v: float) -> float:
    """The zero-order hold the road and the road driver used (end values outside)."""
    if v >= axis[-1]:
        return values[-1]
    if v <= axis[0]:
        return values[0]
    return values[find_interval(axis, v)]


def points(axis: np.ndarray, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    span = axis[-1] - axis[0]
    return np.r_[axis, np.nextafter(axis, -np.inf), np.nextafter(axis, np.inf),
                 0.5 * (axis[1:] + axis[:-1]), rng.uniform(axis[0] - 0.1 * span,
                                                           axis[-1] + 0.1 * span, 500),
                 axis[0] - 1.0, axis[-1] + 1.0, -np.inf, np.inf, np.nan]


def axes() -> dict[str, np.ndarray]:
    out = {}
    for name in cycle_names():
        t = read_cycle(name)[1][:, 0]
        out[f"cycle {name}"] = t
    _, data = read_cycle("wltc_class3b")
    band = tolerance_band(data[:, 0], data[:, 1])[0]
    out["band wltc_class3b"] = band
    out["padded trace"] = pad_table(data[:, 0], data[:, 1], n=2048)[0]
    out["plan grid (linspace)"] = np.linspace(0.0, 2200.0, 4401)
    out["lap road"] = load_road(LAP).distance
    return out


AXES = axes()


@pytest.mark.parametrize("name", sorted(AXES))
def test_cell_then_interp1_cell_is_interp1_bitwise(name):
    axis = AXES[name]
    values = np.sin(0.37 * np.arange(axis.size)) * 10.0 + 20.0
    index, scale = axis_index(axis)
    for v in points(axis):
        i = cell(axis, index, scale, v)
        assert bits(interp1_cell(axis, values, i, v)) == bits(interp1(axis, values, v)), v
        assert bits(previous_cell(axis, values, i, v)) == bits(held(axis, values, v)), v


def test_compiled_lookups_equal_python(njit_tree):
    axis = AXES["band wltc_class3b"]
    values = np.cos(0.1 * np.arange(axis.size))
    index, scale = axis_index(axis)

    def both(v):
        i = cell(axis, index, scale, v)
        return interp1_cell(axis, values, i, v), previous_cell(axis, values, i, v)

    comp = njit_tree(both)
    for v in points(axis, seed=2):
        a, b = comp(v), both(v)
        assert bits(a[0]) == bits(b[0]) and bits(a[1]) == bits(b[1]), v


def test_sat_ratio_is_the_clamped_quotient_bitwise(njit_tree):
    comp = njit_tree(sat_ratio)
    eps = 0.1
    vs = [0.0, -0.0, eps, -eps, np.nextafter(eps, 0), np.nextafter(eps, 1), -np.nextafter(eps, 0),
          0.05, -0.07, 3.0, -3.0, math.inf, -math.inf, math.nan, 1e-300]
    for v in vs:
        ref = min(max(v / eps, -1.0), 1.0)
        assert bits(sat_ratio(v, eps)) == bits(ref), v
        assert bits(comp(v, eps)) == bits(ref), v


def test_capability_cell_by_product_and_plateau_are_interp1_bitwise(njit_tree):
    """capability_at (cell guessed by |w|·scale, T_0 below the plateau) is interp1 on the
    grid and the constant-power law beyond it, as capability_torque was."""
    w = np.linspace(0.0, 1260.0, 129)
    T = np.minimum(190.0, 190.0 * 206.71875 / np.maximum(w, 1e-9) ** 0.8 * 206.71875 ** -0.2)
    T[:22] = 190.0  # a plateau, then a falling curve, as the machine's
    scale, flat = ct.capability_scale(w), ct.capability_flat(w, T)
    assert flat == w[21] and ct.capability_flat(w, np.arange(129.0)) == 0.0
    comp = njit_tree(ct.capability_at)
    for v in np.r_[points(w)[:-1], -points(w)[:-1]]:  # (nan: no cell, as before)
        a = abs(v)
        ref = interp1(w, T, a) if a < w[-1] else (T[-1] * w[-1] / a if a > w[-1] else T[-1])
        for got in (ct.capability_at(w, T, scale, flat, v), comp(w, T, scale, flat, v),
                    ct.capability_at(w, T, scale, 0.0, v), ct.capability_torque(w, T, v)):
            assert bits(got) == bits(ref), v


def test_constant_column():
    assert constant_column(np.array([1.0, 1.0, 1.0]))
    assert constant_column(np.array([0.0, 0.0]))
    assert not constant_column(np.array([-0.0, -0.0]))  # −0 + w·0 is +0
    assert not constant_column(np.array([0.0, -0.0]))
    assert not constant_column(np.array([1.0, 1.0 + 1e-16 * 4]))


def _road(file: Path, **kw) -> Road:
    return Road("road", Road.Params(file=file, l_f=1.35, L_wb=2.7, **kw))


@pytest.mark.parametrize("file, mu, lines", [(LAP, 1, 0), (ROADS / "straight_dry.yaml", 1, 1),
                                             (ROADS / "ice_patch.yaml", 0, 1)])
def test_road_constant_columns_give_the_lookups_values(file, mu, lines):
    rec = _road(file).record()
    assert (rec.mu_const, rec.lines_const) == (mu, lines)
    general = rec._replace(mu_const=0, lines_const=0)
    length = rec.length
    nan = [] if rec.closed else [math.nan]  # (a lap's x mod L has no nan: as before)
    for x in np.r_[np.linspace(-10.0, 3.0 * length, 2001), 0.0, length, nan]:
        y1, y2 = np.zeros(7), np.zeros(7)
        road_output(0.0, None, None, np.array([x]), rec, y1)
        road_output(0.0, None, None, np.array([x]), general, y2)
        assert y1.tobytes() == y2.tobytes(), x


def test_battery_constant_voltage_is_the_lookups_value():
    b = Battery("bat", Battery.Params(model="rint", V_oc=360.0, R=0.06, E_kWh=40.0, SOC0=0.8))
    rec = b.record()
    assert rec.V_const == 1
    general = rec._replace(V_const=0)
    q = rec.Q_cap
    for x in (0.0, -1.0, 0.5 * q, q, 2.0 * q, math.inf, math.nan):
        for P in (-5e4, 0.0, 2e4):
            a = battery_state(np.array([x]), np.array([P]), rec)
            b_ = battery_state(np.array([x]), np.array([P]), general)
            assert np.array(a).tobytes() == np.array(b_).tobytes(), (x, P)
    table = Battery("bat", Battery.Params(model="rint", V_oc_soc=[0.0, 1.0],
                                          V_oc_values=[330.0, 400.0], R=0.06, Q_Ah=100.0,
                                          SOC0=0.5)).record()
    assert table.V_const == 0


def test_road_driver_plan_lookups_on_the_lap():
    """The driver's plan (v, a) by the bucket index is the bisection's, lap after lap."""
    from blocksim.blocks.vehicle.driver import plan_at

    m = 1745.0
    d = DriverRoad("drv", DriverRoad.Params(file=LAP, style="normal", v_max=150 / 3.6, m=m,
                                            C_r=0.009, C_d=0.3, A_f=2.168, F_drive_max=7700.0,
                                            P_drive_max=2e5, F_brake_max=17000.0))
    p = d.record()
    for x in np.r_[points(p.s)[:-3], points(p.s)[:-3] + p.length, 5.5 * p.length]:
        xx = max(x, 0.0)
        lap = math.floor(xx / p.length)
        s = xx - lap * p.length
        w, a = (p.w_first, p.a_first) if lap == 0 else (p.w_lap, p.a_lap)
        ref = (math.sqrt(max(interp1(p.s, w, s), 0.0)), held(p.s, a, s))
        got = plan_at(p, x)
        assert bits(got[0]) == bits(ref[0]) and bits(got[1]) == bits(ref[1]), x


def test_steer_brake_fast_paths_are_bitwise_the_full_computation(njit_tree):
    """While β = 0 the kernel takes R = req without regen_limit, and two motors at one
    speed share one lookup: the same bits as R = min(req, regen_limit) per motor and the
    divisions by k_g it skips (reference below)."""
    from blocksim.blocks.vehicle.steer_brake import SteerBrake, regen_limit, steer_brake_output
    from blocksim.model import load_parameters

    ref = load_parameters(ROOT / "diagrams" / "params" / "brake_powertrain_ref.yaml")
    p = SteerBrake("sb", SteerBrake.Params(
        machine=ROOT / "diagrams" / "params" / "machine_ref.yaml", v_dc=ref["v_dc_drive"],
        margin=ref["margin_drive"], k_g=ref["k_g_vehicle"], eta_g=0.97,
        T_brake_max=ref["T_brake_max"], front_share=ref["brake_front_share"],
        P_charge_max=ref["P_charge_max"], w_fade_lo=ref["w_regen_lo"],
        w_fade_hi=ref["w_regen_hi"], T_regen_free=ref["T_regen_free"])).record()

    def reference(u):
        acc, beta = min(max(u[0], 0.0), 1.0), min(max(u[1], 0.0), 1.0)
        if p.override == 1 and beta > 0.0:
            acc = 0.0
        D = beta * p.T_brake_max
        req = min(D, max(p.T_free, (1.0 - p.front_share) * D)) / p.n_d
        y, R_sum, P_sum = np.zeros(2), 0.0, 0.0
        for j in range(2):
            cap = ct.capability_torque(p.cap_w, p.cap_T, u[2 + j])
            R = min(req, regen_limit(u[2 + j], cap, p))
            y[j] = acc * cap - R * p.eta_g / p.k_g
            R_sum += R
            P_sum -= R * u[2 + j] / p.k_g
        return np.r_[y, -R_sum, P_sum]

    comp = njit_tree(steer_brake_output)
    for w in (-300.0, -1.0, -0.0, 0.0, 5.0, p.w_lo, p.w_hi, 150.0, 400.0, 1000.0, 2000.0):
        for acc in (0.0, 0.4, 1.0):
            for beta in (0.0, -0.0, -0.5, 1e-9, 0.3, 1.0):
                for w2 in (w, -w, 0.7 * w):  # one speed: one lookup for both motors
                    u = np.array([acc, beta, w, w2])
                    want = reference(u)
                    for f in (steer_brake_output, comp):
                        y = np.zeros(9)
                        f(0.0, None, None, u, p, y)
                        assert np.r_[y[:2], y[6], y[8]].tobytes() == want.tobytes(), (u, f)


def _curves():
    from blocksim.blocks.vehicle.powertrain import MotorSimple

    motor = MotorSimple("m", MotorSimple.Params(
        machine=ROOT / "diagrams" / "params" / "machine_ref.yaml", v_dc=360.0, k_g=7.0,
        tau=0.005, eta_m=0.92)).record()
    w = np.linspace(0.0, 900.0, 61)
    w[1:-1] *= 1.0 + 1e-10 * np.sin(np.arange(1.0, 60.0))  # uniform to 1e-9, as a map's
    bumpy = 100.0 + 30.0 * np.cos(w / 50.0)  # not monotonic
    return {"machine": (motor.cap_w, motor.cap_T), "map-like": (w, bumpy)}


@pytest.mark.parametrize("name", ["machine", "map-like"])
def test_capability_clamp_is_the_clamp_by_the_interpolated_curve_bitwise(name, njit_tree):
    w_axis, T_axis = _curves()[name]
    scale, flat = ct.capability_scale(w_axis), ct.capability_flat(w_axis, T_axis)
    floor = ct.capability_floor(w_axis, T_axis)
    comp = njit_tree(ct.capability_clamp)
    rng = np.random.default_rng(3)
    ws = np.r_[points(w_axis)[:-1], rng.uniform(-1.2, 1.2, 300) * w_axis[-1]]
    for w in ws:
        cap = ct.capability_torque(w_axis, T_axis, w)
        for v in (0.0, -0.0, 0.5 * cap, -0.9 * cap, cap, -cap, np.nextafter(cap, 0.0),
                  np.nextafter(cap, np.inf), -np.nextafter(cap, np.inf), 1.01 * cap, 1e4,
                  -1e4, rng.uniform(-cap, cap), math.nan):
            want = min(max(v, -cap), cap)
            for f in (ct.capability_clamp, comp):
                assert bits(f(w_axis, T_axis, scale, flat, floor, w, v)) == bits(want), (w, v)


def test_drivers_road_load_on_a_flat_road_skips_cos_and_sin_bitwise(njit_tree):
    from blocksim.blocks.vehicle.speed_plan import Car, road_load

    car = Car(m=1745.0, m_eff=1800.0, c_roll=154.0, mg=17118.45, k_aero=0.39, F_drive_max=7e3,
              P_drive_max=2e5, F_brake_max=17e3, v_eps=0.1)
    comp = njit_tree(road_load)
    for v in (0.0, -0.0, 0.05, -0.05, 0.1, -0.1, 3.0, -2.0, 40.0, math.nan):
        for alpha in (0.0, -0.0, 0.03, -0.05):
            sat = min(max(v / car.v_eps, -1.0), 1.0)
            want = (car.c_roll * math.cos(alpha) * sat + car.mg * math.sin(alpha)
                    + car.k_aero * v * abs(v))
            assert bits(road_load(car, v, alpha)) == bits(want), (v, alpha)
            assert bits(comp(car, v, alpha)) == bits(want), (v, alpha)


def test_road_driver_on_a_flat_road_skips_the_grade_lookup_bitwise():
    from blocksim.blocks.vehicle.driver import road_driver_command

    d = DriverRoad("drv", DriverRoad.Params(file=LAP, style="normal", v_max=150 / 3.6,
                                            m=1745.0, C_r=0.009, C_d=0.3, A_f=2.168,
                                            F_drive_max=7700.0, P_drive_max=2e5,
                                            F_brake_max=17000.0))
    p = d.record()
    assert p.flat == 1
    general = p._replace(flat=0)
    rng = np.random.default_rng(5)
    for pos in np.r_[rng.uniform(-5.0, 3.0 * p.length, 400), 0.0, p.length]:
        for v in (0.0, 0.05, -0.05, 3.0, 25.0):
            for xi in (0.0, -0.3, 2.0):
                u = np.array([pos, v])
                a, b = road_driver_command(xi, u, p), road_driver_command(xi, u, general)
                assert np.array([*a[0], a[1]]).tobytes() == np.array([*b[0], b[1]]).tobytes()


def test_tyre_without_load_sensitivity_skips_its_factor_bitwise(njit_tree):
    """p_Dx2 = 0: D = μ·Fz, the bits of μ·Fz·(1 + 0·(Fz − Fz0)/Fz0) (reference below)."""
    from blocksim.blocks.vehicle.tyre import Tyre, magic_formula, tyre_force

    p = Tyre("t", Tyre.Params(r=0.343, sigma=0.3)).record()
    assert p.p_Dx2 == 0.0

    def reference(u_def, w, v, Fz, mu):
        kap = min(max(u_def * p.inv_sigma, -p.kappa_max), p.kappa_max)
        if Fz <= 0.0 or mu <= 0.0:
            return 0.0, kap
        D = mu * Fz * (1.0 + p.p_Dx2 * (Fz - p.Fz0) / p.Fz0)
        if abs(v) < p.v_low:
            k_low = p.c_low * 0.5 * (1.0 + math.cos(math.pi * abs(v) / p.v_low))
            kap = min(max(kap + k_low * (p.r * w - v) / (p.B * p.C * D), -p.kappa_max),
                      p.kappa_max)
        return magic_formula(kap, p.B, p.C, p.E, D), kap

    comp = njit_tree(tyre_force)
    for Fz in (-10.0, 0.0, 1.0, 4300.0, 9000.0):
        for mu in (0.0, 0.3, 1.0):
            for v in (0.0, 0.4, -0.7, 20.0):
                for u_def in (-0.5, -0.01, 0.0, 0.004, 1.0):
                    w = (v + 0.3) / p.r
                    want = reference(u_def, w, v, Fz, mu)
                    for f in (tyre_force, comp):
                        got = f(u_def, w, v, Fz, mu, p)
                        assert bits(got[0]) == bits(want[0]) and bits(got[1]) == bits(want[1])


def test_sin0_cos0_are_sin_and_cos_bitwise(njit_tree):
    s, c = njit_tree(sin0), njit_tree(cos0)
    for a in (0.0, -0.0, 5e-324, -1e-300, 0.03, -0.7, 3.0, 1e10):
        for f, ref in ((sin0, math.sin), (s, math.sin), (cos0, math.cos), (c, math.cos)):
            assert bits(f(a)) == bits(ref(a)), (f, a)
    assert sin0(math.nan) != sin0(math.nan) and c(math.nan) != c(math.nan)
