"""Build-time planning of the drivers (ordinary Python): driver styles, the distance-based
target-speed profile and the drive-cycle tolerance band.

Driver style (thesis §3.2, Fig 3.2, a g-g diagram): the accelerations a driver accepts,
longitudinal a_x ∈ [a_dec_max, a_acc_max] (a_dec_max < 0: a deceleration is a negative
acceleration, as in Fig 3.2) and lateral |a_y| ≤ a_lat_max, combined on the superellipse

    (a_x / a_x,lim)^n + (|a_y| / a_lat_max)^n ≤ 1      n = gg_exponent ≥ 1

(n = 2: friction ellipse, n = 1: diamond; a_x,lim = a_acc_max or |a_dec_max|). Shipped
styles are parameter files ``diagrams/params/drivers/<name>.yaml``.

Target speed over distance (a quasi-steady-state lap-time simulation): on a grid s_i of
step h ≤ ds over the road, with w = v²,

    w_lim,i = min(v_max², a_lat_max / |κ_i|)                         cornering limit
    w_i+1  ≤ w_i + 2·h·a_acc(v_i, κ_i, α_i)                          forward pass
    w_i    ≤ w_i+1 + 2·h·a_brk(v_i+1, κ_i+1)                         backward pass

    a_acc = g_n(v²|κ|) · max(0, min(a_acc_max, (F_cap(v) − F_res(v, α)) / m_eff))
    a_brk = g_n(v²|κ|) · |a_dec_max|,   g_n(a_y) = (1 − (a_y/a_lat_max)^n)^(1/n)

F_cap(v) = min(F_drive_max, P_drive_max/|v|) is what the car can push (so the plan is
feasible), F_res the road load. w is linear in s wherever the acceleration is constant,
so on straights the braking curve is exact: braking for a corner at speed v_c from v_max
starts (v_max² − v_c²)/(2·|a_dec_max|) before the corner's first point at v_c. A closed
lap is planned periodic: both passes run once round the lap from its slowest point
(where the cornering limit is always active), then the first lap from ``v_start`` (rest)
is the forward pass capped by the periodic profile. An open road ends at standstill.

Drive-cycle tolerance (UN GTR No. 15 / WLTP, ±2 km/h and ±1 s): at time t the speed must
lie within [min over [t − 1 s, t + 1 s] of the trace − 2 km/h, max over that window +
2 km/h]. For a piecewise-linear trace both bounds are piecewise linear; their exact
breakpoints are computed here, so a linear lookup in the kernel is exact.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from blocksim.kernels import cos0, sat_ratio, sin0
from blocksim.yamlio import safe_load

from .road import RoadProfile

STYLES_PACKAGE = "blocksim.diagrams"
STYLES_FOLDER = ("params", "drivers")


class DriverStyle(BaseModel):
    """Acceleration limits of a driving style (the ``parameters:`` of a style file)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    a_acc_max: float  # m/s^2, > 0
    a_dec_max: float  # m/s^2, < 0
    a_lat_max: float  # m/s^2, > 0
    gg_exponent: float = 2.0  # 1 (diamond) … 2 (ellipse) … large (box)

    @model_validator(mode="after")
    def _check(self) -> DriverStyle:
        if not self.a_acc_max > 0:
            raise ValueError(f"a_acc_max must be positive (m/s^2), got {self.a_acc_max}")
        if not self.a_dec_max < 0:
            raise ValueError(
                f"a_dec_max must be negative: a deceleration is a negative acceleration "
                f"(thesis Fig 3.2); got {self.a_dec_max}, write {-abs(self.a_dec_max)}")
        if not self.a_lat_max > 0:
            raise ValueError(f"a_lat_max must be positive (m/s^2), got {self.a_lat_max}")
        if not self.gg_exponent >= 1:
            raise ValueError(f"gg_exponent must be >= 1 (1 diamond, 2 ellipse), got "
                             f"{self.gg_exponent}")
        return self


def style_names() -> list[str]:
    folder = resources.files(STYLES_PACKAGE).joinpath(*STYLES_FOLDER)
    return sorted(f.name[:-5] for f in folder.iterdir() if f.name.endswith(".yaml"))


