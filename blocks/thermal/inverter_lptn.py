"""Inverter LPTN (thesis §2.5, Fig 2.10, Table 2.6) with junction: ``thermal.inverter_lptn``.

The thesis' three nodes — case, heat sink, ambient (fixed; 25 °C coolant) — with
R_case–sink = 0.0043 K/W, R_sink–ambient = 0.0073 K/W and C_sink = 1238 J/K (Table 2.6),
extended by the junction–case path of the MOSFETs from the device data file the inverter
loss model uses (``R_th_jc`` per switch, Foster terms ``zth_jc_R``/``zth_jc_tau``):

    junction ─ R_jc/n_sw ─ case ─ R_cs ─ sink ─ R_sa ─ ambient (fixed)
      C_jc·n_sw           C_case       C_sink

The n_sw switches (six in the thesis) share the loss equally and are lumped into one
junction path: n_sw identical paths in parallel carry the total loss P, so the lumped path
has R/n_sw and C·n_sw and its temperature is the junction temperature of each switch.

Junction–case model (``jc_model``):
- ``lumped`` (default): one node, R_jc = R_th_jc and C_jc = τ_jc/R_th_jc with
  τ_jc = Σ R_i·τ_i / Σ R_i, the first moment (Elmore delay) of the Foster step response
  Z_th(t) = Σ R_i·(1 − e^{−t/τ_i}): the single RC with the same DC value and the same
  area between Z_th(∞) and Z_th(t).
- ``cauer``: the Foster network converted exactly to a Cauer ladder (continued-fraction
  expansion of Z(s) = Σ R_i/(1 + s·τ_i) at s → ∞), whose nodes are physical heat
  capacities and so can be connected to the case node; with the case held at a fixed
  temperature its junction step response equals the Foster curve. Nodes junction,
  jc_2, …, jc_n.
Without Foster terms only ``lumped`` with an explicit ``C_jc`` [J/K per switch] works.

Case capacitance ``C_case`` is not in the thesis (ASSUMED in inverter_thermal_ref.yaml:
the copper baseplates of the three half-bridge modules).

Ports

| name | dir | width | unit | depends on | meaning                                      |
|------|-----|-------|------|------------|----------------------------------------------|
| P    | in  | 1     | W    | —          | total loss of the n_sw MOSFETs (eq 2.14)     |
| T_amb| in  | 1     | degC | —          | ambient temperature (only ``ambient_input``) |
| T    | out | n     | degC | state      | junction (…jc_k), case, sink temperatures    |
| T_j  | out | 1     | degC | state      | junction temperature (feeds R_ds,on(T_j))    |

States and forms as :mod:`~blocksim.blocks.thermal.lptn` (exact ZOH with ``Ts``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import model_validator

from blocksim import BlockParams, Param, Port, register
from blocksim.blocks.thermal.lptn import Network, NetworkBlock, build_network
from blocksim.blocks.thermal.pmsm_lptn import fill_from_file


def foster_to_cauer(R: Any, tau: Any) -> tuple[np.ndarray, np.ndarray]:
    """Cauer ladder (R_k, C_k), junction first, with the impedance of a Foster network.

    Z(s) = Σ R_i/(1 + s·τ_i) = N(s)/D(s); the ladder C_1 ∥ (R_1 + (C_2 ∥ (R_2 + …)))
    follows from alternately removing s·C_k = lim Y/s and R_k = lim Z at s → ∞.
    """
    R = np.asarray(R, dtype=float)
    tau = np.asarray(tau, dtype=float)
    n = R.shape[0]
    D = np.array([1.0])
    for t in tau:
        D = np.polymul(D, [t, 1.0])
    N = np.zeros(1)
    for i in range(n):
        term = np.array([R[i]])
        for j in range(n):
            if j != i:
                term = np.polymul(term, [tau[j], 1.0])
        N = np.polyadd(N, term)
    num, den = D, N  # admittance Y = num/den, deg num = deg den + 1
    Rc, Cc = [], []
    for _ in range(n):
        c = num[0] / den[0]
        Cc.append(c)
        rest = np.polysub(num, np.polymul([c, 0.0], den))[1:]  # drop the cancelled lead
        # impedance of what is left: den / rest, equal degrees
        r = den[0] / rest[0]
        Rc.append(r)
        nxt = np.polysub(den, r * rest)[1:]
        num, den = rest, nxt
        if den.size == 0 or np.allclose(den, 0.0):
            break
    return np.asarray(Rc), np.asarray(Cc)


class InverterThermalParams(BlockParams):
    """Table 2.6, the junction–case data of the device file and the case assumption."""

    data: Path | None = Param(None, description="parameter file (e.g. inverter_thermal_ref."
                              "yaml) supplying unset fields")
    device: Path | None = Param(None, description="device data file (sic_mosfet_<part>.yaml) "
                                "supplying R_th_jc, zth_jc_R, zth_jc_tau")
    R_sa: float = Param(unit="K/W", description="sink–ambient resistance (Table 2.6)", gt=0)
    R_cs: float = Param(unit="K/W", description="case–sink resistance (Table 2.6)", gt=0)
    C_sink: float = Param(unit="J/K", description="heat-sink capacitance (Table 2.6)", gt=0)
    C_case: float = Param(unit="J/K", description="case capacitance (all modules)", gt=0)
    T_amb: float = Param(unit="degC", description="ambient / coolant temperature (thesis: 25)")
    ambient_input: bool = Param(False, description="take the ambient temperature from input "
                                "port T_amb (the parameter then sets only the initial state)")
    n_sw: int = Param(6, unit="1", description="switches sharing the loss", gt=0)
    R_th_jc: float = Param(unit="K/W", description="junction–case resistance per switch", gt=0)
    zth_jc_R: list[float] | None = Param(None, unit="K/W", description="Foster resistances")
    zth_jc_tau: list[float] | None = Param(None, unit="s", description="Foster time constants")
    C_jc: float | None = Param(None, unit="J/K", description="junction capacitance per switch "
                               "(none: from the Foster terms)", gt=0)
    jc_model: Literal["lumped", "cauer"] = Param("lumped", description="junction–case network")
    Ts: float | None = Param(None, unit="s", description="exact-ZOH sample period", gt=0)
    T0: float | list[float] | None = Param(None, unit="degC", description="initial node "
                                           "temperatures (none: T_amb)")

    @model_validator(mode="before")
    @classmethod
    def _from_files(cls, values: Any) -> Any:
        return fill_from_file(cls, fill_from_file(cls, values, "data"), "device")

    @model_validator(mode="after")
    def _foster(self) -> Any:
        R, tau = self.zth_jc_R, self.zth_jc_tau
        if (R is None) != (tau is None):
            raise ValueError("give both zth_jc_R and zth_jc_tau (Foster terms) or neither")
        if R is not None:
            if len(R) != len(tau) or not R:
                raise ValueError(f"zth_jc_R has {len(R)} terms but zth_jc_tau {len(tau)}: one "
                                 "time constant per resistance")
            if min(R) <= 0 or min(tau) <= 0:
                raise ValueError("Foster resistances and time constants must be positive")
            if abs(sum(R) - self.R_th_jc) > 1e-3 * self.R_th_jc:
                raise ValueError(f"the Foster resistances sum to {sum(R):.6g} K/W but R_th_jc = "
                                 f"{self.R_th_jc} K/W; make them agree")
        if self.jc_model == "cauer" and R is None:
            raise ValueError("jc_model 'cauer' needs the Foster terms zth_jc_R, zth_jc_tau")
        if self.jc_model == "lumped" and R is None and self.C_jc is None:
            raise ValueError("no junction capacitance: give C_jc or the Foster terms "
                             "(e.g. device: sic_mosfet_cab450m12xm3.yaml)")
        return self


def junction_case(p: InverterThermalParams) -> tuple[np.ndarray, np.ndarray]:
    """(R_k, C_k) of the junction–case chain for ONE switch, junction first."""
    if p.jc_model == "cauer":
        return foster_to_cauer(p.zth_jc_R, p.zth_jc_tau)
    if p.C_jc is not None:
        return np.array([p.R_th_jc]), np.array([p.C_jc])
    R, tau = np.asarray(p.zth_jc_R), np.asarray(p.zth_jc_tau)
    tau_jc = float(R @ tau / R.sum())
    return np.array([p.R_th_jc]), np.array([tau_jc / p.R_th_jc])


def inverter_network(p: InverterThermalParams) -> Network:
    """Junction chain (n_sw in parallel) + case + sink + fixed ambient; input P at junction."""
    Rj, Cj = junction_case(p)
    names = ["junction"] + [f"jc_{k + 2}" for k in range(len(Rj) - 1)]
    nodes = [{"name": nm, "C": c * p.n_sw} for nm, c in zip(names, Cj, strict=True)]
    nodes += [{"name": "case", "C": p.C_case}, {"name": "sink", "C": p.C_sink},
              {"name": "ambient", "T": p.T_amb}]
    chain = names + ["case"]
    edges = [{"a": chain[k], "b": chain[k + 1], "R": r / p.n_sw} for k, r in enumerate(Rj)]
    edges += [{"a": "case", "b": "sink", "R": p.R_cs}, {"a": "sink", "b": "ambient", "R": p.R_sa}]
    return build_network(nodes, edges, ["junction"])


@register("thermal.inverter_lptn")
class InverterLPTN(NetworkBlock):
    """Inverter thermal network (thesis Fig 2.10, Table 2.6) + MOSFET junction–case.

    Input P [W] total MOSFET loss; outputs the node temperatures T and the junction
    temperature T_j [degC]; ambient fixed at T_amb. See the module docstring.
    """

    Params = InverterThermalParams
    inputs = (Port("P", 1, "W", "total loss of the n_sw MOSFETs, into the junction"),)

    def build(self) -> Network:
        return inverter_network(self.params)

    def fixed_from_input(self) -> bool:
        return bool(self.params.ambient_input)

    def input_ports(self) -> tuple[Port, ...]:
        if self.params.ambient_input:
            return (*self.inputs, Port("T_amb", 1, "degC", "ambient / coolant temperature"))
        return self.inputs

    def selected_outputs(self) -> tuple[tuple[Port, str], ...]:
        return ((Port("T_j", 1, "degC", "junction temperature"), "junction"),)
