"""Math blocks: element-wise algebra on signals (no state, direct feedthrough).

| block        | equation                 |
|--------------|--------------------------|
| math.gain    | y = k·u                  |
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from blocksim import Block, BlockParams, Param, Port, as_array, register


class GainRecord(NamedTuple):
    k: np.ndarray  # gain, one value or one per element


def gain_output(t, x, z, u, p, y):
    k = p.k
    if k.shape[0] == 1:
        for i in range(y.shape[0]):
            y[i] = k[0] * u[i]
    else:
        for i in range(y.shape[0]):
            y[i] = k[i] * u[i]


@register("math.gain")
class Gain(Block):
    """Gain: y = k·u  [y in u's unit times k's unit].

    ``k`` is a scalar or one value per element of ``u`` (element-wise gain).
    """

    class Params(BlockParams):
        k: float | list[float] = Param(description="gain (scalar or one per element)")

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, description="k·u"),)

    output = staticmethod(gain_output)

    def check_widths(self, widths: dict[str, int]) -> str | None:
        n = len(as_array(self.params.k))
        if n not in (1, widths["u"]):
            return f"k has {n} elements but input u has width {widths['u']}"
        return super().check_widths(widths)

    def record(self) -> GainRecord:
        return GainRecord(k=as_array(self.params.k))