def load_style(name: str | None = None, path: str | Path | None = None) -> DriverStyle:
    """A shipped style by name or a style file (blocksim parameter file) by path."""
    if (name is None) == (path is None):
        raise ValueError("give exactly one of style (a shipped name) or style_file (a path)")
    if name is not None:
        if name not in style_names():
            raise ValueError(f"unknown driver style {name!r}; shipped: {', '.join(style_names())}")
        text = resources.files(STYLES_PACKAGE).joinpath(*STYLES_FOLDER, f"{name}.yaml").read_text()
        source = f"driver style {name!r}"
    else:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"style file {path} does not exist")
        text = path.read_text()
        source = f"style file {path}"
    raw = safe_load(text)
    if not isinstance(raw, dict) or not isinstance(raw.get("parameters"), dict):
        raise ValueError(f"{source} must be a blocksim parameter file with a 'parameters:' "
                         "mapping (a_acc_max, a_dec_max, a_lat_max, ...)")
    try:
        return DriverStyle(**raw["parameters"])
    except ValidationError as exc:
        msgs = "; ".join(e["msg"].removeprefix("Value error, ") + (
            f" ({'.'.join(map(str, e['loc']))})" if e["loc"] else "") for e in exc.errors())
        raise ValueError(f"{source}: {msgs}") from None


class Car(NamedTuple):
    """What the driver knows of the car (also the kernels' road-load model)."""

    m: float  # kg, vehicle mass (grade and rolling resistance)
    m_eff: float  # kg, mass + equivalent mass of the rotating parts (inertia)
    c_roll: float  # N, C_r·m·g (times cos α and the direction of motion)
    mg: float  # N, m·g (times sin α)
    k_aero: float  # N·s²/m², ½·ρ·C_d·A
    F_drive_max: float  # N
    P_drive_max: float  # W
    F_brake_max: float  # N
    v_eps: float  # m/s, rolling-resistance sign smoothed over |v| < v_eps


def road_load(car: Car, v: float, alpha: float) -> float:
    """F_res = C_r·m·g·cos α·sat(v/v_eps) + m·g·sin α + ½ρC_dA·v·|v|  [N] (kernel-callable)."""
    sat = sat_ratio(v, car.v_eps)
    return car.c_roll * cos0(alpha) * sat + car.mg * sin0(alpha) + car.k_aero * v * abs(v)


def drive_capacity(car: Car, v: float) -> float:
    """F_cap = min(F_drive_max, P_drive_max/|v|)  [N] (kernel-callable)."""
    av = abs(v)
    if av * car.F_drive_max <= car.P_drive_max:
        return car.F_drive_max
    return car.P_drive_max / av


class SpeedPlan(NamedTuple):
    s: np.ndarray  # m, grid 0 … L
    w_first: np.ndarray  # m²/s², v² of the first lap (from v_start), or of the open road
    w_lap: np.ndarray  # m²/s², v² of the periodic lap (closed) — equals w_first if open


def _gg(w: float, kappa: float, style: DriverStyle) -> float:
    ratio = w * kappa / style.a_lat_max
    if ratio >= 1.0:
        return 0.0
    n = style.gg_exponent
    return (1.0 - ratio**n) ** (1.0 / n)


def _a_acc(w: float, kappa: float, alpha: float, style: DriverStyle, car: Car) -> float:
    v = math.sqrt(w)
    push = (drive_capacity(car, v) - road_load(car, v, alpha)) / car.m_eff
    return _gg(w, kappa, style) * max(0.0, min(style.a_acc_max, push))


def _forward(w: np.ndarray, cap: np.ndarray, kappa, alpha, h, style, car) -> None:
    for i in range(1, w.shape[0]):
        w[i] = min(cap[i], w[i - 1] + 2.0 * h * _a_acc(w[i - 1], kappa[i - 1], alpha[i - 1],
                                                       style, car))


def _backward(w: np.ndarray, kappa, h, style) -> None:
    dec = -style.a_dec_max
    for i in range(w.shape[0] - 2, -1, -1):
        w[i] = min(w[i], w[i + 1] + 2.0 * h * _gg(w[i + 1], kappa[i + 1], style) * dec)


