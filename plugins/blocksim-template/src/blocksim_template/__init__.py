"""blocksim-template: an example plugin distribution with one block.

``template.aero_drag``: aerodynamic drag force on a vehicle,

    F = ½·ρ·C_d·A·v·|v|        [N; ρ in kg/m³, A in m², v in m/s]

which opposes the motion in both directions of travel.
"""

from __future__ import annotations

from typing import NamedTuple

from pydantic import PositiveFloat

from blocksim import Block, BlockParams, Param, Port, register


class AeroDragRecord(NamedTuple):
    k: float  # ½·ρ·C_d·A  [kg/m]


def aero_drag_output(t, x, z, u, p, y):
    y[0] = p.k * u[0] * abs(u[0])


@register("template.aero_drag")
class AeroDrag(Block):
    """Aerodynamic drag: F = ½·ρ·C_d·A·v·|v|  [N], opposing the velocity v [m/s]."""

    class Params(BlockParams):
        rho: PositiveFloat = Param(1.2, unit="kg/m^3", description="air density")
        C_d: PositiveFloat = Param(unit="1", description="drag coefficient")
        A: PositiveFloat = Param(unit="m^2", description="frontal area")

    inputs = (Port("v", 1, "m/s", "vehicle speed"),)
    outputs = (Port("F", 1, "N", "drag force (positive when v > 0)"),)
    output = staticmethod(aero_drag_output)

    def record(self) -> AeroDragRecord:
        p = self.params
        return AeroDragRecord(0.5 * p.rho * p.C_d * p.A)
