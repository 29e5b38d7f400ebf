"""Logic blocks: comparisons, Boolean operators and blocks with a memory.

Boolean signals are float64: an input is *true* when it is not zero (nan counts as
true), and outputs are 1.0 (true) or 0.0 (false), of unit "1".

| block            | inputs | output | operation                                              |
|------------------|--------|--------|--------------------------------------------------------|
| logic.compare    | u      | y      | y = (u op constant)                                    |
| logic.relational | u1, u2 | y      | y = (u1 op u2)                                         |
| logic.logical    | u1..un | y      | y = and/or/xor/not/nand/nor of the inputs              |
| logic.relay      | u      | y      | on at u >= on_point, off at u <= off_point (hysteresis) |
| logic.latch      | S, R   | Q      | set/reset latch, reset dominant                        |

Comparisons with a nan operand are false, except ``!=``, which is true (IEEE).
``logic.relay`` and ``logic.latch`` keep one discrete state per element (1.0 on/set,
0.0 off/reset), updated at every major step after all outputs of the step (or at the
hits of the rate they inherit).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
from pydantic import model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register

OPS = ("==", "!=", "<", "<=", ">", ">=")
Op = Literal["==", "!=", "<", "<=", ">", ">="]
LOGICAL = ("and", "or", "xor", "not", "nand", "nor")


def compare_values(op: int, a: float, b: float) -> float:
    """1.0 if ``a OPS[op] b`` else 0.0."""
    if op == 0:
        r = a == b
    elif op == 1:
        r = a != b
    elif op == 2:
        r = a < b
    elif op == 3:
        r = a <= b
    elif op == 4:
        r = a > b
    else:
        r = a >= b
    return 1.0 if r else 0.0


# --- compare to constant ---------------------------------------------------------------
class CompareRecord(NamedTuple):
    op: int  # index into OPS
    constant: float


def compare_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        y[i] = compare_values(p.op, u[i], p.constant)


@register("logic.compare")
class Compare(Block):
    """Compare to a constant: y = 1 if (u op constant) else 0, element-wise  [y in 1].

    ``op`` is one of ==, !=, <, <=, >, >=; ``constant`` is in u's unit.
    """

    class Params(BlockParams):
        op: Op = Param(description="'==', '!=', '<', '<=', '>' or '>='")
        constant: float = Param(0.0, description="value compared with (u's unit)")

    inputs = (Port("u", None, description="signal to compare"),)
    outputs = (Port("y", None, unit="1", description="1.0 if true else 0.0"),)

    output = staticmethod(compare_output)

    def record(self) -> CompareRecord:
        return CompareRecord(OPS.index(self.params.op), float(self.params.constant))


# --- relational ------------------------------------------------------------------------
class RelationalRecord(NamedTuple):
    op: int  # index into OPS


def relational_output(t, x, z, u, p, y):
    w = y.shape[0]
    for i in range(w):
        y[i] = compare_values(p.op, u[i], u[w + i])


@register("logic.relational")
class Relational(Block):
    """Relational operator: y = 1 if (u1 op u2) else 0, element-wise  [y in 1].

    ``op`` is one of ==, !=, <, <=, >, >=; u1 and u2 share one width and one unit.
    """

    class Params(BlockParams):
        op: Op = Param(description="'==', '!=', '<', '<=', '>' or '>='")

    inputs = (Port("u1", None, description="left operand"), Port("u2", None, description="right"))
    outputs = (Port("y", None, unit="1", description="1.0 if true else 0.0"),)

    output = staticmethod(relational_output)

    def record(self) -> RelationalRecord:
        return RelationalRecord(OPS.index(self.params.op))


# --- logical ---------------------------------------------------------------------------
class LogicalRecord(NamedTuple):
    op: int  # index into LOGICAL
    n: int  # number of inputs


def _combine(op: int, n_true: int, n: int) -> float:
    if op == 0:
        r = n_true == n
    elif op == 1:
        r = n_true > 0
    elif op == 2:
        r = n_true % 2 == 1
    elif op == 3:
        r = n_true == 0
    elif op == 4:
        r = n_true != n
    else:
        r = n_true == 0
    return 1.0 if r else 0.0


def logical_output(t, x, z, u, p, y):
    if p.op == 3:  # not: element-wise on the one input
        for i in range(y.shape[0]):
            y[i] = 0.0 if u[i] != 0.0 else 1.0
        return
    if p.n == 1:  # reduce over the elements of the one input
        c = 0
        for i in range(u.shape[0]):
            if u[i] != 0.0:
                c += 1
        y[0] = _combine(p.op, c, u.shape[0])
        return
    w = y.shape[0]
    for i in range(w):
        c = 0
        for k in range(p.n):
            if u[k * w + i] != 0.0:
                c += 1
        y[i] = _combine(p.op, c, p.n)


@register("logic.logical")
class Logical(Block):
    """Logical operator over inputs u1..un, element-wise  [y in 1].

    ``op``: ``and`` (all true), ``or`` (any true), ``xor`` (an odd number true),
    ``nand`` (not all true), ``nor`` (none true), ``not`` (one input, y = 1 where u1 is 0).
    With ``n = 1`` and op other than ``not`` the block combines the elements of u1
    (width 1 output).
    """

    class Params(BlockParams):
        op: Literal["and", "or", "xor", "not", "nand", "nor"] = Param(
            description="'and', 'or', 'xor', 'not', 'nand' or 'nor'"
        )
        n: int | None = Param(None, ge=1, description="number of inputs (default 2; 'not': 1)")

        @model_validator(mode="after")
        def _n(self):
            if self.op == "not" and self.n not in (None, 1):
                raise ValueError(f"op 'not' takes one input, got n = {self.n}: remove n or set 1")
            return self

    inputs = (Port("u1", None), Port("u2", None))
    outputs = (Port("y", None, unit="1", description="1.0 if true else 0.0"),)

    output = staticmethod(logical_output)

    def _n(self) -> int:
        if self.params.n is not None:
            return self.params.n
        return 1 if self.params.op == "not" else 2

    def input_ports(self) -> tuple[Port, ...]:
        return tuple(
            Port(f"u{k + 1}", None, description="Boolean input (true if not 0)")
            for k in range(self._n())
        )

    def output_ports(self) -> tuple[Port, ...]:
        w = 1 if self._n() == 1 and self.params.op != "not" else None
        return (Port("y", w, unit="1", description="1.0 if true else 0.0"),)

    def record(self) -> LogicalRecord:
        return LogicalRecord(LOGICAL.index(self.params.op), self._n())


# --- relay -----------------------------------------------------------------------------
class RelayRecord(NamedTuple):
    on_point: float
    off_point: float
    on_value: float
    off_value: float


def relay_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        y[i] = p.on_value if z[i] != 0.0 else p.off_value


def relay_update(t, x, z, u, p):
    for i in range(z.shape[0]):
        if u[i] >= p.on_point:
            z[i] = 1.0
        elif u[i] <= p.off_point:
            z[i] = 0.0


@register("logic.relay")
class Relay(Block):
    """Relay with hysteresis: switches on when u >= on_point, off when u <= off_point.

    Between the two points it keeps its state. y = on_value while on, off_value while
    off (any unit; the points are in u's unit). Discrete state z ∈ {0, 1} per element,
    z(0) = 1 if ``initial`` is 'on' else 0, updated at every major step after all
    outputs of the step; y reads only z, so the block has no direct feedthrough (it
    breaks algebraic loops) and y follows a crossing one major step later.
    """

    class Params(BlockParams):
        on_point: float = Param(description="switch on when u >= on_point")
        off_point: float = Param(description="switch off when u <= off_point (< on_point)")
        on_value: float = Param(1.0, description="output while on")
        off_value: float = Param(0.0, description="output while off")
        initial: Literal["off", "on"] = Param("off", description="state at t = 0")

        @model_validator(mode="after")
        def _points(self):
            if not self.on_point > self.off_point:
                raise ValueError(
                    f"on_point ({self.on_point:g}) must be greater than off_point "
                    f"({self.off_point:g}): the hysteresis band is [off_point, on_point]"
                )
            return self

    inputs = (Port("u", None, description="switching signal"),)
    outputs = (Port("y", None, description="on_value or off_value"),)
    feedthrough = {"y": ()}

    output = staticmethod(relay_output)
    update = staticmethod(relay_update)

    def sample_time(self) -> SampleTime:
        return SampleTime.inherited()

    def n_dstates(self) -> int:
        return self.width("y")

    def initial_dstates(self) -> np.ndarray:
        return np.full(self.n_dstates(), 1.0 if self.params.initial == "on" else 0.0)

    def record(self) -> RelayRecord:
        p = self.params
        return RelayRecord(
            float(p.on_point), float(p.off_point), float(p.on_value), float(p.off_value)
        )


# --- latch -----------------------------------------------------------------------------
def latch_state(s: float, r: float, q: float) -> float:
    """Next state of a reset-dominant SR latch: R → 0, else S → 1, else hold q."""
    if r != 0.0:
        return 0.0
    if s != 0.0:
        return 1.0
    return q


def latch_output(t, x, z, u, p, y):
    w = y.shape[0]
    for i in range(w):
        y[i] = latch_state(u[i], u[w + i], z[i])


def latch_update(t, x, z, u, p):
    w = z.shape[0]
    for i in range(w):
        z[i] = latch_state(u[i], u[w + i], z[i])


@register("logic.latch")
class Latch(Block):
    """Set/reset latch, reset dominant: Q = 0 if R, else 1 if S, else the held state.

    S and R are Boolean (true if not 0), of one width; Q ∈ {0.0, 1.0}. The held state z
    (per element, z(0) from ``initial``) stores Q at every major step after all outputs
    of the step. Q reads S and R at the same instant (direct feedthrough), so a set
    shows at once; place a delay in a loop from Q back to S or R.
    """

    class Params(BlockParams):
        initial: Literal["reset", "set"] = Param("reset", description="state at t = 0")

    inputs = (
        Port("S", None, unit="1", description="set (true if not 0)"),
        Port("R", None, unit="1", description="reset (true if not 0), dominates S"),
    )
    outputs = (Port("Q", None, unit="1", description="latched state, 1.0 or 0.0"),)

    output = staticmethod(latch_output)
    update = staticmethod(latch_update)

    def sample_time(self) -> SampleTime:
        return SampleTime.inherited()

    def n_dstates(self) -> int:
        return self.width("Q")

    def initial_dstates(self) -> np.ndarray:
        return np.full(self.n_dstates(), 1.0 if self.params.initial == "set" else 0.0)
