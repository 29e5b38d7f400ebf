"""Steer & brake system (thesis §3.3, Figs 3.3-3.4): pedals → motor torque references and
friction-brake demands, with regenerative blending on the driven rear wheels.

``vehicle.steer_brake`` (stateless, inherited sample time; every output depends on every
input at the same instant)

| port        | dir | unit  | meaning                                                  |
|-------------|-----|-------|----------------------------------------------------------|
| accel       | in  | 1     | accelerator pedal θ_p (clamped to [0, 1])                |
| brake       | in  | 1     | brake pedal β (clamped to [0, 1])                        |
| w_M_rl/rr   | in  | rad/s | motor speeds of the rear-left/right drives               |
| T_ref_rl/rr | out | N*m   | motor torque references (< 0 regenerating)               |
| T_brake_xx  | out | N*m   | friction-brake demands fl, fr, rl, rr (≤ 0)              |
| T_regen     | out | N*m   | total regenerative torque requested at the wheels (≤ 0)  |
| T_demand    | out | N*m   | total braking demand at the wheels (≤ 0)                 |
| P_regen     | out | W     | regenerative power requested at the wheels (≤ 0)         |

Equations (per motor j ∈ {rl, rr}, T_cap = T_max(ω_M,j) the capability curve of the
drive computed at build time, capability_table; all braking torques negative, §3.3)::

    θ = 0 if brake_override and β > 0 else θ_p          (brake overrides accelerator)
    T_drive,j = θ·T_max(ω_M,j)                                      (§3.3, Fig 3.3)
    D = β·T_brake_max                      demand magnitude at the wheels (T_demand = −D)
    A = min(D, max(T_free, (1 − φ_f)·D))     regeneration allowed by brake balance
    f_j = clamp((ω_M,j − ω_lo)/(ω_hi − ω_lo), 0, 1)       low-speed fade (0 reversing)
    L_j = f_j·min(T_cap, P_charge_max/(n_d·ω_M,j))·k_g/η_g   regen limit at the wheel
    R_j = min(A/n_d, L_j)                    regen magnitude at the wheel (0 if off)
    T_ref,j = T_drive,j − R_j·η_g/k_g,   R = Σ R_j
    F_r = max((1 − φ_f)·D − R, 0),  F_f = D − R − F_r       friction, rear and front
    T_brake,fl = T_brake,fr = −F_f/2,  T_brake,rl = T_brake,rr = −F_r/2
    T_regen = −R,  T_demand = −D,  P_regen = −Σ R_j·ω_M,j/k_g

Blending: regeneration first; the friction brakes then bring each axle up to its share
of the design distribution (front φ_f·D, rear (1 − φ_f)·D): regeneration replaces rear
friction, and where it exceeds the rear share it relieves the front. T_free
(``T_regen_free``) is the demand up to which all braking may be regenerative (on the
rear axle); above it the regeneration is held at T_free until the rear share
(1 − φ_f)·D exceeds it, so hard braking keeps the designed distribution (front axle
locks first). Without ``T_regen_free`` A = D: regeneration first at any demand, as the
issue states it (the rear axle may then be over-braked in a hard stop).

Invariants (tested, also by property tests): T_demand = T_regen + Σ T_brake; each motor's
regenerative torque |T_ref,j| ≤ T_max(ω_M,j) and |T_ref,j|·ω_M,j ≤ P_charge_max/n_d;
regeneration ≤ max(T_free, (1 − φ_f)·D); the rear axle never takes more than
max(T_free, (1 − φ_f)·D), the front axle at most φ_f·D; all brake torques ≤ 0; no
regeneration below ω_lo, reversing, or with ``regen: false``.

The gear efficiency η_g converts a wheel-side regenerative torque to the motor torque
that produces it through a lossy gear (T_w = k_g·T_e/η_g when regenerating, as
``vehicle.motor_simple``); η_g = 1 for the ideal gear of a detailed drive. The charge
limit is applied to the motor's mechanical power, which is conservative (the battery
receives less after the motor and inverter losses). Regeneration is split equally
between the two motors (no yaw moment), each limited on its own. Choices where the
thesis is silent, with reasons: docs/brake_powertrain.md.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, Param, Port, register

from .capability_table import (
    CapabilityParams,
    capability_at,
    capability_flat,
    capability_scale,
)


class SteerBrakeRecord(NamedTuple):
    cap_w: np.ndarray  # rad/s
    cap_T: np.ndarray  # N*m
    cap_scale: float  # grid cells per rad/s (capability_scale)
    cap_flat: float  # rad/s, end of the plateau (capability_flat)
    k_g: float  # 1
    eta_g: float  # 1
    n_d: float  # number of drive units
    T_brake_max: float  # N*m, total at the wheels at full pedal
    front_share: float  # 1
    T_free: float  # N*m, demand up to which braking may be all regenerative
    P_charge_max: float  # W
    w_lo: float  # rad/s
    w_hi: float  # rad/s
    regen: int  # 1: regenerative blending on
    override: int  # 1: brake overrides the accelerator


def regen_limit(w_M, cap, p):
    """Largest regenerative torque magnitude at the wheel [N·m] for motor speed w_M."""
    if p.regen == 0 or w_M <= p.w_lo:
        return 0.0
    fade = 1.0  # w_M ≥ w_hi: the quotient is ≥ 1 (monotonic rounding), no division
    if w_M < p.w_hi:
        fade = min((w_M - p.w_lo) / (p.w_hi - p.w_lo), 1.0)
    T_m = cap
    if cap * p.n_d * w_M > p.P_charge_max:  # (no division by a tiny speed)
        T_m = p.P_charge_max / (p.n_d * w_M)
    return fade * T_m * p.k_g / p.eta_g


def steer_brake_output(t, x, z, u, p, y):
    acc = min(max(u[0], 0.0), 1.0)
    beta = min(max(u[1], 0.0), 1.0)
    if p.override == 1 and beta > 0.0:
        acc = 0.0
    D = beta * p.T_brake_max
    rear_target = (1.0 - p.front_share) * D
    req = min(D, max(p.T_free, rear_target)) / p.n_d
    R_sum = 0.0
    P_sum = 0.0
    cap = 0.0
    limit = 0.0
    for j in range(2):
        w_M = u[2 + j]
        same = j == 1 and w_M == u[2]  # both motors at one speed: one lookup (same value)
        if not same:
            cap = capability_at(p.cap_w, p.cap_T, p.cap_scale, p.cap_flat, w_M)
        if req <= 0.0:
            # no braking: req is ±0 and the limit ≥ 0, so min(req, limit) is req, and
            # ±0·η_g/k_g, ±0·ω/k_g are the zeros ±0, ±0·ω: the same bits, no division
            R = req
            y[j] = acc * cap - R
            P_sum -= R * w_M
        else:
            if not same:  # (req > 0 for both motors: j = 0 computed it)
                limit = regen_limit(w_M, cap, p)
            R = min(req, limit)
            y[j] = acc * cap - R * p.eta_g / p.k_g
            P_sum -= R * w_M / p.k_g
        R_sum += R
    rear = max(rear_target - R_sum, 0.0)
    front = max(D - R_sum - rear, 0.0)
    y[2] = -0.5 * front
    y[3] = -0.5 * front
    y[4] = -0.5 * rear
    y[5] = -0.5 * rear
    y[6] = -R_sum
    y[7] = -D
    y[8] = P_sum


@register("vehicle.steer_brake")
class SteerBrake(Block):
    """Steer & brake: T_ref = θ_p·T_max(ω_M) − regen, brake pedal β → demand
    −β·T_brake_max, blended: regeneration on the two rear motors first (limited by the
    capability, the charge power, a low-speed fade and the brake balance), friction brakes
    the rest, each axle up to its share of the design distribution [N·m ≤ 0 for braking]
    (thesis §3.3, Figs 3.3-3.4).

    T_max(ω_M) is the drive's capability curve computed at build time from ``machine``
    (capability_table), or the envelope of an efficiency map (``capability_map``). Module
    docstring: equations, invariants, choices.
    """

    class Params(CapabilityParams):
        k_g: float = Param(unit="1", description="gear ratio ω_M/ω_w (Table 3.1: 7)", gt=0)
        eta_g: float = Param(1.0, unit="1", description="gear efficiency (as the drive's)",
                             gt=0, le=1)
        n_d: int = Param(2, description="number of drive units (one motor per rear wheel)")
        T_brake_max: float = Param(unit="N*m", description="total braking demand at the "
                                   "wheels at full pedal (magnitude; the friction brakes "
                                   "alone can give it)", gt=0)
        front_share: float = Param(unit="1", description="front-axle share φ_f of the "
                                   "braking (design distribution)", ge=0, le=1)
        T_regen_free: float | None = Param(None, unit="N*m", description="total demand at "
                                           "the wheels up to which all braking may be "
                                           "regenerative (none: always regeneration first)",
                                           ge=0)
        P_charge_max: float = Param(unit="W", description="battery charge-power limit for "
                                    "regeneration (all motors)", gt=0)
        w_fade_lo: float = Param(unit="rad/s", description="motor speed below which there is "
                                 "no regeneration", ge=0)
        w_fade_hi: float = Param(unit="rad/s", description="motor speed above which "
                                 "regeneration is not faded", gt=0)
        regen: bool = Param(True, description="regenerative braking on")
        brake_override: bool = Param(True, description="a pressed brake pedal cancels the "
                                     "accelerator")

        @model_validator(mode="after")
        def _check(self) -> SteerBrake.Params:
            if self.n_d != 2:
                raise ValueError(f"n_d = {self.n_d}: the block drives two rear motors (ports "
                                 "_rl, _rr); a single central motor is not modelled, n_d "
                                 "must be 2")
            if self.w_fade_hi <= self.w_fade_lo:
                raise ValueError(f"w_fade_hi ({self.w_fade_hi:g} rad/s) must be above "
                                 f"w_fade_lo ({self.w_fade_lo:g} rad/s): regeneration fades "
                                 "out linearly between them")
            return self

    inputs = (
        Port("accel", 1, "1", "accelerator pedal θ_p in [0, 1]"),
        Port("brake", 1, "1", "brake pedal β in [0, 1]"),
        Port("w_M_rl", 1, "rad/s", "motor speed, rear left"),
        Port("w_M_rr", 1, "rad/s", "motor speed, rear right"),
    )
    outputs = (
        Port("T_ref_rl", 1, "N*m", "motor torque reference, rear left"),
        Port("T_ref_rr", 1, "N*m", "motor torque reference, rear right"),
        Port("T_brake_fl", 1, "N*m", "friction-brake demand, front left (<= 0)"),
        Port("T_brake_fr", 1, "N*m", "friction-brake demand, front right (<= 0)"),
        Port("T_brake_rl", 1, "N*m", "friction-brake demand, rear left (<= 0)"),
        Port("T_brake_rr", 1, "N*m", "friction-brake demand, rear right (<= 0)"),
        Port("T_regen", 1, "N*m", "total regenerative torque at the wheels (<= 0)"),
        Port("T_demand", 1, "N*m", "total braking demand at the wheels (<= 0)"),
        Port("P_regen", 1, "W", "regenerative power requested at the wheels (<= 0)"),
    )

    output = staticmethod(steer_brake_output)

    def record(self) -> SteerBrakeRecord:
        q = self.params
        cap = q.capability()
        return SteerBrakeRecord(
            cap_w=cap.w.copy(), cap_T=cap.T.copy(), cap_scale=capability_scale(cap.w),
            cap_flat=capability_flat(cap.w, cap.T),
            k_g=q.k_g, eta_g=q.eta_g,
            n_d=float(q.n_d), T_brake_max=q.T_brake_max, front_share=q.front_share,
            T_free=q.T_brake_max if q.T_regen_free is None else q.T_regen_free,
            P_charge_max=q.P_charge_max, w_lo=q.w_fade_lo, w_hi=q.w_fade_hi,
            regen=int(q.regen), override=int(q.brake_override))
