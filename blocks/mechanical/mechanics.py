"""Rotor mechanics: one rigid inertia with viscous damping (thesis eq 2.11).

| port    | dir | width | unit  | depends on (same instant) | meaning                          |
|---------|-----|-------|-------|---------------------------|----------------------------------|
| T_e     | in  | 1     | N*m   |                           | electromagnetic (driving) torque |
| T_L     | in  | 1     | N*m   |                           | load torque on the shaft         |
| w_M     | out | 1     | rad/s | — (state)                 | mechanical speed ω_M             |
| theta_M | out | 1     | rad   | — (state)                 | mechanical angle θ_M (unwrapped) |

``mechanical.rotor``::

    J·dω_M/dt + B·ω_M = T_e − T_L          (eq 2.11)
    dθ_M/dt = ω_M

Sign convention: ω_M, θ_M and T_e positive in the same direction; T_L is the torque the
load takes from the shaft (positive T_L brakes positive rotation). J is the combined
inertia seen by the motor shaft, J = J_m + J'_g + J'_w (eq 2.12; build it with
:func:`blocksim.blocks.mechanical.gearbox.total_inertia`). The thesis sets B = 0.

States: x = [ω_M (rad/s), θ_M (rad)], initial values ``w0``, ``theta0``. No direct
feedthrough (both outputs are states), so the rotor breaks algebraic loops through the
machine and the gearbox.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from blocksim import Block, BlockParams, Param, Port, SampleTime, register


class RotorRecord(NamedTuple):
    J: float  # kg*m^2
    B: float  # N*m*s/rad


def rotor_output(t, x, z, u, p, y):
    y[0] = x[0]
    y[1] = x[1]


def rotor_derivative(t, x, z, u, p, dx):
    dx[0] = (u[0] - u[1] - p.B * x[0]) / p.J
    dx[1] = x[0]


@register("mechanical.rotor")
class Rotor(Block):
    """Rigid rotor: J·dω_M/dt + B·ω_M = T_e − T_L, dθ_M/dt = ω_M (eq 2.11)
    [N·m, kg·m², rad/s, rad]."""

    class Params(BlockParams):
        J: float = Param(unit="kg*m^2", description="total inertia on the motor shaft (2.12)",
                         gt=0)
        B: float = Param(unit="N*m*s/rad", description="viscous damping (thesis: 0)", ge=0)
        w0: float = Param(0.0, unit="rad/s", description="initial speed")
        theta0: float = Param(0.0, unit="rad", description="initial angle")

    inputs = (
        Port("T_e", 1, "N*m", "driving (electromagnetic) torque"),
        Port("T_L", 1, "N*m", "load torque (brakes positive rotation when positive)"),
    )
    outputs = (
        Port("w_M", 1, "rad/s", "mechanical speed"),
        Port("theta_M", 1, "rad", "mechanical angle (unwrapped)"),
    )
    feedthrough = {"w_M": (), "theta_M": ()}

    output = staticmethod(rotor_output)
    derivative = staticmethod(rotor_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return 2

    def initial_cstates(self) -> np.ndarray:
        return np.array([self.params.w0, self.params.theta0], dtype=float)

    def record(self) -> RotorRecord:
        return RotorRecord(J=self.params.J, B=self.params.B)
