"""Field-oriented current control of a PMSM, sampled once per PWM period.

| port     | dir | width | unit  | depends on (same instant)        | meaning                    |
|----------|-----|-------|-------|----------------------------------|----------------------------|
| i_dq_ref | in  | 2     | A     |                                  | current references [d, q]  |
| i_ab     | in  | 2     | A     |                                  | measured αβ currents       |
| theta_e  | in  | 1     | rad   |                                  | electrical rotor angle     |
| w_M      | in  | 1     | rad/s |                                  | mechanical rotor speed     |
| v_dc     | in  | 1     | V     |                                  | DC-link voltage            |
| v_ab_ref | out | 2     | V     | all inputs if delay_periods = 0, | αβ voltage reference       |
|          |     |       |       | none if delay_periods = 1        |                            |

``control.foc_current`` — discrete, period T_s = 1/f_sw, hits at the start of every PWM
period t_k = k·T_s. At each hit the block samples i_ab, θ_e, ω_M and v_dc and computes::

    i_dq = e^{−jθ_e}·i_αβ                                        (Park, d on the magnet)
    e    = i_dq,ref − i_dq,     ω_e = p·ω_M
    v'_d = k_p,d·e_d + I_d − R_a,d·i_d − ω_e·L_q·i_q              (PI + active damping
    v'_q = k_p,q·e_q + I_q − R_a,q·i_q + ω_e·(L_d·i_d + ψ_f)        + decoupling)
    v    = v'·min(1, V_max/|v'|),   V_max = margin·v_dc/√3        (voltage limit, circle)
    I   ← I + T_s·k_i·(e + (v − v')/k_p)                          (back-calculation)
    v_αβ = e^{+j(θ_e + a·ω_e·T_s)}·v                               (inverse Park, advance)

PI with active damping (thesis eqs 2.15-2.18, Harnefors & Nee, IEEE TIA 34(1), 1998):
k_p = α_c·L, R_a = α_c·L − R_s, k_i = α_c·(R_s + R_a) = α_c²·L per axis (L = L_d or L_q).
The inner feedback −R_a·i makes the plant 1/(sL + R_s + R_a) = 1/(L(s + α_c)), whose
pole the PI zero k_i/k_p = α_c cancels: the reference-to-current response is the
first-order 1/(1 + s/α_c) (63 % after 1/α_c) and a voltage disturbance decays with the
same rate α_c. Gains are computed once from ``alpha_c`` and the controller's own machine
parameters (the no-load values of Table 2.1; the plant may differ) and each of
kp_d, Ra_d, ki_d, kp_q, Ra_q, ki_q can be set explicitly instead.

Decoupling convention: the machine equations the feed-forward cancels are
v_d = R_s·i_d + L_d·di_d/dt − ω_e·L_q·i_q and v_q = R_s·i_q + L_q·di_q/dt + ω_e·(L_d·i_d + ψ_f)
(constant parameters, ω_e electrical); hence the terms −ω_e·L_q·i_q on d and
+ω_e·(L_d·i_d + ψ_f) on q, from the *measured* currents. ``decoupling: false`` drops both.

Anti-windup: the integrator is fed with the "realisable" error e + (v − v')/k_p
(back-calculation with the realised voltage; Harnefors & Nee): while the limit is active
the integrator tracks the value for which the unlimited output equals the realised one,
so it neither winds up nor needs a reset; without saturation v = v' and it is the plain
forward-Euler integral I += T_s·k_i·e. The limit is the circle v_dc/√3 (linear SVPWM); the
voltage vector is scaled radially.

Sampling, delay and angle advance (``delay_periods``, ``angle_advance``):
- ``delay_periods: 0``: the voltage computed at t_k is output at t_k (ideal, no
  computation time) and is applied over [t_k, t_k + T_s];
- ``delay_periods: 1`` (a real processor: it computes during the period and updates the
  PWM at the next one): the voltage computed from the samples at t_k is output at t_{k+1}
  and applied over [t_{k+1}, t_{k+2}]. Discrete state: integrators I_d, I_q [V] and the
  delayed v_αβ [V].
The average inverter holds v_αβ constant *in the stationary frame* over the period while
the rotor (and the dq frame) turns by ω_e·T_s. The mean of e^{−jθ_e(t)} over the period in
which the voltage is applied equals e^{−j(θ_e,k + (d + 1/2)·ω_e·T_s)} (times
sinc(ω_e·T_s/2) ≈ 1), so the dq voltage the machine sees on average is the commanded one
only if the inverse Park uses θ_e,k + (d + 1/2)·ω_e·T_s: advance a = 1.5 periods for one
period of delay, a = 0.5 for none (``angle_advance: null``, the default, picks d + 1/2;
a number sets a in periods, 0 disables it). A simulator that holds the voltage in the rotor
frame instead turns it by a further 0.5·ω_e·T_s, which at 9000 rpm, p = 4 and 16 kHz is
0.5·3770 rad/s·62.5 µs = 0.118 rad = 6.8° — a common silent source of disagreement
between simulators (here, the hold is the engine's zero-order hold of v_αβ).

Sources: thesis §2.3, Fig 2.6, eqs 2.15-2.18, Table 2.3; Harnefors & Nee 1998; Bae & Sul,
"A compensation method for time delay of full-digital synchronous frame current
regulator of PWM AC drives", IEEE TIA 39(3), 2003 (the 1.5·ω_e·T_s advance).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register
from blocksim.blocks.electrical.transforms import inv_park, park

SQRT3 = math.sqrt(3.0)


class PIGains(NamedTuple):
    kp: float  # V/A (current) or N*m*s/rad (speed)
    Ra: float  # same unit as kp
    ki: float  # kp unit per second


def active_damping_gains(alpha: float, L: float, R: float) -> PIGains:
    """Eqs 2.16-2.18: k_p = α·L, R_a = α·L − R, k_i = α·(R + R_a) (L→J, R→B for speed)."""
    kp = alpha * L
    Ra = alpha * L - R
    return PIGains(kp, Ra, alpha * (R + Ra))


class FocRecord(NamedTuple):
    Ts: float  # s
    p: float  # pole pairs
    L_d: float  # H (decoupling)
    L_q: float  # H
    psi_f: float  # Wb
    kp_d: float  # V/A
    Ra_d: float  # V/A
    ki_d: float  # V/(A*s)
    kp_q: float
    Ra_q: float
    ki_q: float
    delay: int  # 0 or 1 period
    advance: float  # periods of angle advance
    decouple: float  # 1.0 or 0.0
    v_factor: float  # margin/√3


def foc_law(z, u, p):
    """Control law at a hit: (v_α, v_β, I_d next, I_q next); see the module docstring."""
    i_d, i_q = park(u[2], u[3], u[4])
    w_e = p.p * u[5]
    e_d = u[0] - i_d
    e_q = u[1] - i_q
    vd = p.kp_d * e_d + z[0] - p.Ra_d * i_d - p.decouple * w_e * p.L_q * i_q
    vq = p.kp_q * e_q + z[1] - p.Ra_q * i_q + p.decouple * w_e * (p.L_d * i_d + p.psi_f)
    v_max = p.v_factor * max(u[6], 0.0)
    mag = math.sqrt(vd * vd + vq * vq)
    k = 1.0
    if mag > v_max:
        k = v_max / mag if mag > 0.0 else 0.0
    vd_s = k * vd
    vq_s = k * vq
    I_d = z[0] + p.Ts * p.ki_d * (e_d + (vd_s - vd) / p.kp_d)
    I_q = z[1] + p.Ts * p.ki_q * (e_q + (vq_s - vq) / p.kp_q)
    va, vb = inv_park(vd_s, vq_s, u[4] + p.advance * w_e * p.Ts)
    return va, vb, I_d, I_q


def foc_output(t, x, z, u, p, y):
    if p.delay == 0:
        va, vb, _, _ = foc_law(z, u, p)
        y[0] = va
        y[1] = vb
    else:
        y[0] = z[2]
        y[1] = z[3]


def foc_update(t, x, z, u, p):
    va, vb, I_d, I_q = foc_law(z, u, p)
    z[0] = I_d
    z[1] = I_q
    if p.delay == 1:
        z[2] = va
        z[3] = vb


@register("control.foc_current")
class FocCurrent(Block):
    """FOC current controller: PI with active damping (eqs 2.15-2.18), decoupling,
    anti-windup and delay-compensated inverse Park, sampled at f_sw [V; A, rad, rad/s].

    v'_dq = k_p·e + I − R_a·i_dq ± ω_e decoupling, limited to margin·v_dc/√3,
    I ← I + T_s·k_i·(e + (v − v')/k_p), v_αβ = e^{j(θ_e + a·ω_e·T_s)}·v, a = delay + 1/2.
    Full description, sign conventions and timing in the module docstring.
    """

    class Params(BlockParams):
        f_sw: float = Param(unit="Hz", description="switching (= sampling) frequency", gt=0)
        offset: float = Param(0.0, unit="s", description="time of the first hit", ge=0)
        p: int = Param(unit="1", description="pole pairs", gt=0)
        R_s: float = Param(unit="ohm", description="stator resistance (controller model)",
                           ge=0)
        L_d: float = Param(unit="H", description="d-axis inductance (controller model)", gt=0)
        L_q: float = Param(unit="H", description="q-axis inductance (controller model)", gt=0)
        psi_f: float = Param(unit="Wb", description="magnet flux linkage (controller model)",
                             ge=0)
        alpha_c: float = Param(unit="rad/s", description="current-loop bandwidth", gt=0)
        kp_d: float | None = Param(None, unit="V/A", description="override k_p,d", gt=0)
        Ra_d: float | None = Param(None, unit="V/A", description="override R_a,d")
        ki_d: float | None = Param(None, unit="V/(A*s)", description="override k_i,d", ge=0)
        kp_q: float | None = Param(None, unit="V/A", description="override k_p,q", gt=0)
        Ra_q: float | None = Param(None, unit="V/A", description="override R_a,q")
        ki_q: float | None = Param(None, unit="V/(A*s)", description="override k_i,q", ge=0)
        delay_periods: Literal[0, 1] = Param(1, description="computational delay in PWM "
                                             "periods (0 ideal, 1 real processor)")
        angle_advance: float | None = Param(None, unit="1", description="inverse-Park angle "
                                            "advance in periods of ω_e·T_s (none: delay + 0.5)")
        decoupling: bool = Param(True, description="cross-coupling and back-EMF feed-forward")
        voltage_margin: float = Param(1.0, unit="1", description="voltage limit as a fraction "
                                      "of v_dc/√3", gt=0, le=2.0 / SQRT3)

        @model_validator(mode="after")
        def _check(self) -> FocCurrent.Params:
            if self.offset >= 1.0 / self.f_sw:
                raise ValueError(f"offset {self.offset} s must be below the period "
                                 f"1/f_sw = {1.0 / self.f_sw} s")
            return self

    inputs = (
        Port("i_dq_ref", 2, "A", "current references [i_d, i_q]"),
        Port("i_ab", 2, "A", "measured stationary-frame currents [i_α, i_β]"),
        Port("theta_e", 1, "rad", "electrical rotor angle (d axis from α)"),
        Port("w_M", 1, "rad/s", "mechanical rotor speed"),
        Port("v_dc", 1, "V", "DC-link voltage"),
    )
    outputs = (Port("v_ab_ref", 2, "V", "stationary-frame voltage reference [v_α, v_β]"),)

    output = staticmethod(foc_output)
    update = staticmethod(foc_update)

    def direct_feedthrough(self) -> dict[str, tuple[str, ...]]:
        if self.params.delay_periods == 0:
            return {"v_ab_ref": tuple(p.name for p in self.inputs)}
        return {"v_ab_ref": ()}

    def sample_time(self) -> SampleTime:
        return SampleTime.discrete(1.0 / self.params.f_sw, self.params.offset)

    def n_dstates(self) -> int:
        return 2 if self.params.delay_periods == 0 else 4

    def gains(self) -> tuple[PIGains, PIGains]:
        """(d, q) gains: eqs 2.16-2.18 from alpha_c, L_d, L_q, R_s, with the overrides."""
        q = self.params
        out = []
        for L, kp, Ra, ki in ((q.L_d, q.kp_d, q.Ra_d, q.ki_d), (q.L_q, q.kp_q, q.Ra_q, q.ki_q)):
            g = active_damping_gains(q.alpha_c, L, q.R_s)
            out.append(PIGains(g.kp if kp is None else kp, g.Ra if Ra is None else Ra,
                               g.ki if ki is None else ki))
        return out[0], out[1]

    def record(self) -> FocRecord:
        q = self.params
        gd, gq = self.gains()
        adv = q.delay_periods + 0.5 if q.angle_advance is None else q.angle_advance
        return FocRecord(
            Ts=1.0 / q.f_sw, p=float(q.p), L_d=q.L_d, L_q=q.L_q, psi_f=q.psi_f,
            kp_d=gd.kp, Ra_d=gd.Ra, ki_d=gd.ki, kp_q=gq.kp, Ra_q=gq.Ra, ki_q=gq.ki,
            delay=int(q.delay_periods), advance=float(adv), decouple=1.0 if q.decoupling else 0.0,
            v_factor=q.voltage_margin / SQRT3)

    def initial_dstates(self) -> np.ndarray:
        return np.zeros(self.n_dstates())
