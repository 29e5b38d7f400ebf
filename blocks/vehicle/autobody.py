"""Autobody: longitudinal motion of the car with pitch/heave load transfer between axles.

| port          | dir | unit   | depends on               | meaning                             |
|---------------|-----|--------|--------------------------|-------------------------------------|
| Fx_fl … Fx_rr | in  | N      |                          | tyre forces (road on tyre, + fwd)   |
| rho           | in  | kg/m^3 |                          | air density                         |
| v_wind        | in  | m/s    |                          | wind speed (+ = tail wind)          |
| alpha         | in  | rad    |                          | grade angle at the COG (+ uphill)   |
| v             | out | m/s    | — (state)                | speed                               |
| x             | out | m      | — (state)                | distance travelled by the COG       |
| a             | out | m/s^2  | Fx_*, rho, v_wind, alpha | acceleration dv/dt                  |
| Fz_front      | out | N      | — (states)               | normal load per front wheel         |
| Fz_rear       | out | N      | — (states)               | normal load per rear wheel          |
| F_aero        | out | N      | rho, v_wind              | aerodynamic drag (+ resists motion) |
| F_grade       | out | N      | alpha                    | grade force m·g·sin α (+ resists)   |
| pitch         | out | rad    | — (state)                | body pitch θ (+ nose up)            |
| heave         | out | m      | — (state)                | body heave z (+ up, from static)    |

All ports have width 1.

``vehicle.autobody`` (thesis §3.1, eqs 3.1-3.4, 3.10, 3.14). States v, x, z, ż, θ, θ̇::

    m·dv/dt = ΣFx − F_aero − F_grade
    F_aero  = ½·ρ·C_d·A_f·v_a·|v_a|,  v_a = v − v_wind;   F_grade = m·g·sin α
    L_f,r   = ½·ρ·C_lf,r·A_f·v_a²                      (aerodynamic lift per axle, + up)
    F_zf = max(m·g·l_r/L − k_f·(z + l_f·θ) − c_f·(ż + l_f·θ̇), 0)     (front axle)
    F_zr = max(m·g·l_f/L − k_r·(z − l_r·θ) − c_r·(ż − l_r·θ̇), 0)     (rear axle)
    m·z̈     = F_zf + F_zr + L_f + L_r − m·g·cos α
    I_p·θ̈   = F_zf·l_f − F_zr·l_r + L_f·l_f − L_r·l_r + h·ΣFx + (h_aero − h)·F_aero

with l_r = L − l_f. The road's reactions act at the contact patches, a height h below the
COG, so the tyre forces pitch the body nose-up by h·ΣFx when driving (squat) and nose-down
when braking (dive); drag acts at h_aero. Rolling resistance is a moment in the wheels
(vehicle.wheel), not a force here. In steady state (z̈ = θ̈ = 0) the axle loads are exactly
the textbook quasi-static ones (Gillespie, Fundamentals of Vehicle Dynamics, §2)::

    F_zr = [m·g·cos α·l_f + h·(m·a + m·g·sin α) + h_aero·F_aero]/L − L_r,
    F_zf = m·g·cos α − L_f − L_r − F_zr

so the rear-axle load rises by m·a·h/L at constant acceleration on flat ground.

Why a pitch/heave mode: tyre force → acceleration → load transfer → tyre force is an
algebraic loop if the loads are computed from the acceleration of the same instant. A real
body gets its load transfer through the suspension, which needs time (ride frequency
≈ 1.3 Hz for the reference car). Here the loads are functions of the suspension states
only (no direct feedthrough from any input to Fz), which breaks the loop physically, with
no hidden delay; the price is a pitch transient of about a second after each change of
acceleration. The whole mass m heaves and pitches (unsprung masses lumped into the body,
tyres vertically rigid, no anti-squat/anti-dive geometry); small angles. The pitch/heave
energy (a few joules) is not exchanged with the longitudinal motion: the longitudinal
energy balance of the car closes without it.

Sign convention: forward positive for v, x, a and the tyre forces; α > 0 uphill; θ > 0
nose up; z > 0 up (zero at the static equilibrium on flat ground at rest).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register
from blocksim.kernels import cos0, sin0


class AutobodyRecord(NamedTuple):
    m: float  # kg
    g: float  # m/s^2
    k_aero: float  # m^2, ½·C_d·A_f
    kl_f: float  # m^2, ½·C_lf·A_f
    kl_r: float  # m^2, ½·C_lr·A_f
    l_f: float  # m
    l_r: float  # m
    h: float  # m
    h_aero: float  # m
    k_f: float  # N/m
    k_r: float  # N/m
    c_f: float  # N*s/m
    c_r: float  # N*s/m
    I_p: float  # kg*m^2
    F_f0: float  # N, static front-axle load
    F_r0: float  # N, static rear-axle load


def axle_loads(x, p):
    """(front, rear) axle loads [N] from the suspension states x = [v, x, z, ż, θ, θ̇]."""
    z, zd, th, thd = x[2], x[3], x[4], x[5]
    F_f = p.F_f0 - p.k_f * (z + p.l_f * th) - p.c_f * (zd + p.l_f * thd)
    F_r = p.F_r0 - p.k_r * (z - p.l_r * th) - p.c_r * (zd - p.l_r * thd)
    return max(F_f, 0.0), max(F_r, 0.0)


def autobody_output(t, x, z, u, p, y):
    v = x[0]
    va = v - u[5]
    F_aero = u[4] * p.k_aero * va * abs(va)
    F_grade = p.m * p.g * sin0(u[6])  # (no sin call on a flat road)
    F_f, F_r = axle_loads(x, p)
    y[0] = v
    y[1] = x[1]
    y[2] = (u[0] + u[1] + u[2] + u[3] - F_aero - F_grade) / p.m
    y[3] = 0.5 * F_f
    y[4] = 0.5 * F_r
    y[5] = F_aero
    y[6] = F_grade
    y[7] = x[4]
    y[8] = x[2]


def autobody_derivative(t, x, z, u, p, dx):
    v = x[0]
    va = v - u[5]
    rho = u[4]
    F_aero = rho * p.k_aero * va * abs(va)
    L_f = rho * p.kl_f * va * va
    L_r = rho * p.kl_r * va * va
    alpha = u[6]
    F_x = u[0] + u[1] + u[2] + u[3]
    F_f, F_r = axle_loads(x, p)
    dx[0] = (F_x - F_aero - p.m * p.g * sin0(alpha)) / p.m
    dx[1] = v
    dx[2] = x[3]
    dx[3] = (F_f + F_r + L_f + L_r) / p.m - p.g * cos0(alpha)
    dx[4] = x[5]
    dx[5] = (F_f * p.l_f - F_r * p.l_r + L_f * p.l_f - L_r * p.l_r + p.h * F_x
             + (p.h_aero - p.h) * F_aero) / p.I_p


@register("vehicle.autobody")
class Autobody(Block):
    """Autobody: m·dv/dt = ΣFx − ½ρC_dA·v_a|v_a| − m·g·sin α, with axle loads from a
    pitch/heave suspension mode (load transfer h·ΣFx/L in steady state, no algebraic loop)
    [N, m/s, m, rad]. Parameter names as in diagrams/params/vehicle_ref.yaml.
    """

    class Params(BlockParams):
        m: float = Param(unit="kg", description="vehicle mass (with the wheels)", gt=0)
        C_d: float = Param(unit="1", description="aerodynamic drag coefficient", ge=0, le=2.0)
        A_f: float = Param(unit="m^2", description="frontal area", gt=0, le=20.0)
        g: float = Param(unit="m/s^2", description="acceleration due to gravity", gt=0)
        L_wb: float = Param(unit="m", description="wheelbase", gt=0, le=10.0)
        l_f: float = Param(unit="m", description="COG to front axle (0 < l_f < L_wb)")
        h_cg: float = Param(unit="m", description="COG height above the road", gt=0)
        h_aero: float = Param(unit="m", description="height of the aerodynamic centre", ge=0)
        C_lf: float = Param(0.0, unit="1", description="lift coefficient, front axle "
                            "(+ lifts; < 0 downforce)", ge=-5.0, le=5.0)
        C_lr: float = Param(0.0, unit="1", description="lift coefficient, rear axle",
                            ge=-5.0, le=5.0)
        k_susp_f: float = Param(unit="N/m", description="front-axle ride rate (both wheels)",
                                gt=0)
        k_susp_r: float = Param(unit="N/m", description="rear-axle ride rate", gt=0)
        c_susp_f: float = Param(unit="N*s/m", description="front-axle damping", ge=0)
        c_susp_r: float = Param(unit="N*s/m", description="rear-axle damping", ge=0)
        I_pitch: float = Param(unit="kg*m^2", description="pitch inertia about the COG", gt=0)
        v0: float = Param(0.0, unit="m/s", description="initial speed")
        x0: float = Param(0.0, unit="m", description="initial distance")

        @model_validator(mode="after")
        def _geometry(self) -> Autobody.Params:
            if not 0.0 < self.l_f < self.L_wb:
                raise ValueError(f"the COG must lie within the wheelbase: l_f = {self.l_f:g} m "
                                 f"but L_wb = {self.L_wb:g} m (need 0 < l_f < L_wb)")
            if self.h_cg >= self.L_wb:
                raise ValueError(f"COG height h_cg = {self.h_cg:g} m is not below the "
                                 f"wheelbase L_wb = {self.L_wb:g} m: check the units (m)")
            if self.h_aero >= 2.0 * self.L_wb:
                raise ValueError(f"h_aero = {self.h_aero:g} m is implausible for a wheelbase "
                                 f"of {self.L_wb:g} m: check the units (m)")
            return self

    inputs = (
        Port("Fx_fl", 1, "N", "tyre force front left"),
        Port("Fx_fr", 1, "N", "tyre force front right"),
        Port("Fx_rl", 1, "N", "tyre force rear left"),
        Port("Fx_rr", 1, "N", "tyre force rear right"),
        Port("rho", 1, "kg/m^3", "air density"),
        Port("v_wind", 1, "m/s", "wind speed along the driving direction (+ = tail wind)"),
        Port("alpha", 1, "rad", "grade angle at the COG (+ uphill)"),
    )
    outputs = (
        Port("v", 1, "m/s", "speed"),
        Port("x", 1, "m", "distance travelled by the COG"),
        Port("a", 1, "m/s^2", "acceleration"),
        Port("Fz_front", 1, "N", "normal load per front wheel"),
        Port("Fz_rear", 1, "N", "normal load per rear wheel"),
        Port("F_aero", 1, "N", "aerodynamic drag (+ resists forward motion)"),
        Port("F_grade", 1, "N", "grade force m·g·sin α (+ resists)"),
        Port("pitch", 1, "rad", "body pitch (+ nose up)"),
        Port("heave", 1, "m", "body heave (+ up)"),
    )
    feedthrough = {
        "v": (), "x": (), "Fz_front": (), "Fz_rear": (), "pitch": (), "heave": (),
        "a": ("Fx_fl", "Fx_fr", "Fx_rl", "Fx_rr", "rho", "v_wind", "alpha"),
        "F_aero": ("rho", "v_wind"), "F_grade": ("alpha",),
    }

    output = staticmethod(autobody_output)
    derivative = staticmethod(autobody_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 6

    def initial_cstates(self) -> np.ndarray:
        q = self.params
        return np.array([q.v0, q.x0, 0.0, 0.0, 0.0, 0.0], dtype=float)

    def record(self) -> AutobodyRecord:
        q = self.params
        l_r = q.L_wb - q.l_f
        return AutobodyRecord(
            m=q.m, g=q.g, k_aero=0.5 * q.C_d * q.A_f, kl_f=0.5 * q.C_lf * q.A_f,
            kl_r=0.5 * q.C_lr * q.A_f, l_f=q.l_f, l_r=l_r, h=q.h_cg, h_aero=q.h_aero,
            k_f=q.k_susp_f, k_r=q.k_susp_r, c_f=q.c_susp_f, c_r=q.c_susp_r, I_p=q.I_pitch,
            F_f0=q.m * q.g * l_r / q.L_wb, F_r0=q.m * q.g * q.l_f / q.L_wb)
