"""Simplified electric drive (thesis §3.5): ideal motor, capability limit, lossy gear.

``vehicle.motor_simple`` — one motor with its reduction gear, seen from the wheel.

| port   | dir | width | unit  | depends on (same instant) | meaning                              |
|--------|-----|-------|-------|---------------------------|--------------------------------------|
| T_ref  | in  | 1     | N*m   |                           | motor torque reference               |
| w_w    | in  | 1     | rad/s |                           | wheel speed                          |
| T_w    | out | 1     | N*m   | w_w                       | torque delivered to the wheel        |
| T_e    | out | 1     | N*m   | w_w                       | electromagnetic torque               |
| w_M    | out | 1     | rad/s | w_w                       | motor speed k_g·ω_w                  |
| P_elec | out | 1     | W     | w_w                       | DC power drawn (< 0 regenerating)    |
| P_loss | out | 1     | W     | w_w                       | motor + bearing + gear loss (≥ 0)    |

Equations (state: T_e, the torque the current control has built up)::

    ω_M = k_g·ω_w                                                  (gear, eq 2.21)
    T_cap = T_max(ω_M)   capability curve at build time (capability_table)
    τ·dT_e/dt = clamp(T_ref, −T_cap, T_cap) − T_e    first-order torque response
    T_e,out = clamp(T_e, −T_cap, T_cap)        (the limit also holds while ω_M rises)
    T_L = T_e − B·ω_M                          shaft torque into the gear (eq 2.11, B)
    T_loss = m·sat(ω_M/ω_ε),  m = |T_L|·(1 − η_g)     motoring (T_L·ω_M > 0)
                              m = |T_L|·(1/η_g − 1)   regenerating
    T_w = k_g·(T_L − T_loss)                   (eq 2.21: T_L = T_w/k_g + T_loss)
    P_elec = T_e·ω_M + P_loss,m
    P_loss = P_loss,m + B·ω_M² + T_loss·ω_M  ≥ 0

so that P_elec = T_w·ω_w + P_loss exactly in both power-flow directions. The gear loss
is the ``proportional`` model of ``mechanical.gearbox`` written for a known input torque:
motoring, the wheel gets η_g of the shaft power; regenerating, the motor gets η_g of the
wheel power (T_w = k_g·T_L/η_g). Below |ω_M| = ω_ε the loss sign is smoothed linearly
(no stiction model), as in the gearbox. Motor loss P_loss,m (``electric``):
- ``constant``: P_loss,m = P_m·(1/η_m − 1) motoring, |P_m|·(1 − η_m) generating,
  P_m = T_e·ω_M (zero at standstill: no stall copper loss, a limit of the model);
- ``efficiency_map``: the same with η_m(ω_M, T_e) from a table file;
- ``loss_map``: P_loss,m(ω_M, T_e) from a table file (preferred: finite at standstill).
Map files: 2-D CSV or NPZ as ``lookup.table_2d`` reads them (x0 = motor speed in rad/s,
x1 = torque in N·m); an axis that starts at a negative value is used signed (four
quadrants), otherwise the map is mirrored (|ω_M|, |T_e|). Bilinear, clamped.

Inertia. The motor is not a mechanical state here: the wheel it drives carries the
rotor and gear inertia reflected to the wheel (eq 3.7, with the factor k_g² the thesis'
"J/k_g" means), J_wheel = J_w + (J_m + J'_g)·k_g² — :func:`wheel_inertia`. Sign
convention: forward rotation and driving torque positive; T_e < 0 with ω_M > 0 is
regeneration. Sources: thesis §3.5, eqs 2.11, 2.21, 3.7; the loss convention of
``mechanical.gearbox`` (Modelica LossyGear power-flow view).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np
from pydantic import PrivateAttr, model_validator

from blocksim import Block, Param, Port, SampleTime, register
from blocksim.blocks.core.lookup import load_table_2d
from blocksim.kernels import check_axis, interp2, sat_ratio

from .capability_table import (
    CapabilityParams,
    capability_clamp,
    capability_flat,
    capability_floor,
    capability_scale,
)

ELECTRIC_MODES = {"constant": 0, "efficiency_map": 1, "loss_map": 2}


def wheel_inertia(J_w: float, J_m: float, k_g: float, J_g: float = 0.0) -> float:
    """Inertia of a driven wheel with its motor and gear reflected to it (eq 3.7) [kg·m²]:
    J_w + (J_m + J'_g)·k_g², J'_g the gear inertia seen from the motor shaft (eq 2.19)."""
    return float(J_w + (J_m + J_g) * k_g * k_g)


class MotorSimpleRecord(NamedTuple):
    k_g: float  # 1
    gear_motoring: float  # 1, 1 − η_g (gear loss per shaft torque, motoring)
    gear_regen: float  # 1, 1/η_g − 1 (regenerating)
    w_eps: float  # rad/s
    tau: float  # s
    B: float  # N*m*s/rad
    mode: int  # ELECTRIC_MODES
    loss_motoring: float  # 1, 1/η_m − 1 (constant: loss per mechanical power, motoring)
    loss_generating: float  # 1, 1 − η_m (generating)
    cap_w: np.ndarray  # rad/s
    cap_T: np.ndarray  # N*m
    cap_scale: float  # grid cells per rad/s (capability_scale)
    cap_flat: float  # rad/s, end of the plateau (capability_flat)
    cap_floor: np.ndarray  # N*m, lower bounds of T_max per guessed cell (capability_floor)
    map_w: np.ndarray  # rad/s
    map_T: np.ndarray  # N*m
    map_v: np.ndarray  # 1 (efficiency) or W (loss)
    signed_w: int  # 1: map speed axis signed
    signed_T: int  # 1: map torque axis signed


def motor_loss(T_e, w_M, p):
    """Electrical loss of the motor [W] at torque T_e and speed w_M (``electric`` mode)."""
    P_m = T_e * w_M
    if p.mode == 0:  # the factors of the constant efficiency precomputed (same values)
        if P_m >= 0.0:
            return P_m * p.loss_motoring
        return -P_m * p.loss_generating
    if p.mode == 1:
        a = w_M if p.signed_w == 1 else abs(w_M)
        b = T_e if p.signed_T == 1 else abs(T_e)
        eta = interp2(p.map_w, p.map_T, p.map_v, a, b)
        if P_m >= 0.0:
            return P_m * (1.0 / eta - 1.0)
        return -P_m * (1.0 - eta)
    a = w_M if p.signed_w == 1 else abs(w_M)
    b = T_e if p.signed_T == 1 else abs(T_e)
    return max(interp2(p.map_w, p.map_T, p.map_v, a, b), 0.0)


def motor_simple_output(t, x, z, u, p, y):
    w_M = p.k_g * u[1]
    T_e = capability_clamp(p.cap_w, p.cap_T, p.cap_scale, p.cap_flat, p.cap_floor, w_M,
                           x[0])
    T_L = T_e - p.B * w_M
    if T_L * w_M > 0.0:
        m = abs(T_L) * p.gear_motoring
    else:
        m = abs(T_L) * p.gear_regen
    T_loss = m * sat_ratio(w_M, p.w_eps)
    P_m = motor_loss(T_e, w_M, p)
    y[0] = p.k_g * (T_L - T_loss)
    y[1] = T_e
    y[2] = w_M
    y[3] = T_e * w_M + P_m
    y[4] = P_m + p.B * w_M * w_M + T_loss * w_M


def motor_simple_derivative(t, x, z, u, p, dx):
    T_ref = capability_clamp(p.cap_w, p.cap_T, p.cap_scale, p.cap_flat, p.cap_floor,
                             p.k_g * u[1], u[0])
    dx[0] = (T_ref - x[0]) / p.tau


@register("vehicle.motor_simple")
class MotorSimple(Block):
    """Simplified drive: τ·dT_e/dt = clamp(T_ref, ±T_max(ω_M)) − T_e, ω_M = k_g·ω_w,
    T_w = k_g·(T_e − B·ω_M − T_loss) with a gear efficiency in both power-flow
    directions, P_elec = T_w·ω_w + P_loss [N·m, rad/s, W] (thesis §3.5, eqs 2.11, 2.21).

    T_max(ω_M) is the machine's capability curve, computed at build time from ``machine``
    (capability_table), or the envelope of an efficiency map (``capability_map``). The
    motor inertia is not a state: give the driven wheel J_w + (J_m + J'_g)·k_g² (eq 3.7,
    :func:`wheel_inertia`). Motor loss from a constant efficiency, an efficiency map or a
    loss map. Module docstring: equations, signs.
    """

    class Params(CapabilityParams):
        k_g: float = Param(unit="1", description="gear ratio ω_M/ω_w (Table 3.1: 7)", gt=0)
        eta_g: float = Param(1.0, unit="1", description="gear efficiency, both power-flow "
                             "directions", gt=0, le=1)
        tau: float = Param(unit="s", description="time constant of the torque response", gt=0)
        B: float = Param(0.0, unit="N*m*s/rad", description="viscous friction on the motor "
                         "shaft (eq 2.11; the thesis sets 0)", ge=0)
        electric: Literal["constant", "efficiency_map", "loss_map"] = Param(
            "constant", description="motor loss model")
        eta_m: float | None = Param(None, unit="1", description="motor efficiency (electric: "
                                    "constant)", gt=0, le=1)
        map_file: Path | None = Param(None, description="CSV/NPZ table over (ω_M rad/s, T_e "
                                      "N*m): efficiency (1) or loss (W)")
        w_eps: float = Param(0.1, unit="rad/s", description="motor speed below which the gear "
                             "loss sign is smoothed linearly", gt=0)
        T_e0: float = Param(0.0, unit="N*m", description="initial electromagnetic torque")

        _map: tuple = PrivateAttr(())

        @model_validator(mode="after")
        def _check(self) -> MotorSimple.Params:
            if self.electric == "constant":
                if self.eta_m is None:
                    raise ValueError("electric: constant needs eta_m (motor efficiency, "
                                     "0 < eta_m <= 1)")
                if self.map_file is not None:
                    raise ValueError("map_file is used only with electric: efficiency_map or "
                                     "loss_map")
                return self
            if self.map_file is None:
                raise ValueError(f"electric: {self.electric} needs map_file (CSV/NPZ table "
                                 "over motor speed in rad/s and torque in N*m)")
            if self.eta_m is not None:
                raise ValueError("eta_m is used only with electric: constant")
            self._map = _load_map(self.map_file, self.electric)
            return self

    inputs = (
        Port("T_ref", 1, "N*m", "motor torque reference"),
        Port("w_w", 1, "rad/s", "wheel speed"),
    )
    outputs = (
        Port("T_w", 1, "N*m", "torque delivered to the wheel"),
        Port("T_e", 1, "N*m", "electromagnetic torque"),
        Port("w_M", 1, "rad/s", "motor speed"),
        Port("P_elec", 1, "W", "DC electric power drawn (< 0 regenerating)"),
        Port("P_loss", 1, "W", "motor, bearing and gear loss (>= 0)"),
    )
    feedthrough = {"T_w": ("w_w",), "T_e": ("w_w",), "w_M": ("w_w",), "P_elec": ("w_w",),
                   "P_loss": ("w_w",)}

    output = staticmethod(motor_simple_output)
    derivative = staticmethod(motor_simple_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 1

    def initial_cstates(self) -> np.ndarray:
        return np.array([self.params.T_e0])

    def record(self) -> MotorSimpleRecord:
        q = self.params
        cap = q.capability()
        if q.electric == "constant":
            mw, mT, mv = np.array([0.0, 1.0]), np.array([0.0, 1.0]), np.ones((2, 2))
        else:
            mw, mT, mv = q._map
        eta_m = 1.0 if q.eta_m is None else q.eta_m
        return MotorSimpleRecord(
            k_g=q.k_g, gear_motoring=1.0 - q.eta_g, gear_regen=1.0 / q.eta_g - 1.0,
            w_eps=q.w_eps, tau=q.tau, B=q.B, mode=ELECTRIC_MODES[q.electric],
            loss_motoring=1.0 / eta_m - 1.0, loss_generating=1.0 - eta_m,
            cap_w=cap.w.copy(), cap_T=cap.T.copy(), cap_scale=capability_scale(cap.w),
            cap_flat=capability_flat(cap.w, cap.T), cap_floor=capability_floor(cap.w, cap.T),
            map_w=mw.copy(), map_T=mT.copy(),
            map_v=mv.copy(), signed_w=int(mw[0] < 0.0), signed_T=int(mT[0] < 0.0))


def _load_map(path: Path, kind: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(speed axis, torque axis, table) of a motor map file, checked."""
    try:
        w, T, v = load_table_2d(path)
        check_axis(f"speed axis (x0) of {path}", w)
        check_axis(f"torque axis (x1) of {path}", T)
    except OSError as exc:
        raise ValueError(f"map_file {path}: {exc}") from None
    if v.shape != (w.shape[0], T.shape[0]):
        raise ValueError(f"{path}: table shape {v.shape} does not match the axes "
                         f"({w.shape[0]}, {T.shape[0]})")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{path}: the table has non-finite entries")
    if kind == "efficiency_map" and (np.any(v <= 0.0) or np.any(v > 1.0)):
        raise ValueError(f"{path}: efficiencies must be in (0, 1], got {v.min():g} to "
                         f"{v.max():g}")
    if kind == "loss_map" and np.any(v < 0.0):
        raise ValueError(f"{path}: losses must be >= 0 W, got {v.min():g}")
    return (np.ascontiguousarray(w, dtype=float), np.ascontiguousarray(T, dtype=float),
            np.ascontiguousarray(v, dtype=float))
