"""Drivers (thesis §3.2, Fig 3.2): follow a drive cycle in time, or a road by distance.

Both blocks use one pedal law. From the speed error e = v_ref − v and its integral ξ the
driver wants the acceleration

    a_cmd = a_ff + K_p·e + K_i·ξ,          a_des = clamp(a_cmd, a_dec_max, a_acc_max)

(a_ff: feed-forward from the preview of the target, below), turns it into a force with
his knowledge of the car,

    F = m_eff·a_des + F_res(v, α),   F_res = C_r·m·g·cos α·sat(v/v_ε) + m·g·sin α + ½ρC_dA·v|v|

and into the pedals (thesis: the accelerator pedal θ_p scales the powertrain's maximum
torque; the brake pedal scales the full friction-brake force):

    F ≥ 0: accel = min(F / F_cap(v), 1), brake = 0;   F_cap = min(F_drive_max, P_drive_max/|v|)
    F < 0: brake = min(−F / F_brake_max, 1), accel = 0

Anti-windup (conditional integration): dξ/dt = e, except 0 while a_cmd or a pedal is
at its limit and e pushes further. Standstill: when the target stays at rest (below
v_stop now and at the preview) and |v| < v_stop, the driver holds the brake pedal at
``brake_hold`` (the car does not creep or roll back) and ξ decays with 1/HOLD_DECAY.
Pedal outputs are continuous in F (both are 0 at F = 0): no chattering between them.
With ``Ts`` set the driver is a sampled controller: pedals computed every Ts and held,
the integrals (ξ and the statistics) advanced by forward Euler, ξ ← ξ + Ts·dξ/dt; a
human's pace (0.01–0.1 s) instead of every solver stage, at a fraction of the cost.

``vehicle.driver_cycle`` (speed-based mission): v_ref(t) from a shipped cycle
(``cycle:``, e.g. wltc_class3b) or a CSV (time s, speed m/s). Feed-forward: the slope of
the trace over a window t_smooth centred t_preview ahead,
a_ff = (v_ref(t + t_p + T/2) − v_ref(t + t_p − T/2)) / T (exact on linear pieces, the
preview covers the powertrain lag). Trace statistics (UN GTR No. 15 tolerance ±2 km/h,
±1 s; band precomputed exactly in :func:`speed_plan.tolerance_band`): outside = 1 while
v is outside the band, t_outside = ∫outside dt, e_rms = √(∫e² dt / t).
``vehicle.driver_road`` (distance-based mission): v_ref(x) planned at build time by
:func:`speed_plan.plan_speed` (cornering limit √(a_lat_max/|κ|), v_max, braking points
from a_dec_max, acceleration from a_acc_max and the car's capability; the first lap from
rest, then the periodic lap); a_ff = the plan's acceleration ½·d(v²)/ds at the preview
point x + v·t_preview; v_ref at the car's position. Outputs lap count and the time of the
last completed lap.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from pydantic import PrivateAttr, model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register
from blocksim.blocks.core.sources import check_time, parse_csv, read_cycle
from blocksim.blocks.electrical.grid import axis_index, cell
from blocksim.kernels import interp1_cell, previous_cell

from .road import constant_column, load_road
from .speed_plan import Car, drive_capacity, load_style, plan_speed, road_load, tolerance_band

HOLD_DECAY = 2.0  # 1/s, decay rate of the integral while the brake is held at standstill
NO_LIMIT = 1e9  # m/s^2, the cycle driver's acceleration "limits" (none)


class _DriverParams(BlockParams):
    """What the driver knows of the car, and his controller (shared by both drivers)."""

    m: float = Param(unit="kg", gt=0, description="vehicle mass (vehicle_ref: m)")
    m_rot: float = Param(0.0, unit="kg", ge=0, description="equivalent mass of the rotating "
                         "parts, ΣJ/r² (adds to m for inertia)")
    C_r: float = Param(unit="1", ge=0, description="rolling resistance coefficient")
    C_d: float = Param(unit="1", ge=0, description="drag coefficient")
    A_f: float = Param(unit="m^2", ge=0, description="frontal area")
    rho: float = Param(1.2, unit="kg/m^3", gt=0, description="air density the driver assumes")
    g: float = Param(9.81, unit="m/s^2", gt=0, description="acceleration due to gravity")
    F_drive_max: float = Param(unit="N", gt=0, description="tractive force at full accelerator "
                               "pedal, low speed (n_d·T_max·k_g/r_w)")
    P_drive_max: float = Param(unit="W", gt=0, description="tractive power at full pedal")
    F_brake_max: float = Param(unit="N", gt=0, description="braking force at full brake pedal")
    K_p: float = Param(2.0, unit="1/s", ge=0, description="proportional gain on the speed error")
    K_i: float = Param(1.0, unit="1/s^2", ge=0, description="integral gain on the speed error")
    v_stop: float = Param(0.1, unit="m/s", gt=0, description="speed below which the car "
                          "counts as stopped")
    brake_hold: float = Param(0.3, unit="1", ge=0, le=1, description="brake pedal held at "
                              "standstill")
    Ts: float | None = Param(None, unit="s", gt=0, description="sample period of the driver: "
                             "pedals held between samples, integrals by forward Euler (none: "
                             "continuous, evaluated at every solver stage)")

    def car(self) -> Car:
        return Car(m=self.m, m_eff=self.m + self.m_rot, c_roll=self.C_r * self.m * self.g,
                   mg=self.m * self.g, k_aero=0.5 * self.rho * self.C_d * self.A_f,
                   F_drive_max=self.F_drive_max, P_drive_max=self.P_drive_max,
                   F_brake_max=self.F_brake_max, v_eps=self.v_stop)


def pedal_law(e: float, a_ff: float, xi: float, v: float, alpha: float, hold: bool, q):
    """(accel, brake, a_des, dξ/dt) of the pedal law (module docstring).

    ``q`` is a driver record: the fields of :class:`speed_plan.Car` and of
    :func:`pedal_fields` (K_p, K_i, a_min, a_max, v_stop, brake_hold).
    """
    if hold:
        return 0.0, q.brake_hold, 0.0, -HOLD_DECAY * xi
    a_cmd = a_ff + q.K_p * e + q.K_i * xi
    a_des = min(max(a_cmd, q.a_min), q.a_max)
    F = q.m_eff * a_des + road_load(q, v, alpha)
    accel = 0.0
    brake = 0.0
    if F >= 0.0:
        accel = min(F / drive_capacity(q, v), 1.0)
    else:
        brake = min(-F / q.F_brake_max, 1.0)
    up = a_cmd >= q.a_max or accel >= 1.0
    down = a_cmd <= q.a_min or brake >= 1.0
    dxi = e
    if (up and e > 0.0) or (down and e < 0.0):
        dxi = 0.0
    return accel, brake, a_des, dxi


def pedal_fields(p: _DriverParams, a_min: float, a_max: float) -> dict[str, float]:
    """The pedal law's record fields (the car's and the controller's), flat."""
    return dict(p.car()._asdict(), K_p=p.K_p, K_i=p.K_i, a_min=a_min, a_max=a_max,
                v_stop=p.v_stop, brake_hold=p.brake_hold, Ts=p.Ts or 0.0)


