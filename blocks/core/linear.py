"""Linear continuous blocks.

| block              | equation                                  | state |
|--------------------|-------------------------------------------|-------|
| linear.integrator  | dx/dt = u, y = x (clamped to [lower, upper]) | x    |
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from blocksim import Block, BlockParams, Param, Port, SampleTime, as_array, register


class IntegratorRecord(NamedTuple):
    lower: float
    upper: float


def integrator_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        y[i] = min(max(x[i], p.lower), p.upper)


def integrator_derivative(t, x, z, u, p, dx):
    for i in range(dx.shape[0]):
        v = u[i]
        if (x[i] >= p.upper and v > 0.0) or (x[i] <= p.lower and v < 0.0):
            v = 0.0
        dx[i] = v


@register("linear.integrator")
class Integrator(Block):
    """Integrator: dx/dt = u, y = x, x(0) = x0  [y in u's unit · s].

    With limits, integration stops while the state sits on a limit and ``u`` pushes
    outward (anti-windup), and ``y`` is clamped to [lower, upper].
    """

    class Params(BlockParams):
        x0: float | list[float] = Param(0.0, description="initial value (scalar or per element)")
        lower: float | None = Param(None, description="lower limit of y (none: unlimited)")
        upper: float | None = Param(None, description="upper limit of y (none: unlimited)")

    inputs = (Port("u", None, description="rate of change"),)
    outputs = (Port("y", None, description="integral of u"),)
    feedthrough = {"y": ()}

    output = staticmethod(integrator_output)
    derivative = staticmethod(integrator_derivative)

    def sample_time(self) -> SampleTime:
        return SampleTime.continuous()

    def n_cstates(self) -> int:
        return self.width("y")

    def initial_cstates(self) -> np.ndarray:
        x0 = as_array(self.params.x0)
        return np.broadcast_to(x0, (self.n_cstates(),)).copy()

    def record(self) -> IntegratorRecord:
        lo, hi = self.params.lower, self.params.upper
        return IntegratorRecord(-np.inf if lo is None else lo, np.inf if hi is None else hi)
