"""Machine loss blocks: copper loss with temperature feedback, iron loss from a map.

``thermal.copper_loss`` (thesis eq 2.22 with a temperature-dependent resistance):

    R_s(T_w) = R_s20·(1 + α_Cu·(T_w − 20 °C)),   R_s20 = R_s / (1 + α_Cu·(T_ref − 20 °C))
    P_cu     = 3/2·(i_d² + i_q²)·R_s(T_w)                                      [W]

``thermal.iron_loss`` (thesis eq 2.23): electrical frequency f = p·|w_M|/(2π) and

    P_fe(i_d, i_q, f) = f·(k_h + f·k_c) / (f_base·(k_h + f_base·k_c)) · P_fe,base(i_d, i_q)

with P_fe,base a base-speed map (bilinear interpolation, clamped at the grid edges). The
shipped map ``diagrams/params/iron_loss_map_ref.csv`` is an assumption (see
docs/thermal.md): P_fe,base = P_fe0·|ψ_s|²/ψ_f² from the linear flux model of Table 2.1;
a user's FEM map replaces it through ``map`` (CSV, NPZ or YAML; shape-checked).

Ports

| block               | name   | dir | width | unit  | depends on      | meaning                 |
|---------------------|--------|-----|-------|-------|-----------------|-------------------------|
| thermal.copper_loss | i_dq   | in  | 2     | A     |                 | [i_d, i_q] amplitude-inv.|
|                     | T_wind | in  | 1     | degC  |                 | winding temperature     |
|                     | P_cu   | out | 1     | W     | i_dq, T_wind    | copper loss             |
| thermal.iron_loss   | i_dq   | in  | 2     | A     |                 | [i_d, i_q]              |
|                     | w_M    | in  | 1     | rad/s |                 | mechanical rotor speed  |
|                     | P_fe   | out | 1     | W     | i_dq, w_M       | iron loss               |

Stateless, direct feedthrough, inherited sample time. The loss kernels are the shared
functions of :mod:`blocksim.blocks.thermal.losses`, which the machine models call too.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, BlockParams, Param, Port, register
from blocksim.blocks.thermal.losses import (
    ALPHA_CU,
    check_iron_loss_map,
    copper_loss,
    iron_loss_scale,
    load_iron_loss_map,
    resistance_at,
)
from blocksim.kernels import interp2

# --- copper loss ----------------------------------------------------------------------


class CopperLossRecord(NamedTuple):
    R_s20: float  # ohm, resistance at 20 degC
    alpha_Cu: float  # 1/K


def copper_loss_output(t, x, z, u, p, y):
    r = resistance_at(p.R_s20, p.alpha_Cu, u[2])
    y[0] = copper_loss(u[0], u[1], r)


@register("thermal.copper_loss")
class CopperLoss(Block):
    """Copper loss P_cu = 3/2·(i_d² + i_q²)·R_s(T_w), R_s(T) = R_s20·(1 + α_Cu·(T − 20 °C)).

    Thesis eq 2.22 with the winding temperature as an input so a thermal network can feed
    it back. ``R_s`` is the phase resistance at ``T_ref`` [degC]. Currents amplitude-
    invariant dq [A], temperature [degC], loss [W].
    """

    class Params(BlockParams):
        R_s: float = Param(unit="ohm", description="stator phase resistance at T_ref", gt=0)
        T_ref: float = Param(20.0, unit="degC", description="temperature at which R_s is given")
        alpha_Cu: float = Param(ALPHA_CU, unit="1/K", description="temperature coefficient "
                                "of the resistance at 20 degC (annealed copper, IEC 60028)", ge=0)

        @model_validator(mode="after")
        def _positive_r20(self) -> Any:
            if 1.0 + self.alpha_Cu * (self.T_ref - 20.0) <= 0:
                raise ValueError(f"T_ref = {self.T_ref} degC with alpha_Cu = {self.alpha_Cu} "
                                 "gives a non-positive resistance at 20 degC; check both")
            return self

    inputs = (
        Port("i_dq", 2, "A", "dq stator currents [i_d, i_q] (amplitude-invariant)"),
        Port("T_wind", 1, "degC", "winding temperature"),
    )
    outputs = (Port("P_cu", 1, "W", "copper loss of the three phases"),)
    feedthrough = {"P_cu": ("i_dq", "T_wind")}

    output = staticmethod(copper_loss_output)

    def record(self) -> CopperLossRecord:
        p = self.params
        return CopperLossRecord(p.R_s / (1.0 + p.alpha_Cu * (p.T_ref - 20.0)), p.alpha_Cu)


# --- iron loss ------------------------------------------------------------------------


class IronLossRecord(NamedTuple):
    p: float  # pole pairs
    k_h: float
    k_c: float
    f_base: float  # Hz
    i_d: np.ndarray  # (nd,) A
    i_q: np.ndarray  # (nq,) A
    P_base: np.ndarray  # (nd, nq) W


def iron_loss_output(t, x, z, u, p, y):
    f = p.p * u[2] / (2.0 * math.pi)
    base = interp2(p.i_d, p.i_q, p.P_base, u[0], u[1])
    y[0] = iron_loss_scale(f, p.k_h, p.k_c, p.f_base) * base


@register("thermal.iron_loss")
class IronLoss(Block):
    """Iron loss by eq 2.23: P_fe = f·(k_h + f·k_c)/(f_base·(k_h + f_base·k_c))·P_fe,base(i_d, i_q).

    f = p·|w_M|/(2π) [Hz]; P_fe,base [W] is bilinearly interpolated (clamped) in a base-
    speed map read from ``map`` or given inline (``i_d``, ``i_q``, ``P_fe``; rows = i_d).
    Only the ratio k_c/k_h matters; give them per kg and T² or in any common scale.
    """

    class Params(BlockParams):
        p: int = Param(unit="1", description="pole pairs", gt=0)
        k_h: float = Param(unit="W/Hz", description="hysteresis loss coefficient", ge=0)
        k_c: float = Param(unit="W/Hz^2", description="classical eddy-current coefficient", ge=0)
        f_base: float = Param(unit="Hz", description="electrical frequency of the map", gt=0)
        map: Path | None = Param(None, description="base-speed map file (.csv, .npz, .yaml)")
        i_d: list[float] | None = Param(None, unit="A", description="inline map: i_d axis")
        i_q: list[float] | None = Param(None, unit="A", description="inline map: i_q axis")
        P_fe: list[list[float]] | None = Param(None, unit="W", description="inline map: "
                                               "losses, rows = i_d, columns = i_q")

        @model_validator(mode="after")
        def _map(self) -> Any:
            if self.k_h == 0 and self.k_c == 0:
                raise ValueError("k_h and k_c are both 0: at least one loss coefficient must be "
                                 "positive")
            inline = [v is not None for v in (self.i_d, self.i_q, self.P_fe)]
            if self.map is not None and any(inline):
                raise ValueError("give the base-speed map either as a file (map) or inline "
                                 "(i_d, i_q, P_fe), not both")
            if self.map is None:
                if not all(inline):
                    raise ValueError("no base-speed iron-loss map: set map to a file (e.g. "
                                     "iron_loss_map_ref.csv) or give i_d, i_q and P_fe")
                check_iron_loss_map(self.i_d, self.i_q, self.P_fe, "inline iron-loss map")
            else:
                load_iron_loss_map(self.map)
            return self

    inputs = (
        Port("i_dq", 2, "A", "dq stator currents [i_d, i_q]"),
        Port("w_M", 1, "rad/s", "mechanical rotor speed"),
    )
    outputs = (Port("P_fe", 1, "W", "iron loss"),)
    feedthrough = {"P_fe": ("i_dq", "w_M")}

    output = staticmethod(iron_loss_output)

    def base_map(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = self.params
        if p.map is not None:
            return load_iron_loss_map(p.map)
        return check_iron_loss_map(p.i_d, p.i_q, p.P_fe, "inline iron-loss map")

    def record(self) -> IronLossRecord:
        p = self.params
        i_d, i_q, table = self.base_map()
        return IronLossRecord(float(p.p), p.k_h, p.k_c, p.f_base, i_d, i_q, table)