# --------------------------------------------------------------------------------------
# vehicle.driver_cycle
# --------------------------------------------------------------------------------------


class CycleRecord(NamedTuple):
    time: np.ndarray  # s
    speed: np.ndarray  # m/s
    time_index: np.ndarray  # bucket → cell of ``time`` (grid.axis_index)
    time_scale: float  # buckets per s
    band_t: np.ndarray  # s
    band_lo: np.ndarray  # m/s
    band_hi: np.ndarray  # m/s
    band_index: np.ndarray  # bucket → cell of ``band_t``
    band_scale: float  # buckets per s
    t_preview: float  # s
    t_smooth: float  # s
    # the pedal law (pedal_fields): the car as the driver knows it, the controller
    m: float  # kg
    m_eff: float  # kg
    c_roll: float  # N
    mg: float  # N
    k_aero: float  # N*s^2/m^2
    F_drive_max: float  # N
    P_drive_max: float  # W
    F_brake_max: float  # N
    v_eps: float  # m/s
    K_p: float  # 1/s
    K_i: float  # 1/s^2
    a_min: float  # m/s^2 (< 0)
    a_max: float  # m/s^2
    v_stop: float  # m/s
    brake_hold: float  # 1
    Ts: float  # s, sample period (0: continuous)


def trace_speed(p, t: float) -> float:
    """The trace's speed at t (linear, clamped): interp1 of the trace, its cell from the
    bucket index (the same cell, so the same value)."""
    i = cell(p.time, p.time_index, p.time_scale, t)
    return interp1_cell(p.time, p.speed, i, t)


