"""Traction battery for the simplified powertrain: state of charge, terminal voltage, loss.

``vehicle.battery``

| port   | dir | width | unit | depends on (same instant) | meaning                               |
|--------|-----|-------|------|---------------------------|---------------------------------------|
| P      | in  | 1     | W    |                           | DC power of the consumers (> 0 drawn) |
| SOC    | out | 1     | 1    |                           | state of charge Q/Q_cap               |
| v      | out | 1     | V    | P                         | terminal voltage                      |
| i      | out | 1     | A    | P                         | current (> 0 discharging)             |
| P_loss | out | 1     | W    | P                         | internal loss (≥ 0)                   |
| P_chem | out | 1     | W    | P                         | power taken from the stored energy    |

State: the charge Q (A·s), Q(0) = SOC0·Q_cap, SOC = Q/Q_cap. The open-circuit voltage is
constant or a table V_oc(SOC) (linear, clamped). The load is P_t = P + P_aux.

``rint`` (open-circuit voltage behind a resistance R)::

    v = V_oc − R·i,  v·i = P_t   →   i = 2·P_t / (V_oc + √(V_oc² − 4·R·P_t))
    P_loss = R·i²,  P_chem = V_oc·i = P_t + P_loss,  dQ/dt = −i

(the root with the higher voltage, written without the cancellation of
(V_oc − √…)/(2R) at small power). Above P_t = V_oc²/(4R), the maximum power the cell can
give, the square root has no real value: the battery then delivers that maximum,
i = V_oc/(2R) at v = V_oc/2 (the consumers get less than they ask; the balance
P_chem = v·i + P_loss still holds). For the Table 2.2-like pack (360 V, 0.06 Ω) that is
540 kW, far above the drives.

``efficiency`` (constant charge and discharge efficiency, no voltage drop)::

    P_chem = P_t/η_d (P_t ≥ 0),  P_t·η_c (P_t < 0);  v = V_oc,  i = P_t/V_oc
    P_loss = P_chem − P_t ≥ 0,  dQ/dt = −P_chem/V_oc

In both models the stored energy changes by dE = V_oc·dQ = −P_chem·dt, so
∫P_chem dt = ∫P_t dt + ∫P_loss dt (tested). Capacity: ``Q_Ah``, or ``E_kWh`` with
Q_cap = E/mean(V_oc over SOC 0…1) (the energy between empty and full). SOC is not
clamped: a run that leaves [0, 1] shows it. Sources: the R_int battery model of
ADVISOR/FASTSim-type cycle tools (e.g. Johnson, "Battery performance models in
ADVISOR", J. Power Sources 110, 2002); thesis §2.2 (battery = EMF + internal resistance).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np
from pydantic import PrivateAttr, model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register
from blocksim.blocks.core.lookup import load_table_1d
from blocksim.kernels import check_axis, interp1


class BatteryRecord(NamedTuple):
    model: int  # 0 rint, 1 efficiency
    R: float  # ohm
    eta_c: float  # 1
    eta_d: float  # 1
    soc: np.ndarray  # 1, V_oc table axis
    V_oc: np.ndarray  # V
    V_const: int  # 1: every V_oc entry the same (a constant open-circuit voltage)
    Q_cap: float  # A*s
    P_aux: float  # W


def battery_state(x, u, p):
    """(SOC, V_oc, v, i, P_loss, P_chem) at charge x[0] and consumer power u[0]."""
    soc = x[0] / p.Q_cap
    if p.V_const == 1 and x[0] == x[0]:  # interp1 of a constant table: V_oc[0] exactly
        # (for every soc but nan, and soc is nan only where the charge is)
        V = p.V_oc[0]
    else:
        V = interp1(p.soc, p.V_oc, soc)
    P = u[0] + p.P_aux
    if p.model == 0:
        disc = V * V - 4.0 * p.R * P
        if disc < 0.0:
            i = V / (2.0 * p.R)
        else:
            i = 2.0 * P / (V + math.sqrt(disc))
        P_loss = p.R * i * i
        return soc, V, V - p.R * i, i, P_loss, V * i
    P_chem = P / p.eta_d if P >= 0.0 else P * p.eta_c
    return soc, V, V, P / V, P_chem - P, P_chem


def battery_output(t, x, z, u, p, y):
    soc, V, v, i, P_loss, P_chem = battery_state(x, u, p)
    y[0] = soc
    y[1] = v
    y[2] = i
    y[3] = P_loss
    y[4] = P_chem


def battery_derivative(t, x, z, u, p, dx):
    soc, V, v, i, P_loss, P_chem = battery_state(x, u, p)
    # rint: dQ/dt = −i (= −P_chem/V_oc, P_chem = V_oc·i, without the division)
    dx[0] = -i if p.model == 0 else -P_chem / V


@register("vehicle.battery")
class Battery(Block):
    """Battery: dQ/dt = −P_chem/V_oc(SOC), SOC = Q/Q_cap; ``rint``: v = V_oc − R·i with
    v·i = P + P_aux, P_loss = R·i²; ``efficiency``: P_chem = P_t/η_d or P_t·η_c
    [W, V, A, 1]. Energy: ∫P_chem = ∫(P + P_aux) + ∫P_loss. Module docstring: equations,
    the power limit V_oc²/(4R), sources.
    """

    class Params(BlockParams):
        model: Literal["rint", "efficiency"] = Param("rint", description="rint (internal "
                                                     "resistance) or efficiency (constant)")
        V_oc: float | None = Param(None, unit="V", description="constant open-circuit voltage",
                                   gt=0)
        V_oc_soc: list[float] | None = Param(None, unit="1", description="SOC breakpoints of "
                                             "an open-circuit voltage table")
        V_oc_values: list[float] | None = Param(None, unit="V", description="open-circuit "
                                                "voltage at V_oc_soc")
        V_oc_file: Path | None = Param(None, description="CSV/NPZ 1-D table SOC → V_oc "
                                       "(as lookup.table_1d reads it)")
        R: float | None = Param(None, unit="ohm", description="internal resistance (model: "
                                "rint)", gt=0)
        eta_charge: float | None = Param(None, unit="1", description="charge efficiency "
                                         "(model: efficiency)", gt=0, le=1)
        eta_discharge: float | None = Param(None, unit="1", description="discharge efficiency "
                                            "(model: efficiency)", gt=0, le=1)
        Q_Ah: float | None = Param(None, unit="A*h", description="charge capacity", gt=0)
        E_kWh: float | None = Param(None, unit="kW*h", description="energy capacity (instead "
                                    "of Q_Ah)", gt=0)
        SOC0: float = Param(unit="1", description="initial state of charge", ge=0, le=1)
        P_aux: float = Param(0.0, unit="W", description="auxiliary load added to P", ge=0)

        _table: tuple = PrivateAttr(())

        @model_validator(mode="after")
        def _check(self) -> Battery.Params:
            ways = [n for n, v in (("V_oc", self.V_oc), ("V_oc_file", self.V_oc_file),
                                   ("V_oc_soc/V_oc_values", self.V_oc_soc or self.V_oc_values))
                    if v is not None]
            if len(ways) != 1:
                raise ValueError("give the open-circuit voltage one way: V_oc (constant), "
                                 "V_oc_soc with V_oc_values, or V_oc_file"
                                 + (f" (got {', '.join(ways)})" if ways else ""))
            if self.V_oc is not None:
                soc, V = np.array([0.0, 1.0]), np.array([self.V_oc, self.V_oc])
            elif self.V_oc_file is not None:
                try:
                    soc, V = load_table_1d(self.V_oc_file)
                except OSError as exc:
                    raise ValueError(f"V_oc_file {self.V_oc_file}: {exc}") from None
            else:
                if self.V_oc_soc is None or self.V_oc_values is None:
                    raise ValueError("a V_oc table needs both V_oc_soc and V_oc_values")
                soc = np.asarray(self.V_oc_soc, dtype=float)
                V = np.asarray(self.V_oc_values, dtype=float)
            check_axis("V_oc_soc (SOC breakpoints)", soc)
            if V.shape != soc.shape:
                raise ValueError(f"the V_oc table has {V.size} voltages for {soc.size} SOC "
                                 "breakpoints; give one voltage per breakpoint")
            if not np.all(np.isfinite(V)) or np.any(V <= 0.0):
                raise ValueError("open-circuit voltages must be finite and positive (V)")
            if self.model == "rint" and self.R is None:
                raise ValueError("model: rint needs R (internal resistance, ohm > 0)")
            if self.model == "efficiency" and (self.eta_charge is None
                                               or self.eta_discharge is None):
                raise ValueError("model: efficiency needs eta_charge and eta_discharge "
                                 "(0 < eta <= 1)")
            if (self.Q_Ah is None) == (self.E_kWh is None):
                raise ValueError("give the capacity one way: Q_Ah (charge) or E_kWh (energy)")
            self._table = (np.ascontiguousarray(soc), np.ascontiguousarray(V))
            return self

        def capacity(self) -> float:
            """Q_cap [A·s]; from E_kWh through the mean open-circuit voltage over SOC 0…1."""
            if self.Q_Ah is not None:
                return self.Q_Ah * 3600.0
            soc, V = self._table
            s = np.unique(np.concatenate([[0.0, 1.0], soc[(soc > 0.0) & (soc < 1.0)]]))
            v = np.interp(s, soc, V)  # clamped like the kernel: exact for the table
            mean_V = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(s)))
            return self.E_kWh * 3.6e6 / mean_V

    inputs = (Port("P", 1, "W", "DC power of the consumers (> 0 discharging)"),)
    outputs = (
        Port("SOC", 1, "1", "state of charge"),
        Port("v", 1, "V", "terminal voltage"),
        Port("i", 1, "A", "battery current (> 0 discharging)"),
        Port("P_loss", 1, "W", "internal loss (>= 0)"),
        Port("P_chem", 1, "W", "power taken from the stored energy"),
    )
    feedthrough = {"SOC": (), "v": ("P",), "i": ("P",), "P_loss": ("P",), "P_chem": ("P",)}

    output = staticmethod(battery_output)
    derivative = staticmethod(battery_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 1

    def initial_cstates(self) -> np.ndarray:
        return np.array([self.params.SOC0 * self.params.capacity()])

    def record(self) -> BatteryRecord:
        q = self.params
        soc, V = q._table
        return BatteryRecord(
            model=0 if q.model == "rint" else 1, R=1.0 if q.R is None else q.R,
            eta_c=1.0 if q.eta_charge is None else q.eta_charge,
            eta_d=1.0 if q.eta_discharge is None else q.eta_discharge,
            soc=soc.copy(), V_oc=V.copy(), V_const=int(bool(np.all(V == V[0]))),
            Q_cap=q.capacity(), P_aux=q.P_aux)
