"""Tyre: Pacejka magic formula with a first-order transient slip (relaxation length).

| port   | dir | width | unit  | depends on   | meaning                                     |
|--------|-----|-------|-------|--------------|---------------------------------------------|
| w      | in  | 1     | rad/s |              | wheel speed ω                               |
| v      | in  | 1     | m/s   |              | longitudinal speed of the hub (= body)      |
| Fz     | in  | 1     | N     |              | normal load on the tyre                     |
| mu     | in  | 1     | 1     |              | road peak friction coefficient μ            |
| Fx     | out | 1     | N     | w, v, Fz, mu | force of the road on the tyre (+ forward)   |
| slip   | out | 1     | 1     | w, v         | reported slip ratio ∈ [−1, 1]               |
| P_slip | out | 1     | W     | w, v, Fz, mu | slip power Fx·(r·ω − v)                     |
| kappa  | out | 1     | 1     | w, v, Fz, mu | slip κ_eff fed to the magic formula         |

``vehicle.tyre``. State: the longitudinal deflection u (m) of the contact patch against
the rim (Pacejka's single-contact-point transient model)::

    du/dt = V_s − |v|·u/σ,        V_s = r·ω − v   (slip velocity, + when driving)
    κ'    = u/σ                   (transient slip; steady state κ' = V_s/|v|, SAE slip)
    κ_eff = clamp(κ' + k_low(v)·V_s/C_κ, −κ_max, κ_max)
    k_low = c_low·½·(1 + cos(π·|v|/v_low)) for |v| < v_low, 0 above
    C_κ   = B·C·D                 (slip stiffness, N per unit slip)
    D     = μ·Fz·(1 + p_Dx2·(Fz − Fz0)/Fz0)      (load sensitivity off with p_Dx2 = 0)
    Fx    = D·sin(C·atan(B·κ_eff − E·(B·κ_eff − atan(B·κ_eff))))
    slip  = clamp(V_s / max(|r·ω|, |v|, v_eps), −1, 1)   (eq 3.17 made finite; ±1 when
            the wheel turns against the car's motion)
    P_slip = Fx·V_s

Signs: forward positive; Fx > 0 pushes the car forward and brakes the wheel (the wheel
feels −r·Fx). Fz ≤ 0 (wheel off the ground) or μ ≤ 0 gives Fx = 0 and the deflection
relaxes at the rate (|v| + v_low)/σ.

Why this formulation (the thesis' λ = (rω − v)/(rω) is singular at rest):
- at speed, u relaxes to σ·V_s/|v| with the time constant σ/|v|: above v_low the steady
  state is the pure-slip κ exactly, so the magic formula keeps its meaning;
- at standstill, u = ∫V_s dt is the elastic deflection of the carcass: the tyre is a spring
  of stiffness C_κ/σ (about 540 kN/m on dry road at 4.3 kN) that holds a parked car without
  creep and gives finite forces from rest. Its undamped mode is damped by k_low, the
  low-speed damping of Pacejka's transient model (it fades to zero at v_low so it never
  changes the steady state at speed);
- the slip dynamics stay bounded: with the wheel inertia J (reduced mass m_r,
  1/m_r = r²/J + 1/m_body,share) the wheel–tyre mode obeys
  λ² + (|v|/σ + k_low/m_r)·λ + (C_κ + k_low·|v|)/(σ·m_r) = 0, whose eigenvalues are at most
  a few hundred 1/s for every speed, where the pure-slip model has λ = −C_κ/(m_r·|v|) → ∞
  at rest. docs/vehicle.md gives the numbers for the reference car and 1 ms RK4.
- κ_max (default 1.5, the LONG_SLIP_RANGE KPUMAX of MF-Tyre property files) bounds the
  slip the formula is evaluated at (it is a fit, not valid at a spinning standstill) and
  the deflection |u| ≤ σ·κ_max (the contact patch slides beyond it).

Shape presets (B, C, peak μ, E) — the widely used simplified coefficient table printed in
the MathWorks Simscape Driveline reference page "Tire-Road Interaction (Magic Formula)",
which cites Pacejka, Tire and Vehicle Dynamics: dry tarmac 10, 1.9, 1.0, 0.97; wet tarmac
12, 2.3, 0.82, 1.0; snow 5, 2.0, 0.3, 1.0; ice 4, 2.0, 0.1, 1.0. ``surface`` selects the
shape (B, C, E); the road's μ input sets the peak (road friction scaling as MF-Tyre's λ_μ
and CarMaker's road friction): feed μ = 0.82 for the wet preset to get its published
curve. Transient model: Pacejka, Tyre and Vehicle Dynamics, 3rd ed. (2012), ch. 7
(single-contact-point relaxation model, low-speed damping).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register
from blocksim.kernels import clamp


class Surface(NamedTuple):
    B: float  # stiffness factor
    C: float  # shape factor
    mu: float  # peak friction coefficient of the published set (its D)
    E: float  # curvature factor


SURFACES = {
    "dry": Surface(10.0, 1.9, 1.0, 0.97),
    "wet": Surface(12.0, 2.3, 0.82, 1.0),
    "snow": Surface(5.0, 2.0, 0.3, 1.0),
    "ice": Surface(4.0, 2.0, 0.1, 1.0),
}


def magic_formula(kappa, B, C, E, D):
    """D·sin(C·atan(B·κ − E·(B·κ − atan(B·κ)))) [N for D in N]."""
    x = B * kappa
    return D * math.sin(C * math.atan(x - E * (x - math.atan(x))))


class TyreRecord(NamedTuple):
    r: float  # m
    B: float  # 1
    C: float  # 1
    E: float  # 1
    sigma: float  # m
    inv_sigma: float  # 1/m
    v_low: float  # m/s
    c_low: float  # N*s/m
    p_Dx2: float  # 1
    Fz0: float  # N
    kappa_max: float  # 1
    v_eps: float  # m/s


def tyre_force(u_def, w, v, Fz, mu, p):
    """(Fx [N], κ_eff [1]) for deflection u_def [m], ω [rad/s], v [m/s], Fz [N], μ [1]."""
    kap = clamp(u_def * p.inv_sigma, -p.kappa_max, p.kappa_max)
    if Fz <= 0.0 or mu <= 0.0:
        return 0.0, kap
    if p.p_Dx2 == 0.0 and Fz < math.inf:  # no load sensitivity: the factor is 1 + 0
        D = mu * Fz
    else:
        D = mu * Fz * (1.0 + p.p_Dx2 * (Fz - p.Fz0) / p.Fz0)
    if D <= 0.0:
        return 0.0, kap
    av = abs(v)
    if av < p.v_low:
        k_low = p.c_low * 0.5 * (1.0 + math.cos(math.pi * av / p.v_low))
        kap = clamp(kap + k_low * (p.r * w - v) / (p.B * p.C * D), -p.kappa_max, p.kappa_max)
    return magic_formula(kap, p.B, p.C, p.E, D), kap


def tyre_output(t, x, z, u, p, y):
    w, v = u[0], u[1]
    Fx, kap = tyre_force(x[0], w, v, u[2], u[3], p)
    vs = p.r * w - v
    y[0] = Fx
    y[1] = clamp(vs / max(abs(p.r * w), abs(v), p.v_eps), -1.0, 1.0)
    y[2] = Fx * vs
    y[3] = kap


def tyre_derivative(t, x, z, u, p, dx):
    w, v = u[0], u[1]
    av = abs(v)
    if u[2] <= 0.0 or u[3] <= 0.0:  # no contact: the carcass relaxes
        dx[0] = -(av + p.v_low) * x[0] * p.inv_sigma
        return
    d = (p.r * w - v) - av * x[0] * p.inv_sigma
    lim = p.sigma * p.kappa_max
    if (x[0] >= lim and d > 0.0) or (x[0] <= -lim and d < 0.0):
        d = 0.0  # the contact patch slides: the deflection stays at its limit
    dx[0] = d


@register("vehicle.tyre")
class Tyre(Block):
    """Tyre: magic formula Fx = D·sin(C·atan(Bκ − E(Bκ − atan Bκ))), D = μ·Fz, with a
    relaxation-length transient slip du/dt = (rω − v) − |v|·u/σ and low-speed damping
    [N, m, rad/s]; finite and damped from standstill. Presets dry/wet/snow/ice.
    """

    class Params(BlockParams):
        r: float = Param(unit="m", description="wheel (rolling) radius", gt=0, le=2.0)
        surface: Literal["dry", "wet", "snow", "ice", "custom"] = Param(
            "dry", description="magic-formula shape preset (custom: give B, C, E)")
        B: float | None = Param(None, unit="1", description="stiffness factor (custom)", gt=0)
        C: float | None = Param(None, unit="1", description="shape factor (custom), 1..2.5",
                                ge=1.0, le=2.5)
        E: float | None = Param(None, unit="1", description="curvature factor (custom), <= 1",
                                le=1.0)
        sigma: float = Param(unit="m", description="longitudinal relaxation length",
                             gt=0, le=2.0)
        v_low: float = Param(1.0, unit="m/s", description="speed below which the low-speed "
                             "damping acts (fades to 0 at v_low)", gt=0)
        c_low: float = Param(10.0e3, unit="N*s/m", description="low-speed damping "
                             "coefficient at standstill", ge=0)
        p_Dx2: float = Param(0.0, unit="1", description="load sensitivity of the peak "
                             "(D = μ·Fz·(1 + p_Dx2·(Fz − Fz0)/Fz0))", ge=-1.0, le=1.0)
        Fz0: float | None = Param(None, unit="N", description="nominal load (needed when "
                                  "p_Dx2 is not 0)", gt=0)
        kappa_max: float = Param(1.5, unit="1", description="largest slip magnitude the formula is "
                                 "evaluated at (MF-Tyre KPUMAX)", gt=0, le=10.0)
        v_eps: float = Param(0.1, unit="m/s", description="smallest denominator of the "
                             "reported slip ratio", gt=0)
        u0: float = Param(0.0, unit="m", description="initial deflection of the tyre")

        @model_validator(mode="after")
        def _check(self) -> Tyre.Params:
            given = [n for n in ("B", "C", "E") if getattr(self, n) is not None]
            if self.surface == "custom":
                if len(given) != 3:
                    raise ValueError("surface: custom needs B, C and E (the magic-formula "
                                     "shape; the road's mu sets the peak)")
                B, C, E = self.B, self.C, self.E
                k = np.linspace(1e-3, self.kappa_max, 400)
                F = np.array([magic_formula(q, B, C, E, 1.0) for q in k])
                if np.any(F <= 0.0):
                    raise ValueError(f"the custom shape B={B:g}, C={C:g}, E={E:g} turns the "
                                     f"force negative for slips up to kappa_max="
                                     f"{self.kappa_max:g}: lower C or raise E towards 1")
            elif given:
                raise ValueError(f"{', '.join(given)} given with surface: {self.surface}: "
                                 "set surface: custom to use your own B, C, E")
            if self.p_Dx2 != 0.0 and self.Fz0 is None:
                raise ValueError("p_Dx2 is not 0: give the nominal load Fz0 (N)")
            if abs(self.u0) > self.sigma * self.kappa_max:
                raise ValueError(f"|u0| = {abs(self.u0):g} m exceeds the sliding limit "
                                 f"sigma*kappa_max = {self.sigma * self.kappa_max:g} m")
            return self

        def shape(self) -> tuple[float, float, float]:
            if self.surface == "custom":
                return float(self.B), float(self.C), float(self.E)
            s = SURFACES[self.surface]
            return s.B, s.C, s.E

    inputs = (
        Port("w", 1, "rad/s", "wheel speed"),
        Port("v", 1, "m/s", "longitudinal speed of the hub"),
        Port("Fz", 1, "N", "normal load"),
        Port("mu", 1, "1", "road peak friction coefficient"),
    )
    outputs = (
        Port("Fx", 1, "N", "longitudinal force of the road on the tyre (+ forward)"),
        Port("slip", 1, "1", "slip ratio (r·ω − v)/max(abs(r·ω), abs(v), v_eps), in [−1, 1]"),
        Port("P_slip", 1, "W", "slip power Fx·(r·ω − v)"),
        Port("kappa", 1, "1", "transient slip fed to the magic formula"),
    )
    feedthrough = {"Fx": ("w", "v", "Fz", "mu"), "slip": ("w", "v"),
                   "P_slip": ("w", "v", "Fz", "mu"), "kappa": ("w", "v", "Fz", "mu")}

    output = staticmethod(tyre_output)
    derivative = staticmethod(tyre_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 1

    def initial_cstates(self) -> np.ndarray:
        return np.array([self.params.u0], dtype=float)

    def record(self) -> TyreRecord:
        q = self.params
        B, C, E = q.shape()
        return TyreRecord(
            r=q.r, B=B, C=C, E=E, sigma=q.sigma, inv_sigma=1.0 / q.sigma, v_low=q.v_low,
            c_low=q.c_low, p_Dx2=q.p_Dx2, Fz0=1.0 if q.Fz0 is None else q.Fz0,
            kappa_max=q.kappa_max, v_eps=q.v_eps)