def cycle_command(t, x, u, p):
    v = u[0]
    v_ref = trace_speed(p, t)
    t_c = t + p.t_preview
    h = 0.5 * p.t_smooth
    v_ahead = trace_speed(p, t_c + h)
    a_ff = (v_ahead - trace_speed(p, t_c - h)) / p.t_smooth
    hold = v_ref <= p.v_stop and v_ahead <= p.v_stop and abs(v) < p.v_stop
    e = v_ref - v
    accel, brake, a_des, dxi = pedal_law(e, a_ff, x[0], v, 0.0, hold, p)
    j = cell(p.band_t, p.band_index, p.band_scale, t)  # one search for both edges
    lo = interp1_cell(p.band_t, p.band_lo, j, t)
    hi = interp1_cell(p.band_t, p.band_hi, j, t)
    outside = 1.0 if (v < lo or v > hi) else 0.0
    return accel, brake, v_ref, a_des, dxi, e, outside, lo, hi


def cycle_output(t, x, z, u, p, y):
    accel, brake, v_ref, a_des, _, _, outside, lo, hi = cycle_command(t, x, u, p)
    y[0] = accel
    y[1] = brake
    y[2] = v_ref
    y[3] = a_des
    y[4] = outside
    y[5] = x[2]
    y[6] = math.sqrt(x[1] / t) if t > 0.0 else 0.0
    y[7] = lo
    y[8] = hi


def cycle_derivative(t, x, z, u, p, dx):
    _, _, _, _, dxi, e, outside, _, _ = cycle_command(t, x, u, p)
    dx[0] = dxi
    dx[1] = e * e
    dx[2] = outside


def cycle_output_sampled(t, x, z, u, p, y):
    cycle_output(t, z, z, u, p, y)  # sampled: the three integrals are discrete states


def cycle_update_sampled(t, x, z, u, p):
    _, _, _, _, dxi, e, outside, _, _ = cycle_command(t, z, u, p)
    z[0] += p.Ts * dxi
    z[1] += p.Ts * e * e
    z[2] += p.Ts * outside


def _read_trace(cycle: str | None, file: Path | None) -> tuple[np.ndarray, np.ndarray]:
    if (cycle is None) == (file is None):
        raise ValueError("give exactly one of cycle (a shipped drive cycle) or file (a CSV "
                         "with time in s and speed in m/s)")
    if cycle is not None:
        _, data = read_cycle(cycle)
        source, lines = f"drive cycle {cycle!r}", None
    else:
        path = Path(file)
        source = f"drive-cycle file {str(path)!r}"
        if not path.is_file():
            raise ValueError(f"{source} does not exist (relative paths are taken from the "
                             "diagram file that sets them)")
        header, data, lines = parse_csv(path.read_text(encoding="utf-8-sig"), source)
        if len(header) != 2:
            raise ValueError(f"{source} has {len(header)} columns: it needs two, time (s) "
                             "and speed (m/s)")
    check_time(data[:, 0], source, lines)
    if np.any(data[:, 1] < 0):
        k = int(np.nonzero(data[:, 1] < 0)[0][0])
        at = f"line {lines[k]}" if lines else f"sample {k}"
        raise ValueError(f"{source}: {at} has a negative speed {data[k, 1]:g} m/s; the "
                         "driver drives forward")
    return data[:, 0].copy(), data[:, 1].copy()


def pad_table(t: np.ndarray, *values: np.ndarray, n: int) -> tuple[np.ndarray, ...]:
    """(t, *values) extended to n points: times 1 s apart after the last, values held.

    Interpolation inside the original range finds the same interval and gives bitwise the
    same value; beyond it the held value is what clamping gave before."""
    k = n - t.size
    t_pad = np.r_[t, t[-1] + np.arange(1.0, k + 1.0)]
    return (t_pad, *(np.r_[v, np.full(k, v[-1])] for v in values))


