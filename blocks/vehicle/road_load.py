"""Road load of a rigid car (the thesis' simplified vehicle, eqs 3.1-3.4, 3.12).

| port   | dir | unit   | depends on          | meaning                                   |
|--------|-----|--------|---------------------|-------------------------------------------|
| v      | in  | m/s    |                     | vehicle speed                             |
| rho    | in  | kg/m^3 |                     | air density                               |
| v_wind | in  | m/s    |                     | wind speed (+ = tail wind)                |
| alpha  | in  | rad    |                     | grade angle (+ uphill)                    |
| F_res  | out | N      | v, rho, v_wind, α   | F_aero + F_grade (+ resists forward motion)|
| F_aero | out | N      | v, rho, v_wind      | ½·ρ·C_d·A_f·v_a·|v_a|, v_a = v − v_wind    |
| F_grade| out | N      | alpha               | m·g·sin α                                 |
| Fz     | out | N      | alpha               | m·g·cos α, the car's whole normal load    |

``vehicle.road_load``::

    F_aero  = ½·ρ·C_d·A_f·(v − v_w)·|v − v_w|          (eq 3.2, with wind)
    F_grade = m·g·sin α                                  (eq 3.3)
    Fz      = m·g·cos α                                  (n_v·F_N, eq 3.12)

Rolling resistance (eq 3.4, C_r·Fz) is not here: it is dry friction that must hold a
car at rest, so it lives with the friction brake in :mod:`blocksim.blocks.vehicle.wheel`,
which takes Fz. In ``diagrams/subsystems/vehicle_simple.yaml`` one ``vehicle.wheel``
with the inertia of the whole rigid car (m·r² + ΣJ) stands for the car: F_res enters
it as the tyre force Fx, so J·dω/dt = ΣT_w + T_brake,roll − r·F_res and v = r·ω.
"""

from __future__ import annotations

from typing import NamedTuple

from blocksim import Block, BlockParams, Param, Port, register
from blocksim.kernels import cos0, sin0


class RoadLoadRecord(NamedTuple):
    k_aero: float  # kg/m, ½·C_d·A_f (times ρ at run time)
    mg: float  # N


def road_load_output(t, x, z, u, p, y):
    va = u[0] - u[2]
    F_aero = u[1] * p.k_aero * va * abs(va)
    F_grade = p.mg * sin0(u[3])  # (no sin/cos calls on a flat road)
    y[0] = F_aero + F_grade
    y[1] = F_aero
    y[2] = F_grade
    y[3] = p.mg * cos0(u[3])


@register("vehicle.road_load")
class RoadLoad(Block):
    """Road load of a rigid car: F_res = ½·ρ·C_d·A_f·v_a·|v_a| + m·g·sin α, Fz = m·g·cos α
    (eqs 3.1-3.3, 3.12) [N, m/s, rad]; rolling resistance is in vehicle.wheel."""

    class Params(BlockParams):
        m: float = Param(unit="kg", description="vehicle mass", gt=0)
        C_d: float = Param(unit="1", description="aerodynamic drag coefficient", ge=0, le=2)
        A_f: float = Param(unit="m^2", description="frontal area", gt=0, le=20)
        g: float = Param(9.81, unit="m/s^2", description="acceleration due to gravity", gt=0)

    inputs = (
        Port("v", 1, "m/s", "vehicle speed"),
        Port("rho", 1, "kg/m^3", "air density"),
        Port("v_wind", 1, "m/s", "wind speed (+ = tail wind)"),
        Port("alpha", 1, "rad", "grade angle (+ uphill)"),
    )
    outputs = (
        Port("F_res", 1, "N", "aerodynamic + grade force (+ resists forward motion)"),
        Port("F_aero", 1, "N", "aerodynamic drag"),
        Port("F_grade", 1, "N", "grade force"),
        Port("Fz", 1, "N", "normal load of the whole car"),
    )
    feedthrough = {"F_res": ("v", "rho", "v_wind", "alpha"), "F_aero": ("v", "rho", "v_wind"),
                   "F_grade": ("alpha",), "Fz": ("alpha",)}

    output = staticmethod(road_load_output)

    def record(self) -> RoadLoadRecord:
        q = self.params
        return RoadLoadRecord(k_aero=0.5 * q.C_d * q.A_f, mg=q.m * q.g)
