"""DC supply: battery EMF with internal resistance and inductance, DC cable, DC-link capacitor.

Circuit (thesis Fig 2.5, Table 2.2): the battery EMF E in series with R_dc, L_dc and the
cable resistance R_c feeds the DC-link node; at the node the capacitor C_dc with its ESR
R_esr and the inverter (drawing i_dc) are in parallel.

States: x = [i_bat (A), v_C (V)], the battery/cable current and the capacitor voltage.
Capacitor current i_C = i_bat − i_dc; terminal voltage of the link

    v_dc = v_C + R_esr·(i_bat − i_dc)                                           [V]
    L_dc·di_bat/dt = E − (R_dc + R_c)·i_bat − v_dc
                   = E − (R_dc + R_c + R_esr)·i_bat − v_C + R_esr·i_dc          [V]
    C_dc·dv_C/dt   = i_bat − i_dc                                               [A]

Powers: P_bat = E·i_bat (power delivered by the EMF), P_dc = v_dc·i_dc (to the inverter),
P_loss_dc = (R_dc + R_c)·i_bat² + R_esr·(i_bat − i_dc)²  (battery, cable and ESR losses),
and the energy balance  P_bat = P_dc + P_loss_dc + d/dt(½·L_dc·i_bat² + ½·C_dc·v_C²).
In steady state (i_bat = i_dc) this is the thesis' eq 2.13 relation between battery power,
DC-link power and DC-side losses, and v_dc = E − (R_dc + R_c)·i_dc.

Natural frequency and damping of the link (characteristic polynomial of the two states):
s² + (R_dc + R_c + R_esr)/L_dc·s + 1/(L_dc·C_dc) = 0, ω_0 = 1/√(L_dc·C_dc),
ζ = (R_dc + R_c + R_esr)/2·√(C_dc/L_dc). With Table 2.2 ω_0 = 3651 rad/s (581 Hz) and
ζ = 7.8e-4: a very lightly damped resonance (the thesis gives no damping network).

| port      | dir | unit | depends on (same instant) | meaning                              |
|-----------|-----|------|---------------------------|--------------------------------------|
| i_dc      | in  | A    |                           | current drawn by the inverter        |
| v_dc      | out | V    | i_dc                      | DC-link voltage at the inverter      |
| v_C       | out | V    | —                         | capacitor voltage (state)            |
| i_bat     | out | A    | —                         | battery and cable current (state)    |
| P_bat     | out | W    | —                         | E·i_bat                              |
| P_loss_dc | out | W    | i_dc                      | R_dc, R_c and ESR losses             |

Algebraic loop: the inverter's i_dc = (P_ac + P_loss)/v_dc reads v_dc at the same instant,
and v_dc reads i_dc through the ESR, so ``dc.v_dc -> inv.v_dc`` with ``inv.i_dc -> dc.i_dc``
is an algebraic loop. Feed the inverter from ``v_C`` instead (no feedthrough); the error is
the ESR drop R_esr·i_C (0.865 mΩ × capacitor ripple current: ≈ 0.1 V at 100 A). ``v_dc``
remains available for logging and for blocks that do not feed back.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from blocksim import Block, BlockParams, Param, Port, SampleTime, register


class DCLinkRecord(NamedTuple):
    E: float
    R_dc: float
    L_dc: float
    R_c: float
    C_dc: float
    R_esr: float
    ideal: bool


def dc_link_output(t, x, z, u, p, y):
    if p.ideal:  # stiff, lossless source (see the class docstring)
        y[0] = p.E
        y[1] = p.E
        y[2] = u[0]
        y[3] = p.E * u[0]
        y[4] = 0.0
        return
    i_bat = x[0]
    v_c = x[1]
    i_c = i_bat - u[0]
    y[0] = v_c + p.R_esr * i_c
    y[1] = v_c
    y[2] = i_bat
    y[3] = p.E * i_bat
    y[4] = (p.R_dc + p.R_c) * i_bat * i_bat + p.R_esr * i_c * i_c


def dc_link_derivative(t, x, z, u, p, dx):
    i_bat = x[0]
    v_c = x[1]
    i_c = i_bat - u[0]
    v_dc = v_c + p.R_esr * i_c
    dx[0] = (p.E - (p.R_dc + p.R_c) * i_bat - v_dc) / p.L_dc
    dx[1] = i_c / p.C_dc


@register("electrical.dc_link")
class DCLink(Block):
    """Battery (E, R_dc, L_dc) + cable R_c + DC-link capacitor C_dc with ESR R_esr.

    v_dc = v_C + R_esr·(i_bat − i_dc)                                         [V]
    L_dc·di_bat/dt = E − (R_dc + R_c)·i_bat − v_dc,  C_dc·dv_C/dt = i_bat − i_dc
    P_bat = E·i_bat,  P_loss_dc = (R_dc + R_c)·i_bat² + R_esr·(i_bat − i_dc)²  [W]
    Initial state: i_bat = i_bat0, v_C = E − (R_dc + R_c)·i_bat0 (the steady state
    for a constant load i_dc = i_bat0) unless v_C0 is given. Feed the inverter from
    ``v_C`` to avoid the algebraic loop through the ESR (module docstring).
    With ``ideal: true`` the link is a stiff, lossless source (no states, R_dc, L_dc, R_c,
    C_dc and R_esr unused): v_dc = v_C = E, i_bat = i_dc, P_bat = E·i_dc, P_loss_dc = 0.
    (A series resistance would make v_dc depend on i_dc, and the inverter's i_dc on v_dc:
    an algebraic loop.) Use it where the LC resonance is
    not under study: Table 2.2's link (ω_0 = 3651 rad/s, ζ = 7.8e-4) feeding a drive whose
    current control makes it a constant-power load is unstable above a few hundred watts
    (negative incremental resistance −v²/P against R_dc + R_c + R_esr; docs/inverter.md).
    Source: thesis §2.2, Fig 2.5, Table 2.2, eq 2.13.
    """

    class Params(BlockParams):
        E: float = Param(unit="V", description="battery EMF (open-circuit voltage)", gt=0)
        R_dc: float = Param(unit="ohm", description="battery internal resistance", ge=0)
        L_dc: float = Param(unit="H", description="battery (and cable) inductance", gt=0)
        R_c: float = Param(unit="ohm", description="DC cable resistance", ge=0)
        C_dc: float = Param(unit="F", description="DC-link capacitance", gt=0)
        R_esr: float = Param(unit="ohm", description="ESR of the DC-link capacitor", ge=0)
        i_bat0: float = Param(0.0, unit="A", description="initial battery current")
        v_C0: float | None = Param(
            None, unit="V", description="initial capacitor voltage (none: steady state)"
        )
        ideal: bool = Param(False, description="stiff source: ignore L_dc and C_dc (no states)")

    inputs = (Port("i_dc", 1, "A", "DC current drawn by the inverter"),)
    outputs = (
        Port("v_dc", 1, "V", "DC-link voltage at the inverter terminals"),
        Port("v_C", 1, "V", "DC-link capacitor voltage (no feedthrough)"),
        Port("i_bat", 1, "A", "battery and cable current"),
        Port("P_bat", 1, "W", "power delivered by the battery EMF, E·i_bat"),
        Port("P_loss_dc", 1, "W", "losses in R_dc, R_c and the ESR"),
    )
    feedthrough = {
        "v_dc": ("i_dc",),
        "v_C": (),
        "i_bat": (),
        "P_bat": (),
        "P_loss_dc": ("i_dc",),
    }

    output = staticmethod(dc_link_output)
    derivative = staticmethod(dc_link_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def direct_feedthrough(self) -> dict[str, tuple[str, ...]]:
        if self.params.ideal:
            return {"v_dc": (), "v_C": (), "i_bat": ("i_dc",), "P_bat": ("i_dc",),
                    "P_loss_dc": ()}
        return super().direct_feedthrough()

    def n_cstates(self) -> int:
        return 0 if self.params.ideal else 2

    def initial_cstates(self) -> np.ndarray:
        pr = self.params
        if pr.ideal:
            return np.zeros(0)
        v_c0 = pr.E - (pr.R_dc + pr.R_c) * pr.i_bat0 if pr.v_C0 is None else pr.v_C0
        return np.array([pr.i_bat0, v_c0], dtype=np.float64)

    def record(self) -> DCLinkRecord:
        pr = self.params
        return DCLinkRecord(pr.E, pr.R_dc, pr.L_dc, pr.R_c, pr.C_dc, pr.R_esr, pr.ideal)