@register("vehicle.driver_cycle")
class DriverCycle(Block):
    """Drive-cycle driver (thesis §3.2, speed-based mission): feed-forward from the
    previewed trace and the road load + PI on the speed error → accelerator and brake
    pedals ∈ [0, 1]; trace statistics against the ±2 km/h / ±1 s band (module docstring).
    """

    class Params(_DriverParams):
        cycle: str | None = Param(None, description="shipped drive cycle, e.g. wltc_class3b")
        file: Path | None = Param(None, description="CSV drive cycle: time (s), speed (m/s)")
        t_preview: float = Param(0.3, unit="s", ge=0, description="look-ahead of the "
                                 "feed-forward (covers the powertrain lag)")
        t_smooth: float = Param(1.0, unit="s", gt=0, description="window of the trace slope")
        band_dt: float = Param(1.0, unit="s", ge=0, description="time tolerance of the band")
        band_dv: float = Param(2.0 / 3.6, unit="m/s", ge=0, description="speed tolerance "
                               "of the band (2 km/h)")
        n_pad: int | None = Param(None, ge=2, description="pad the trace and band tables to "
                                  "this many points (the last value held), so that cycles "
                                  "of different length share one compiled structure (none: "
                                  "as long as the cycle)")

        _trace: tuple = PrivateAttr(())
        _band: tuple = PrivateAttr(())

        @model_validator(mode="after")
        def _load(self):
            time, speed = _read_trace(self.cycle, self.file)
            self._trace = (time, speed)
            self._band = tolerance_band(time, speed, self.band_dt, self.band_dv)
            if self.n_pad is not None:
                n = max(time.size, self._band[0].size)
                if n > self.n_pad:
                    raise ValueError(f"n_pad = {self.n_pad} is shorter than the cycle's tables "
                                     f"({n} points): give at least {n}")
                self._trace = pad_table(time, speed, n=self.n_pad)
                self._band = pad_table(*self._band, n=self.n_pad)
            return self

    inputs = (Port("v", 1, "m/s", "vehicle speed"),)
    outputs = (
        Port("accel", 1, "1", "accelerator pedal θ_p ∈ [0, 1]"),
        Port("brake", 1, "1", "brake pedal ∈ [0, 1]"),
        Port("v_ref", 1, "m/s", "trace speed at t"),
        Port("a_des", 1, "m/s^2", "acceleration the driver asks for"),
        Port("outside", 1, "1", "1 while v is outside the tolerance band"),
        Port("t_outside", 1, "s", "time spent outside the band so far"),
        Port("e_rms", 1, "m/s", "RMS speed error so far"),
        Port("band_lo", 1, "m/s", "lower edge of the tolerance band"),
        Port("band_hi", 1, "m/s", "upper edge of the tolerance band"),
    )
    feedthrough = {"accel": ("v",), "brake": ("v",), "v_ref": (), "a_des": ("v",),
                   "outside": ("v",), "t_outside": (), "e_rms": (), "band_lo": (),
                   "band_hi": ()}

    output = staticmethod(cycle_output)
    derivative = staticmethod(cycle_derivative)

    def __post_init__(self) -> None:
        if self.params.Ts is not None:
            self.output = cycle_output_sampled
            self.derivative = None
            self.update = cycle_update_sampled

    def sample_time(self) -> SampleTime:
        if self.params.Ts is not None:
            return SampleTime.discrete(self.params.Ts)
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 0 if self.params.Ts is not None else 3  # ξ (m), ∫e² dt (m²/s), t_outside (s)

    def n_dstates(self) -> int:
        return 3 if self.params.Ts is not None else 0

    def record(self) -> CycleRecord:
        q = self.params
        time, speed = q._trace
        bt, lo, hi = q._band
        ti, ts = axis_index(time)
        bi, bs = axis_index(bt)
        return CycleRecord(time=time.copy(), speed=speed.copy(), time_index=ti,
                           time_scale=ts, band_t=bt.copy(), band_lo=lo.copy(),
                           band_hi=hi.copy(), band_index=bi, band_scale=bs,
                           t_preview=q.t_preview, t_smooth=q.t_smooth,
                           **pedal_fields(q, -NO_LIMIT, NO_LIMIT))


# --------------------------------------------------------------------------------------
# vehicle.driver_road
# --------------------------------------------------------------------------------------


