"""Speed control: discrete PI with active damping and a torque limit.

| port  | dir | width | unit  | depends on (same instant) | meaning                   |
|-------|-----|-------|-------|---------------------------|---------------------------|
| w_ref | in  | 1     | rad/s |                           | speed reference           |
| w_M   | in  | 1     | rad/s |                           | measured mechanical speed |
| T_ref | out | 1     | N*m   | w_ref, w_M                | torque reference          |

``control.speed_pi`` — discrete with period ``Ts``; at each hit t_k::

    e     = ω_ref − ω_M
    T'    = k_p·e + I − R_a·ω_M                  (PI with active damping, eq 2.15)
    T_ref = min(max(T', −T_max), T_max)           (torque limit)
    I    ← I + T_s·k_i·(e + (T_ref − T')/k_p)     (back-calculation anti-windup)

Gains (eqs 2.16-2.18 with L → J, R → B): k_p = α_s·J, R_a = α_s·J − B,
k_i = α_s·(B + R_a) = α_s²·J, so that with a mechanical plant J·dω/dt + B·ω = T (eq 2.11)
and an ideal torque loop the speed follows ω_ref with the first-order response
1/(1 + s/α_s) and a load-torque step decays at the rate α_s. Each gain can be set
explicitly (kp, Ra, ki) instead — the thesis' Table 2.3 speed gains (k_p = 1.316,
R_a = 0.175, k_i = 197.43) do not follow from J = 0.018 kg·m² and B = 0 (see
docs/reference_machine.md), so they are not the default. The output is sampled at the
hit and held until the next (no computational delay: at 150 rad/s a delay of one current
period is negligible). Discrete state: the integrator I [N·m].

Source: thesis §2.3, Fig 2.7, eqs 2.15-2.18, Table 2.3.
"""

from __future__ import annotations

from typing import NamedTuple

from blocksim import Block, BlockParams, Param, Port, SampleTime, register

from .current_control import active_damping_gains


class SpeedPIRecord(NamedTuple):
    Ts: float  # s
    kp: float  # N*m*s/rad
    Ra: float  # N*m*s/rad
    ki: float  # N*m/rad
    T_max: float  # N*m


def speed_law(z, u, p):
    """(T_ref, next integrator) at a hit."""
    e = u[0] - u[1]
    T = p.kp * e + z[0] - p.Ra * u[1]
    T_s = min(max(T, -p.T_max), p.T_max)
    return T_s, z[0] + p.Ts * p.ki * (e + (T_s - T) / p.kp)


def speed_pi_output(t, x, z, u, p, y):
    T_s, _ = speed_law(z, u, p)
    y[0] = T_s


def speed_pi_update(t, x, z, u, p):
    _, I = speed_law(z, u, p)
    z[0] = I


@register("control.speed_pi")
class SpeedPI(Block):
    """Speed PI with active damping: T_ref = sat(k_p·e + I − R_a·ω_M, ±T_max)
    [N·m; rad/s], k_p = α_s·J, R_a = α_s·J − B, k_i = α_s·(B + R_a) (eqs 2.15-2.18),
    back-calculation anti-windup; discrete with period Ts. See the module docstring.
    """

    class Params(BlockParams):
        Ts: float = Param(unit="s", description="sample period", gt=0)
        J: float = Param(unit="kg*m^2", description="inertia the gains are tuned for", gt=0)
        B: float = Param(unit="N*m*s/rad", description="viscous damping the gains are tuned "
                         "for (thesis: 0)", ge=0)
        alpha_s: float = Param(unit="rad/s", description="speed-loop bandwidth", gt=0)
        T_max: float = Param(unit="N*m", description="torque limit (magnitude)", gt=0)
        kp: float | None = Param(None, unit="N*m*s/rad", description="override k_p", gt=0)
        Ra: float | None = Param(None, unit="N*m*s/rad", description="override R_a")
        ki: float | None = Param(None, unit="N*m/rad", description="override k_i", ge=0)

    inputs = (
        Port("w_ref", 1, "rad/s", "speed reference"),
        Port("w_M", 1, "rad/s", "measured mechanical speed"),
    )
    outputs = (Port("T_ref", 1, "N*m", "torque reference"),)
    feedthrough = {"T_ref": ("w_ref", "w_M")}

    output = staticmethod(speed_pi_output)
    update = staticmethod(speed_pi_update)

    def sample_time(self) -> SampleTime:
        return SampleTime.discrete(self.params.Ts)

    def n_dstates(self) -> int:
        return 1

    def record(self) -> SpeedPIRecord:
        q = self.params
        g = active_damping_gains(q.alpha_s, q.J, q.B)
        return SpeedPIRecord(
            Ts=q.Ts, kp=g.kp if q.kp is None else q.kp, Ra=g.Ra if q.Ra is None else q.Ra,
            ki=g.ki if q.ki is None else q.ki, T_max=q.T_max)