def plan_speed(road: RoadProfile, style: DriverStyle, v_max: float, car: Car,
               ds: float = 0.5, v_start: float = 0.0) -> SpeedPlan:
    """Target speed v(s)² over the road (module docstring); grid step L/ceil(L/ds)."""
    if not (v_max > 0 and ds > 0 and v_start >= 0):
        raise ValueError("v_max and ds must be positive and v_start >= 0")
    L = road.length
    if not L > 0:
        raise ValueError(f"{road.source}: a distance-based mission needs a road ending at "
                         "a positive distance")
    n = max(2, math.ceil(L / ds))
    s = np.linspace(0.0, L, n + 1)
    h = L / n
    kappa = np.abs(road.at(s, "curvature"))
    alpha = np.arctan(road.at(s, "grade"))
    with np.errstate(divide="ignore"):
        w_lim = np.minimum(v_max**2, np.where(kappa > 0, style.a_lat_max / kappa, np.inf))
    if not road.closed:
        cap = w_lim.copy()
        cap[0] = min(cap[0], v_start**2)
        cap[-1] = 0.0  # stop at the end of the road
        w = cap.copy()
        _forward(w, cap, kappa, alpha, h, style, car)
        _backward(w, kappa, h, style)
        return SpeedPlan(s, w, w.copy())
    # periodic: start at the slowest point of the ring (points 0 … n−1; point n is point 0)
    i0 = int(np.argmin(w_lim[:-1]))
    ring = np.r_[np.arange(i0, n), np.arange(0, i0 + 1)]
    w = w_lim[ring].copy()
    _forward(w, w_lim[ring], kappa[ring], alpha[ring], h, style, car)
    _backward(w, kappa[ring], h, style)
    w_lap = np.empty(n + 1)
    w_lap[ring[:-1]] = w[:-1]
    w_lap[n] = w_lap[0]
    w_first = w_lap.copy()
    w_first[0] = min(w_first[0], v_start**2)
    _forward(w_first, w_lap, kappa, alpha, h, style, car)
    return SpeedPlan(s, w_first, w_lap)


def tolerance_band(time: np.ndarray, speed: np.ndarray, dt: float = 1.0,
                   dv: float = 2.0 / 3.6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, lower, upper): the exact breakpoints of the speed tolerance band of a trace.

    upper(t) = max of the trace over [t − dt, t + dt] + dv, lower(t) = min − dv, with
    the trace held before its first and after its last sample. Between breakpoints of
    {t_k ± dt} the window holds a fixed set of samples and its two ends move linearly,
    so each bound is the max (min) of a constant and two lines; adding their crossings
    makes both bounds linear between consecutive returned times.
    """
    time = np.asarray(time, dtype=float)
    speed = np.asarray(speed, dtype=float)

    def v_at(t):
        return np.interp(t, time, speed)

    base = np.unique(np.r_[time - dt, time + dt, time])  # beyond it the band is constant
    pts = [base]
    for a, b in zip(base[:-1], base[1:], strict=True):
        m = 0.5 * (a + b)
        i0 = np.searchsorted(time, m - dt, "right")
        i1 = np.searchsorted(time, m + dt, "left")
        lines = [(v_at(a - dt), v_at(b - dt)), (v_at(a + dt), v_at(b + dt))]
        consts = [speed[i0:i1].max(), speed[i0:i1].min()] if i1 > i0 else []
        pairs = [(lines[0], lines[1])] + [(ln, (c, c)) for ln in lines for c in consts]
        for (p0, p1), (q0, q1) in pairs:
            d0, d1 = p0 - q0, p1 - q1
            if d0 * d1 < 0:  # the two cross strictly inside (a, b)
                pts.append(np.array([a + (b - a) * d0 / (d0 - d1)]))
    t = np.unique(np.concatenate(pts))
    lo = np.empty_like(t)
    hi = np.empty_like(t)
    ends = np.c_[v_at(t - dt), v_at(t + dt)]
    j0 = np.searchsorted(time, t - dt, "left")
    j1 = np.searchsorted(time, t + dt, "right")
    for k in range(t.shape[0]):
        inside = speed[j0[k]:j1[k]]
        hi[k] = max(ends[k].max(), inside.max()) if inside.size else ends[k].max()
        lo[k] = min(ends[k].min(), inside.min()) if inside.size else ends[k].min()
    return t, lo - dv, hi + dv