class RoadDriverRecord(NamedTuple):
    s: np.ndarray  # m, plan grid 0 … L
    s_index: np.ndarray  # bucket → cell of ``s`` (grid.axis_index)
    s_scale: float  # buckets per m
    w_first: np.ndarray  # m²/s², planned v² of the first lap (open road: the road)
    a_first: np.ndarray  # m/s², planned acceleration per grid cell
    w_lap: np.ndarray  # m²/s², planned v² of the following laps
    a_lap: np.ndarray  # m/s²
    d: np.ndarray  # m, road breakpoints (grade for the feed-forward)
    d_index: np.ndarray  # bucket → cell of ``d``
    d_scale: float  # buckets per m
    grade: np.ndarray  # 1
    flat: int  # 1: every grade entry +0 (road.constant_column): alpha = +0 everywhere
    closed: int
    length: float  # m
    step: float  # m, plan grid step
    t_preview: float  # s
    # the pedal law (pedal_fields): the car as the driver knows it, the controller
    m: float  # kg
    m_eff: float  # kg
    c_roll: float  # N
    mg: float  # N
    k_aero: float  # N*s^2/m^2
    F_drive_max: float  # N
    P_drive_max: float  # W
    F_brake_max: float  # N
    v_eps: float  # m/s
    K_p: float  # 1/s
    K_i: float  # 1/s^2
    a_min: float  # m/s^2 (< 0)
    a_max: float  # m/s^2
    v_stop: float  # m/s
    brake_hold: float  # 1
    Ts: float  # s, sample period (0: continuous)


def plan_at(p, x: float):
    """(v, a) of the plan at distance x (first lap, later laps, or beyond an open road):
    v² linear, a held per cell; one cell search (bucket index) for both."""
    if x < 0.0:
        x = 0.0
    if p.closed == 1:
        lap = math.floor(x / p.length)
        s = x - lap * p.length
        i = cell(p.s, p.s_index, p.s_scale, s)
        if lap == 0:
            return (math.sqrt(max(interp1_cell(p.s, p.w_first, i, s), 0.0)),
                    previous_cell(p.s, p.a_first, i, s))
        return (math.sqrt(max(interp1_cell(p.s, p.w_lap, i, s), 0.0)),
                previous_cell(p.s, p.a_lap, i, s))
    if x >= p.length:
        return 0.0, 0.0
    i = cell(p.s, p.s_index, p.s_scale, x)
    return (math.sqrt(max(interp1_cell(p.s, p.w_first, i, x), 0.0)),
            previous_cell(p.s, p.a_first, i, x))


def road_driver_command(xi, u, p):
    pos = u[0]
    v = u[1]
    v_ref, a_ff = plan_at(p, pos)
    v_pre, a_pre = plan_at(p, pos + max(v, 0.0) * p.t_preview)
    target = v_ref
    if v_pre < v_ref:  # braking ahead: follow the plan t_preview early (never later)
        target = v_pre
        a_ff = a_pre
    if p.flat == 1 and pos == pos:
        alpha = 0.0  # the lookup's +0 (and atan(+0) = +0), without it
    else:
        s = pos - p.length * math.floor(pos / p.length) if p.closed == 1 else pos
        grade = interp1_cell(p.d, p.grade, cell(p.d, p.d_index, p.d_scale, s), s)
        alpha = grade if grade == 0.0 else math.atan(grade)  # atan(±0) = ±0
    # the target ahead matters only near standstill: looked up only there
    hold = (abs(v) < p.v_stop
            and plan_at(p, pos + max(v * p.t_preview, p.step))[0] <= p.v_stop)
    return pedal_law(target - v, a_ff, xi, v, alpha, hold, p), v_ref


def _road_outputs(t, xi, z, u, p, y):
    (accel, brake, a_des, _), v_ref = road_driver_command(xi, u, p)
    y[0] = accel
    y[1] = brake
    y[2] = v_ref
    y[3] = a_des
    lap = math.floor(max(u[0], 0.0) / p.length) if p.closed == 1 else 0.0
    y[4] = lap
    y[5] = t - z[1] if lap > z[0] else z[2]  # a lap completed at this instant counts now


def road_driver_output(t, x, z, u, p, y):
    _road_outputs(t, x[0], z, u, p, y)


def road_driver_derivative(t, x, z, u, p, dx):
    (_, _, _, dxi), _ = road_driver_command(x[0], u, p)
    dx[0] = dxi


def road_driver_output_sampled(t, x, z, u, p, y):
    _road_outputs(t, z[3], z, u, p, y)  # sampled: ξ is the fourth discrete state


def road_driver_update(t, x, z, u, p):
    if p.closed == 1:
        lap = math.floor(max(u[0], 0.0) / p.length)
        if lap > z[0]:
            z[2] = t - z[1]  # time of the lap just completed
            z[1] = t
            z[0] = lap


