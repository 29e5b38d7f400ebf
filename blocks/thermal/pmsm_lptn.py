"""Seven-node LPTN of the hairpin PMSM (thesis §2.5, Fig 2.9/2.11): ``thermal.pmsm_lptn``.

Nodes (thesis order) rotor core, permanent magnets, air gap, stator tooth, stator yoke,
stator frame and the coolant, a fixed node at ``T_coolant`` (65 °C in the thesis). The
thesis plots a *winding* temperature and says "the thermal resistance connects the stator
winding, the insulation, and the stator core", but does not list a winding node; with
``winding_node: true`` (default) the hairpin conductors are a node of their own between
the tooth and the yoke (8 nodes, 7 free); with ``false`` the conductors are lumped into
the stator-tooth node (the slot region), exactly the thesis' seven nodes, and the winding
temperature is that node's. Heat path (edges):

    rotor_core ─ magnet ─ air_gap ─ stator_tooth ─ stator_yoke ─ stator_frame ─ coolant
                                         └── winding ──┘        (winding_node: true)

Resistances from geometry and materials (λ W/m/K, lengths m, l = stack length):
- radial conduction in an annulus r_i→r_o (eq 2.24): ln(r_o/r_i)/(2π·l·λ)
- conduction along a path of length L through area s (eq 2.25): L/(s·λ)
- air gap (eq 2.27): R_gap = 1/(A·h), A = 2π·r_ag·l at the mid-gap radius; the thesis
  writes 1/(A·λ), which is not in K/W: its λ is read as the heat-transfer coefficient
  h = Nu·λ_air/(2δ) of an annular gap (hydraulic diameter 2δ). Nu = 2 (default) is the
  laminar, vortex-free limit, where the gap conducts like a still air layer
  (R_gap = δ/(λ_air·A)). The air-gap node sits in the middle: R_gap/2 to each side.
Capacitances C = ρ·V·c_p (eq 2.26) of each node's volume. Every node sits at the middle
radius of its region; each inter-node resistance is the sum of the two half-regions:

    R_rotor–magnet  = ln(r_pm,i/r_rc,m)/(2πlλ_fe) + (t_pm/2)/(λ_pm·n_pm·w_pm·l)
    R_magnet–gap    = (t_pm/2)/(λ_pm·n_pm·w_pm·l) + ln(r_ro/(r_ro − d_pm))/(2πlλ_fe)
                      + R_gap/2
    R_gap–tooth     = R_gap/2 + (h_s/2)/(λ_fe·Q·b_t·l)
    R_tooth–yoke    = (h_s/2)/(λ_fe·Q·b_t·l) + ln(r_sy,m/r_sb)/(2πlλ_fe)
    R_winding–tooth = [(b_s/2)/λ_cu + (t_en + t_lin)/λ_ins] / (2·Q·h_s·l)   (slot sides)
    R_winding–yoke  = [(h_s/2)/λ_cu + (n_L·t_en + t_lin)/λ_ins] / (Q·b_s·l)  (slot bottom)
    R_yoke–frame    = ln(r_so/r_sy,m)/(2πlλ_fe) + g_c/(λ_air·2π·r_so·l)
                      + ln(r_fr,m/r_so)/(2πlλ_fe)
    R_frame–coolant = ln(r_fo/r_fr,m)/(2πlλ_fe) + 1/(h_cool·2π·r_fo·l)

with r_pm,i = r_ro − d_pm − t_pm, r_rc,m = (r_ri + r_pm,i)/2, r_sb = r_si + h_s, r_sy,m =
(r_sb + r_so)/2, r_fo = r_so + t_fr, r_fr,m = r_so + t_fr/2, and the tooth width at the
middle of the slot b_t = 2π(r_si + h_s/2)/Q − b_s. Table 2.4's "width of slot" 14.2 mm is
read as the radial slot depth h_s and "slot thickness" 4.3 mm as the tangential slot width
b_s (four 3.5 mm hairpin layers fill 14.2 mm; 48 slots of 4.3 mm leave 3.9 mm teeth).

Volumes: rotor steel π(r_ro² − r_ri²)l − V_pm; magnets n_pm·w_pm·t_pm·l; air π(r_si² −
r_ro²)l; teeth π(r_sb² − r_si²)l − Q·h_s·b_s·l; yoke π(r_so² − r_sb²)l; frame π(r_fo² −
r_so²)l (steel: Table 2.5 has no aluminium); copper k_fill·h_s·b_s·Q·(l + 2·l_ew); slot
insulation (liner, enamel, resin) (1 − k_fill)·h_s·b_s·Q·l.

Losses: ``P_cu`` into the winding node (the stator-tooth node without one); ``P_fe``
split rotor : tooth : yoke = k_fe_rotor : (1 − k_fe_rotor)·k_fe_tooth : (1 − k_fe_rotor)·
(1 − k_fe_tooth), with k_fe_tooth by default the teeth's share of the stator steel mass
(equal loss density), k_fe_rotor by default 0 (the thesis puts the heat in the stator).
Shaft, end shields, end-winding air and radiation are not modelled (thesis: all heat
leaves through the coolant). The network is linear and time-invariant: Nu and h_cool do
not follow the speed.

Ports

| name | dir | width | unit | depends on | meaning                                          |
|------|-----|-------|------|------------|--------------------------------------------------|
| P_cu | in  | 1     | W    | —          | copper loss (thermal.copper_loss)                |
| P_fe | in  | 1     | W    | —          | iron loss (thermal.iron_loss)                    |
| T_cool | in | 1    | degC | —          | coolant temperature (only ``coolant_input``)     |
| T    | out | 7 / 6 | degC | state      | free-node temperatures, order as above           |
| T_w  | out | 1     | degC | state      | winding temperature (feeds thermal.copper_loss)  |

States: the free-node temperatures (see :mod:`~blocksim.blocks.thermal.lptn`), initially
``T0`` or the coolant temperature. Exact ZOH with ``Ts``, continuous otherwise.
Parameters may come from a parameter file (``data``, e.g. pmsm_thermal_ref.yaml); values
given in the block override the file's.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import model_validator

from blocksim import BlockParams, Param, Port, register
from blocksim.blocks.thermal.lptn import Network, NetworkBlock, build_network
from blocksim.yamlio import safe_load


def fill_from_file(cls: type[BlockParams], values: Any, key: str = "data") -> Any:
    """Before-validator helper: fields absent from ``values`` are taken from the
    ``parameters:`` of the YAML file named by ``values[key]`` (unknown names ignored)."""
    if not isinstance(values, dict) or values.get(key) is None:
        return values
    path = Path(values[key])
    if not path.is_file():
        raise ValueError(f"{key}: parameter file {path} does not exist")
    raw = safe_load(path.read_text()) or {}
    params = raw.get("parameters", raw)
    if not isinstance(params, dict):
        raise ValueError(f"{key}: {path} has no 'parameters:' mapping")
    out = dict(values)
    for name in cls.model_fields:
        if name not in out and name in params:
            v = params[name]
            if isinstance(v, str):
                raise ValueError(f"{key}: {path}: parameter {name} = {v!r} is text; the "
                                 "thermal blocks read numbers only from this file")
            out[name] = v
    return out


def _pos(desc: str, unit: str, **kw: Any) -> Any:
    return Param(unit=unit, description=desc, gt=0, **kw)


class PMSMThermalParams(BlockParams):
    """Geometry (Table 2.4), materials (Table 2.5) and the documented assumptions."""

    data: Path | None = Param(None, description="parameter file supplying unset fields")
    # --- Table 2.4 -------------------------------------------------------------------
    g_ag: float = _pos("air-gap length δ", "m")
    l_stk: float = _pos("stack length l", "m")
    D_so: float = _pos("stator outer diameter", "m")
    D_si: float = _pos("stator inner diameter", "m")
    D_ro: float = _pos("rotor outer diameter", "m")
    D_ri: float = _pos("rotor inner diameter", "m")
    h_slot: float = _pos("radial slot depth h_s (Table 2.4 'width of slot')", "m")
    b_slot: float = _pos("tangential slot width b_s (Table 2.4 'slot thickness')", "m")
    w_pm: float = _pos("magnet width", "m")
    t_pm: float = _pos("magnet thickness (radial)", "m")
    # --- Table 2.5 (SI units) ----------------------------------------------------------
    lambda_cu: float = _pos("copper conductivity", "W/(m*K)")
    rho_cu: float = _pos("copper density", "kg/m^3")
    cp_cu: float = _pos("copper specific heat", "J/(kg*K)")
    lambda_fe: float = _pos("electrical steel conductivity", "W/(m*K)")
    rho_fe: float = _pos("steel density", "kg/m^3")
    cp_fe: float = _pos("steel specific heat", "J/(kg*K)")
    lambda_ins: float = _pos("insulator conductivity", "W/(m*K)")
    rho_ins: float = _pos("insulator density", "kg/m^3")
    cp_ins: float = _pos("insulator specific heat", "J/(kg*K)")
    lambda_pm: float = _pos("magnet conductivity", "W/(m*K)")
    rho_pm: float = _pos("magnet density", "kg/m^3")
    cp_pm: float = _pos("magnet specific heat", "J/(kg*K)")
    lambda_air: float = _pos("air conductivity (40 degC)", "W/(m*K)")
    rho_air: float = _pos("air density", "kg/m^3")
    cp_air: float = _pos("air specific heat", "J/(kg*K)")
    # --- assumptions where the thesis is silent ----------------------------------------
    Q_s: int = _pos("number of stator slots", "1")
    n_pm: int = _pos("number of magnets", "1")
    d_pm: float = Param(unit="m", description="steel between magnets and rotor surface", ge=0)
    n_layers: int = _pos("hairpin layers per slot (thesis: four)", "1")
    k_fill: float = Param(unit="1", description="copper share of the slot area", gt=0, lt=1)
    t_liner: float = _pos("slot liner thickness", "m")
    t_enamel: float = Param(unit="m", description="enamel thickness per conductor side", ge=0)
    l_ew: float = Param(unit="m", description="end-winding conductor length per end", ge=0)
    t_frame: float = _pos("frame (housing) wall thickness", "m")
    g_contact: float = Param(unit="m", description="equivalent air gap of the yoke–frame "
                             "interface", ge=0)
    h_cool: float = _pos("frame–coolant heat-transfer coefficient", "W/(m^2*K)")
    Nu_ag: float = _pos("air-gap Nusselt number (hydraulic diameter 2δ)", "1")
    k_fe_tooth: float | None = Param(None, unit="1", description="share of the stator iron "
                                     "loss in the teeth (none: by steel mass)", ge=0, le=1)
    k_fe_rotor: float = Param(0.0, unit="1", description="share of P_fe in the rotor core",
                              ge=0, le=1)
    winding_node: bool = Param(True, description="separate winding node (false: conductors "
                               "lumped into the stator-tooth node, thesis' seven nodes)")
    T_coolant: float = Param(unit="degC", description="coolant temperature (thesis: 65)")
    coolant_input: bool = Param(False, description="take the coolant temperature from input "
                                "port T_cool (T_coolant then sets only the initial state)")
    # --- simulation ------------------------------------------------------------------
    Ts: float | None = Param(None, unit="s", description="exact-ZOH sample period (none: "
                             "continuous)", gt=0)
    T0: float | list[float] | None = Param(None, unit="degC", description="initial node "
                                           "temperatures (none: coolant temperature)")

    @model_validator(mode="before")
    @classmethod
    def _from_file(cls, values: Any) -> Any:
        return fill_from_file(cls, values)

    @model_validator(mode="after")
    def _geometry(self) -> Any:
        pmsm_geometry(self)
        return self


def pmsm_geometry(p: PMSMThermalParams) -> dict[str, float]:
    """Derived radii, areas and volumes [m, m², m³]; raises ValueError if inconsistent."""
    r_ri, r_ro, r_si, r_so = p.D_ri / 2, p.D_ro / 2, p.D_si / 2, p.D_so / 2
    if not r_ri < r_ro < r_si < r_so:
        raise ValueError(f"diameters must satisfy D_ri < D_ro < D_si < D_so, got {p.D_ri}, "
                         f"{p.D_ro}, {p.D_si}, {p.D_so} m")
    if abs((r_si - r_ro) - p.g_ag) > 1e-6:
        raise ValueError(f"air gap g_ag = {p.g_ag} m but (D_si − D_ro)/2 = {r_si - r_ro:.6g} m; "
                         "make them agree")
    r_sb = r_si + p.h_slot
    if r_sb >= r_so:
        raise ValueError(f"slots (h_slot = {p.h_slot} m) reach the stator outer radius: no yoke")
    b_t = 2 * math.pi * (r_si + p.h_slot / 2) / p.Q_s - p.b_slot
    if b_t <= 0:
        raise ValueError(f"{p.Q_s} slots of width {p.b_slot} m leave no tooth at mid-slot "
                         f"(tooth width {b_t:.3g} m): fewer slots or narrower slots")
    r_pmi = r_ro - p.d_pm - p.t_pm
    r_rcm = (r_ri + r_pmi) / 2
    if r_pmi <= r_ri:
        raise ValueError("magnets (t_pm + d_pm) reach the rotor bore")
    if p.n_pm * p.w_pm >= 2 * math.pi * r_pmi:
        raise ValueError(f"{p.n_pm} magnets of width {p.w_pm} m do not fit round the rotor at "
                         f"radius {r_pmi:.4g} m")
    if 2 * p.t_liner >= p.b_slot:
        raise ValueError(f"slot liner {p.t_liner} m on both sides fills the slot width")
    l = p.l_stk
    A_slot = p.h_slot * p.b_slot
    V_pm = p.n_pm * p.w_pm * p.t_pm * l
    r_fo = r_so + p.t_frame
    return {
        "r_ri": r_ri, "r_ro": r_ro, "r_si": r_si, "r_so": r_so, "r_sb": r_sb,
        "r_pmi": r_pmi, "r_rcm": r_rcm, "r_sym": (r_sb + r_so) / 2, "r_fo": r_fo,
        "r_frm": r_so + p.t_frame / 2, "r_ag": (r_ro + r_si) / 2, "b_t": b_t,
        "A_slot": A_slot, "A_pm": p.n_pm * p.w_pm * l, "A_teeth": p.Q_s * b_t * l,
        "A_ag": 2 * math.pi * (r_ro + r_si) / 2 * l,
        "V_pm": V_pm,
        "V_rotor": math.pi * (r_ro**2 - r_ri**2) * l - V_pm,
        "V_air": math.pi * (r_si**2 - r_ro**2) * l,
        "V_teeth": math.pi * (r_sb**2 - r_si**2) * l - p.Q_s * A_slot * l,
        "V_yoke": math.pi * (r_so**2 - r_sb**2) * l,
        "V_frame": math.pi * (r_fo**2 - r_so**2) * l,
        "V_cu": p.k_fill * A_slot * p.Q_s * (l + 2 * p.l_ew),
        "V_ins": (1 - p.k_fill) * A_slot * p.Q_s * l,
    }


def _radial(r_i: float, r_o: float, l: float, lam: float) -> float:
    """Eq 2.24: ln(r_o/r_i)/(2π·l·λ)."""
    return math.log(r_o / r_i) / (2 * math.pi * l * lam)


def _slab(L: float, s: float, lam: float) -> float:
    """Eq 2.25: L/(s·λ)."""
    return L / (s * lam)


def pmsm_rc(p: PMSMThermalParams) -> tuple[dict[str, float], dict[tuple[str, str], float]]:
    """Capacitances [J/K] of the free nodes and resistances [K/W] of the edges."""
    g = pmsm_geometry(p)
    l = p.l_stk
    fe, pm = p.lambda_fe, p.lambda_pm
    h_ag = p.Nu_ag * p.lambda_air / (2 * p.g_ag)
    R_gap = 1.0 / (g["A_ag"] * h_ag)  # eq 2.27 with λ read as h
    R_pm_half = _slab(p.t_pm / 2, g["A_pm"], pm)
    R_tooth_half = _slab(p.h_slot / 2, g["A_teeth"], fe)
    C = {
        "rotor_core": p.rho_fe * p.cp_fe * g["V_rotor"],
        "magnet": p.rho_pm * p.cp_pm * g["V_pm"],
        "air_gap": p.rho_air * p.cp_air * g["V_air"],
        "stator_tooth": p.rho_fe * p.cp_fe * g["V_teeth"],
        "winding": p.rho_cu * p.cp_cu * g["V_cu"] + p.rho_ins * p.cp_ins * g["V_ins"],
        "stator_yoke": p.rho_fe * p.cp_fe * g["V_yoke"],
        "stator_frame": p.rho_fe * p.cp_fe * g["V_frame"],
    }
    R = {
        ("rotor_core", "magnet"): _radial(g["r_rcm"], g["r_pmi"], l, fe) + R_pm_half,
        ("magnet", "air_gap"): R_pm_half + _radial(g["r_ro"] - p.d_pm, g["r_ro"], l, fe)
        + R_gap / 2,
        ("air_gap", "stator_tooth"): R_gap / 2 + R_tooth_half,
        ("stator_tooth", "stator_yoke"): R_tooth_half + _radial(g["r_sb"], g["r_sym"], l, fe),
        ("winding", "stator_tooth"): (
            (p.b_slot / 2) / p.lambda_cu + (p.t_enamel + p.t_liner) / p.lambda_ins
        ) / (2 * p.Q_s * p.h_slot * l),
        ("winding", "stator_yoke"): (
            (p.h_slot / 2) / p.lambda_cu + (p.n_layers * p.t_enamel + p.t_liner) / p.lambda_ins
        ) / (p.Q_s * p.b_slot * l),
        ("stator_yoke", "stator_frame"): _radial(g["r_sym"], g["r_so"], l, fe)
        + p.g_contact / (p.lambda_air * 2 * math.pi * g["r_so"] * l)
        + _radial(g["r_so"], g["r_frm"], l, fe),
        ("stator_frame", "coolant"): _radial(g["r_frm"], g["r_fo"], l, fe)
        + 1.0 / (p.h_cool * 2 * math.pi * g["r_fo"] * l),
    }
    if not p.winding_node:
        C["stator_tooth"] += C.pop("winding")
        R = {k: v for k, v in R.items() if "winding" not in k}
    return C, R


def pmsm_network(p: PMSMThermalParams) -> Network:
    """The PMSM LPTN as a :class:`Network` with inputs [P_cu, P_fe]."""
    C, R = pmsm_rc(p)
    g = pmsm_geometry(p)
    order = ["rotor_core", "magnet", "air_gap", "stator_tooth", "winding", "stator_yoke",
             "stator_frame"]
    free = [name for name in order if name in C]
    nodes = [{"name": name, "C": C[name]} for name in free] + [
        {"name": "coolant", "T": p.T_coolant}]
    edges = [{"a": a, "b": b, "R": r} for (a, b), r in R.items()]
    k_t = (g["V_teeth"] / (g["V_teeth"] + g["V_yoke"]) if p.k_fe_tooth is None
           else p.k_fe_tooth)
    E = np.zeros((len(free), 2))
    E[free.index("winding" if p.winding_node else "stator_tooth"), 0] = 1.0
    E[free.index("rotor_core"), 1] = p.k_fe_rotor
    E[free.index("stator_tooth"), 1] = (1 - p.k_fe_rotor) * k_t
    E[free.index("stator_yoke"), 1] = (1 - p.k_fe_rotor) * (1 - k_t)
    return build_network(nodes, edges, E=E, inputs=["P_cu", "P_fe"])


@register("thermal.pmsm_lptn")
class PMSMLPTN(NetworkBlock):
    """PMSM thermal network (thesis Fig 2.9/2.11, eqs 2.24–2.27, Tables 2.4–2.5).

    Inputs P_cu, P_fe [W]; outputs the node temperatures T and the winding temperature
    T_w [degC]; coolant fixed at T_coolant. R and C from geometry and materials as in the
    module docstring; every assumption beyond the thesis is a parameter.
    """

    Params = PMSMThermalParams

    inputs = (
        Port("P_cu", 1, "W", "copper loss, into the winding node"),
        Port("P_fe", 1, "W", "iron loss, split over tooth / yoke (/ rotor)"),
    )

    def build(self) -> Network:
        return pmsm_network(self.params)

    def fixed_from_input(self) -> bool:
        return bool(self.params.coolant_input)

    def input_ports(self) -> tuple[Port, ...]:
        if self.params.coolant_input:
            return (*self.inputs, Port("T_cool", 1, "degC", "coolant temperature"))
        return self.inputs

    def selected_outputs(self) -> tuple[tuple[Port, str], ...]:
        node = "winding" if self.params.winding_node else "stator_tooth"
        return ((Port("T_w", 1, "degC", "winding temperature"), node),)
