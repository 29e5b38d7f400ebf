"""Gearbox: ideal ratio with a torque loss that works in both directions of power flow.

| port   | dir | width | unit  | depends on (same instant) | meaning                             |
|--------|-----|-------|-------|---------------------------|-------------------------------------|
| w_M    | in  | 1     | rad/s |                           | motor-side (input-shaft) speed      |
| T_w    | in  | 1     | N*m   |                           | load torque at the wheel side       |
| T_L    | out | 1     | N*m   | w_M, T_w                  | load torque on the motor shaft      |
| w_w    | out | 1     | rad/s | w_M                       | wheel-side (output-shaft) speed     |
| P_loss | out | 1     | W     | w_M, T_w                  | power dissipated in the gearbox ≥ 0 |

``mechanical.gearbox``::

    ω_w = ω_M / k_g
    T_L = T_w / k_g + T_loss                       (eq 2.21, sign convention below)
    T_loss = m · sat(ω_M / ω_ε),   m ≥ 0,   sat(x) = min(max(x, −1), 1)
    P_loss = T_loss · ω_M = T_L·ω_M − T_w·ω_w ≥ 0

Sign convention. ω_M and ω_w are positive in the same (forward) direction. T_w is the
torque the wheel side takes from the output shaft — equally, the driving torque the
gearbox delivers to the wheel (eq 2.21 calls it the load torque at the wheel, eq 3.7 the
driving torque; both readings give the same sign). Positive T_w with forward rotation is
motoring; negative T_w drives the gearbox from the wheel (regenerative braking,
downhill). T_L is
the torque the gearbox takes from the motor shaft, as in the rotor's
J·dω_M/dt = T_e − T_L (eq 2.11). The loss torque T_loss always has the sign of ω_M, so the
loss P_loss = T_loss·ω_M is never negative, whichever way the power flows:
- motoring (T_w·ω_M > 0, power from the motor to the wheel): the motor supplies
  P_in = T_L·ω_M = P_out + P_loss with P_out = T_w·ω_w;
- regeneration (T_w·ω_M < 0, power from the wheel to the motor): the wheel supplies
  −T_w·ω_w = (−T_L·ω_M) + P_loss, i.e. the motor receives less than the wheel gives.
The thesis writes T_L = T_w/k_g − T_loss without fixing the sign of T_loss; with the
convention here (T_loss with the sign of ω_M) the physically meaningful form is "+".

Loss models (``loss``), m in N·m on the motor shaft:
- ``none``: m = 0 (the ideal gear of the thesis);
- ``constant``: m = T_c (Coulomb-like drag torque);
- ``proportional`` (efficiency η): m = |T_w/k_g|·(1/η − 1) when motoring (so that
  P_out = η·P_in) and m = |T_w/k_g|·(1 − η) in regeneration (so that the motor receives
  η times the wheel power);
- ``map``: m = T_loss(|ω_M|, |T_w/k_g|), a table on axes ``map_w`` (rad/s, motor side)
  and ``map_T`` (N·m, motor side), bilinear, clamped at the edges (same loss both ways).
Near standstill the sign is smoothed linearly over |ω_M| < ``w_eps`` (default 0.1 rad/s)
so the right-hand side stays continuous for the ODE solver; the loss then vanishes at
ω_M = 0 instead of holding the shaft (no stiction model).

Inertias are not states of this block: reflect them onto the motor shaft at build time
with :func:`reflected_inertia` (eqs 2.19-2.20) and give the rotor J = J_m + J'_g + J'_w
(eq 2.12, :func:`total_inertia`).

Source: thesis §2.4, Fig 2.8, eqs 2.12, 2.19-2.21; Modelica.Mechanics.Rotational
(IdealGear, LossyGear) for the power-flow view.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal, NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, BlockParams, Param, Port, register
from blocksim.kernels import check_axis, interp2

LOSS_MODES = {"none": 0, "constant": 1, "proportional": 2, "map": 3}


class ReflectedInertia(NamedTuple):
    J_g: float  # J'_g, gears reflected to the motor shaft [kg*m^2] (eq 2.19)
    J_w: float  # J'_w, wheel reflected to the motor shaft [kg*m^2] (eq 2.20)


def reflected_inertia(J_gears: Sequence[float], ratios: Sequence[float], J_w: float,
                      k_g: float) -> ReflectedInertia:
    """Gear and wheel inertias seen from the motor shaft (eqs 2.19, 2.20).

    ``ratios`` = [k_1, …, k_m] are the stage ratios from the motor side (k_i = speed in /
    speed out of stage i); ``J_gears`` = [J_1, …, J_n] with n = 2·m: J_1 on the motor
    shaft, J_2 and J_3 on the shaft after stage 1, …, J_{2i} and J_{2i+1} on the shaft
    after stage i, and J_n on the output shaft (turning with the wheel). Then
    J'_g = J_1 + (J_2 + J_3)/k_1² + … + J_n/(k_1·…·k_m)² and J'_w = J_w/k_g²; k_g must be
    the overall ratio k_1·…·k_m (an error otherwise). With no stages (empty lists)
    J'_g = 0 and k_g is the single given ratio.
    """
    J_gears = [float(v) for v in J_gears]
    ratios = [float(v) for v in ratios]
    if not k_g > 0:
        raise ValueError(f"the gear ratio k_g must be positive, got {k_g}")
    if any(r <= 0 for r in ratios) or any(j < 0 for j in J_gears) or J_w < 0:
        raise ValueError("stage ratios must be positive and inertias non-negative")
    if ratios or J_gears:
        if len(J_gears) != 2 * len(ratios):
            raise ValueError(
                f"{len(ratios)} stages need {2 * len(ratios)} gear inertias (one pinion and "
                f"one wheel per stage), got {len(J_gears)}")
        total = math.prod(ratios)
        if abs(total - k_g) > 1e-9 * k_g:
            raise ValueError(f"the stage ratios multiply to {total:g}, but k_g = {k_g:g}; "
                             "k_g must be the overall ratio")
    J_g = 0.0
    if ratios:
        J_g = J_gears[0]
        scale = 1.0
        for i, k in enumerate(ratios):
            scale *= k
            on_shaft = J_gears[2 * i + 1] + (J_gears[2 * i + 2] if i + 1 < len(ratios) else 0.0)
            J_g += on_shaft / scale**2
    return ReflectedInertia(J_g, J_w / k_g**2)


def total_inertia(J_m: float, J_gears: Sequence[float], ratios: Sequence[float], J_w: float,
                  k_g: float) -> float:
    """J = J_m + J'_g + J'_w (eq 2.12) [kg*m^2]."""
    r = reflected_inertia(J_gears, ratios, J_w, k_g)
    return float(J_m) + r.J_g + r.J_w


class GearboxRecord(NamedTuple):
    k_g: float  # 1
    mode: int  # LOSS_MODES
    T_c: float  # N*m (constant)
    eta: float  # 1 (proportional)
    w_eps: float  # rad/s
    map_w: np.ndarray  # rad/s
    map_T: np.ndarray  # N*m
    map_loss: np.ndarray  # N*m


def gearbox_loss(w, T_a, p):
    """Loss torque on the motor shaft (sign of ω_M) for speed w and T_a = T_w/k_g."""
    m = 0.0
    if p.mode == 1:
        m = p.T_c
    elif p.mode == 2:
        if T_a * w > 0.0:
            m = abs(T_a) * (1.0 / p.eta - 1.0)
        else:
            m = abs(T_a) * (1.0 - p.eta)
    elif p.mode == 3:
        m = max(interp2(p.map_w, p.map_T, p.map_loss, abs(w), abs(T_a)), 0.0)
    return m * min(max(w / p.w_eps, -1.0), 1.0)


def gearbox_output(t, x, z, u, p, y):
    w = u[0]
    T_a = u[1] / p.k_g
    T_loss = gearbox_loss(w, T_a, p)
    y[0] = T_a + T_loss
    y[1] = w / p.k_g
    y[2] = T_loss * w


@register("mechanical.gearbox")
class Gearbox(Block):
    """Gearbox: ω_w = ω_M/k_g, T_L = T_w/k_g + T_loss, T_loss with the sign of ω_M
    (eq 2.21) [rad/s, N·m, W]; losses none/constant/proportional/map, both power-flow
    directions. See the module docstring for the sign convention.
    """

    class Params(BlockParams):
        k_g: float = Param(unit="1", description="overall ratio ω_M/ω_w (thesis: 14)", gt=0)
        loss: Literal["none", "constant", "proportional", "map"] = Param(
            "none", description="torque-loss model")
        T_c: float | None = Param(None, unit="N*m", description="constant loss torque, motor "
                                  "side (loss: constant)", ge=0)
        eta: float | None = Param(None, unit="1", description="efficiency (loss: "
                                  "proportional)", gt=0, le=1)
        map_w: list[float] | None = Param(None, unit="rad/s", description="speed axis of the "
                                          "loss map, motor side, |ω_M|")
        map_T: list[float] | None = Param(None, unit="N*m", description="torque axis of the "
                                          "loss map, motor side, |T_w/k_g|")
        map_loss: list[list[float]] | None = Param(None, unit="N*m", description="loss torque "
                                                   "map_loss[i][j] at (map_w[i], map_T[j])")
        w_eps: float = Param(0.1, unit="rad/s", description="speed below which the loss sign "
                             "is smoothed linearly", gt=0)

        @model_validator(mode="after")
        def _check(self) -> Gearbox.Params:
            if self.loss == "constant" and self.T_c is None:
                raise ValueError("loss: constant needs T_c (loss torque in N*m on the motor "
                                 "shaft)")
            if self.loss == "proportional" and self.eta is None:
                raise ValueError("loss: proportional needs eta (efficiency, 0 < eta <= 1)")
            if self.loss == "map":
                if self.map_w is None or self.map_T is None or self.map_loss is None:
                    raise ValueError("loss: map needs map_w, map_T and map_loss")
                check_axis("map_w", np.asarray(self.map_w))
                check_axis("map_T", np.asarray(self.map_T))
                try:
                    tab = np.asarray(self.map_loss, dtype=float)
                except ValueError:
                    raise ValueError("map_loss must be a rectangular table (a list of rows of "
                                     "equal length)") from None
                want = (len(self.map_w), len(self.map_T))
                if tab.shape != want:
                    raise ValueError(f"map_loss has shape {tab.shape} but the axes give {want} "
                                     "(one row per map_w value, one column per map_T value)")
                if np.any(tab < 0) or not np.all(np.isfinite(tab)):
                    raise ValueError("map_loss values must be finite and non-negative (N*m of "
                                     "loss magnitude; the block applies the sign)")
            return self

    inputs = (
        Port("w_M", 1, "rad/s", "motor-side speed"),
        Port("T_w", 1, "N*m", "wheel-side load torque (resists forward rotation if > 0)"),
    )
    outputs = (
        Port("T_L", 1, "N*m", "load torque on the motor shaft"),
        Port("w_w", 1, "rad/s", "wheel-side speed"),
        Port("P_loss", 1, "W", "gearbox loss power (>= 0)"),
    )
    feedthrough = {"T_L": ("w_M", "T_w"), "w_w": ("w_M",), "P_loss": ("w_M", "T_w")}

    output = staticmethod(gearbox_output)

    def record(self) -> GearboxRecord:
        q = self.params
        if q.loss == "map":
            mw = np.asarray(q.map_w, dtype=float)
            mT = np.asarray(q.map_T, dtype=float)
            ml = np.asarray(q.map_loss, dtype=float)
        else:
            mw = np.array([0.0, 1.0])
            mT = np.array([0.0, 1.0])
            ml = np.zeros((2, 2))
        return GearboxRecord(
            k_g=q.k_g, mode=LOSS_MODES[q.loss], T_c=0.0 if q.T_c is None else q.T_c,
            eta=1.0 if q.eta is None else q.eta, w_eps=q.w_eps, map_w=mw, map_T=mT,
            map_loss=ml)