def road_driver_update_sampled(t, x, z, u, p):
    (_, _, _, dxi), _ = road_driver_command(z[3], u, p)
    road_driver_update(t, x, z, u, p)
    z[3] += p.Ts * dxi


@register("vehicle.driver_road")
class DriverRoad(Block):
    """Distance-based driver (thesis §3.2): target speed over the road planned at build
    time from the style's g-g limits and v_max (forward/backward passes, wrapped on a
    closed lap, from rest), tracked with the pedal law (module docstring).
    """

    class Params(_DriverParams):
        file: Path = Param(description="road table (the road block's file)")
        style: str | None = Param(None, description="shipped style: aggressive, normal, "
                                  "defensive (diagrams/params/drivers/)")
        style_file: Path | None = Param(None, description="another style file (parameter "
                                        "file with a_acc_max, a_dec_max, a_lat_max, ...)")
        K_i: float = Param(0.0, unit="1/s^2", ge=0, description="integral gain on the speed "
                           "error (default none: the plan is at the style's limits, an "
                           "integral would carry the car past them)")
        v_max: float = Param(unit="m/s", gt=0, description="maximum speed (thesis 150 km/h)")
        v_start: float = Param(0.0, unit="m/s", ge=0, description="speed at x = 0 (rest)")
        ds: float = Param(0.5, unit="m", gt=0, description="plan grid step")
        t_preview: float = Param(0.3, unit="s", ge=0, description="look-ahead of the "
                                 "feed-forward (covers the powertrain lag)")

        _plan: tuple = PrivateAttr(())

        @model_validator(mode="after")
        def _plan_profile(self):
            style = load_style(self.style, self.style_file)
            road = load_road(self.file)
            plan = plan_speed(road, style, self.v_max, self.car(), self.ds, self.v_start)
            self._plan = (style, road, plan)
            return self

    inputs = (
        Port("x", 1, "m", "distance travelled"),
        Port("v", 1, "m/s", "vehicle speed"),
    )
    outputs = (
        Port("accel", 1, "1", "accelerator pedal θ_p ∈ [0, 1]"),
        Port("brake", 1, "1", "brake pedal ∈ [0, 1]"),
        Port("v_ref", 1, "m/s", "planned speed at the car's position"),
        Port("a_des", 1, "m/s^2", "acceleration the driver asks for"),
        Port("lap", 1, "1", "completed laps (closed lap; 0 on an open road)"),
        Port("lap_time", 1, "s", "time of the last completed lap (0 before)"),
    )
    feedthrough = {"accel": ("x", "v"), "brake": ("x", "v"), "v_ref": ("x",),
                   "a_des": ("x", "v"), "lap": ("x",), "lap_time": ("x",)}

    output = staticmethod(road_driver_output)
    derivative = staticmethod(road_driver_derivative)
    update = staticmethod(road_driver_update)

    def __post_init__(self) -> None:
        if self.params.Ts is not None:
            self.output = road_driver_output_sampled
            self.derivative = None
            self.update = road_driver_update_sampled

    def sample_time(self) -> SampleTime:
        if self.params.Ts is not None:
            return SampleTime.discrete(self.params.Ts)
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 0 if self.params.Ts is not None else 1  # ξ (m)

    def n_dstates(self) -> int:
        # laps counted, start time of the current lap, last lap time (, ξ when sampled)
        return 4 if self.params.Ts is not None else 3

    def record(self) -> RoadDriverRecord:
        q = self.params
        style, road, plan = q._plan
        h = plan.s[1] - plan.s[0]

        def accel(w):
            return np.r_[np.diff(w) / (2.0 * h), 0.0]

        si, ss = axis_index(plan.s)
        di, ds = axis_index(road.distance)
        return RoadDriverRecord(
            s=plan.s.copy(), s_index=si, s_scale=ss, w_first=plan.w_first.copy(),
            a_first=accel(plan.w_first), w_lap=plan.w_lap.copy(), a_lap=accel(plan.w_lap),
            d=road.distance.copy(), d_index=di, d_scale=ds, grade=road.grade.copy(),
            flat=int(constant_column(road.grade) and road.grade[0] == 0.0),
            closed=int(road.closed), length=float(road.length),
            step=float(h), t_preview=q.t_preview,
            **pedal_fields(q, style.a_dec_max, style.a_acc_max),
        )
