"""Math blocks: element-wise algebra on signals.

All blocks here are stateless with direct feedthrough and take the sample time of their
inputs, except ``math.rate_limiter`` (discrete, period ``Ts``, one held state per element).
Ports take any unit (``None``); the unit of ``y`` follows from the equation.

| block              | inputs       | output | equation                                          |
|--------------------|--------------|--------|---------------------------------------------------|
| math.gain          | u            | y      | y = k·u                                           |
| math.sum           | u1..un       | y      | y = Σ s_k·u_k  (s_k = ±1 from ``signs``)          |
| math.product       | u1..un       | y      | y = Π u_k^(±1) (``*`` multiplies, ``/`` divides)  |
| math.abs           | u            | y      | y = abs(u)                                        |
| math.minmax        | u1..un       | y      | y = min or max over inputs (or elements of u1)    |
| math.saturation    | u            | y      | y = min(max(u, lower), upper)                     |
| math.dead_zone     | u            | y      | y = u − clamp(u, start, end)  (0 in the zone)    |
| math.rate_limiter  | u            | y      | y_n = y_{n−1} + clamp(u_n − y_{n−1}, F·Ts, R·Ts)  |
| math.sign          | u            | y      | y = sign(u) ∈ {−1, 0, 1}                          |
| math.function      | u            | y      | y = f(u), f one of :data:`FUNCTIONS`              |
| math.atan2         | u1, u2       | y      | y = atan2(u1, u2) [rad]                           |

Blocks with several inputs (sum, product, minmax) expect inputs of one common width and
work element by element; with a single input they reduce over its elements instead
(output width 1), as a sum of the elements, their product, their minimum or maximum.

Kernels never raise: a division by zero, ``log`` of a negative number or an overflowing
``exp`` give ±inf or nan as IEEE arithmetic would, and the engine's non-finite check then
reports the block, output and time.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from pydantic import field_validator, model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, as_array, register
from blocksim.units import OFFSET_TEMPERATURES


def numbered_ports(prefix: str, n: int, description: str = "") -> tuple[Port, ...]:
    """``n`` ports of inherited width named ``<prefix>1`` .. ``<prefix>n``."""
    return tuple(Port(f"{prefix}{k + 1}", None, description=description) for k in range(n))


def safe_div(a: float, b: float) -> float:
    """a / b with IEEE results for b = 0 (±inf, or nan for 0/0) instead of an exception."""
    if b != 0.0:
        return a / b
    if a == 0.0 or a != a:
        return math.nan
    s = math.copysign(1.0, a) * math.copysign(1.0, b)
    return s * math.inf


def _check_elementwise(name: str, values: np.ndarray, width: int) -> str | None:
    if values.shape[0] not in (1, width):
        return f"{name} has {values.shape[0]} elements but input u has width {width}: give one "
    return None


# --- gain ------------------------------------------------------------------------------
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
    """Gain: y = k·u  [y in u's unit, or in ``unit`` when given].

    ``k`` is a scalar or one value per element of ``u`` (element-wise gain). Without
    ``unit`` k is a pure number and y keeps u's unit; a gain that changes the quantity
    (a radius turning N into N·m, 60/2π turning rad/s into rpm) declares the unit of y,
    so that the unit check knows it (and the results carry it).
    """

    class Params(BlockParams):
        k: float | list[float] = Param(description="gain (scalar or one per element)")
        unit: str | None = Param(None, description="unit of y (default: u's unit, k a "
                                 "pure number)")

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, description="k·u"),)
    unit_from = ("u",)

    def output_units(self, inputs: dict[str, str]) -> dict[str, str]:
        if self.params.unit is not None:
            return {"y": self.params.unit}
        return super().output_units(inputs)

    output = staticmethod(gain_output)

    def check_widths(self, widths: dict[str, int]) -> str | None:
        n = len(as_array(self.params.k))
        if n not in (1, widths["u"]):
            return (
                f"k has {n} elements but input u has width {widths['u']}: give a scalar k "
                f"or {widths['u']} values"
            )
        return super().check_widths(widths)

    def record(self) -> GainRecord:
        return GainRecord(k=as_array(self.params.k))


# --- sum, product: one input per character of an op string ----------------------------
def _check_op_string(field: str, v: str, ops: str, example: str) -> str:
    """``v`` checked to be a non-empty string of the two characters of ``ops``."""
    bad = sorted(set(v) - set(ops))
    if not v or bad:
        raise ValueError(
            f"{field} must be a non-empty string of '{ops[0]}' and '{ops[1]}' (one per input, "
            f"e.g. '{example}'), got {v!r}" + (f" with {bad}" if bad else "")
        )
    return v


class _OpPerInput(Block):
    """Inputs u1..un, one per character of the string parameter named ``op_field``; with a
    single character the one input is reduced over its elements (``y`` of width 1)."""

    op_field = ""  # name of the op-string parameter
    plus = ""  # its character recorded as +1.0 (the other one as -1.0)
    input_description = ""
    output_description = ""

    def _ops(self) -> str:
        return getattr(self.params, self.op_field)

    def input_ports(self) -> tuple[Port, ...]:
        return numbered_ports("u", len(self._ops()), self.input_description)

    def output_ports(self) -> tuple[Port, ...]:
        w = 1 if len(self._ops()) == 1 else None
        return (Port("y", w, description=self.output_description),)

    def _op_signs(self) -> np.ndarray:
        """+1.0 per ``plus`` character, -1.0 per other character."""
        return np.array([1.0 if c == self.plus else -1.0 for c in self._ops()])


# --- sum -------------------------------------------------------------------------------
class SumRecord(NamedTuple):
    signs: np.ndarray  # +1.0 / -1.0 per input


def sum_output(t, x, z, u, p, y):
    n = p.signs.shape[0]
    if n == 1:
        acc = 0.0
        for i in range(u.shape[0]):
            acc += u[i]
        y[0] = p.signs[0] * acc
        return
    w = y.shape[0]
    for i in range(w):
        acc = 0.0
        for k in range(n):
            s = p.signs[k]  # ±1: add or subtract (same value as s·u, shorter dependency)
            if s == 1.0:
                acc += u[k * w + i]
            elif s == -1.0:
                acc -= u[k * w + i]
            else:
                acc += s * u[k * w + i]
        y[i] = acc


def sum_plus_output(t, x, z, u, p, y):
    """:func:`sum_output` of two or more inputs whose signs are all '+': the same
    additions in the same order, without reading the signs (the same bits)."""
    n = p.signs.shape[0]
    w = y.shape[0]
    for i in range(w):
        acc = 0.0
        for k in range(n):
            acc += u[k * w + i]
        y[i] = acc


@register("math.sum")
class Sum(_OpPerInput):
    """Sum: y = Σ_k s_k·u_k with s_k = +1 for '+' and −1 for '-' in ``signs``.

    One input port per sign, named u1..un, all of one (inherited) width; ``y`` has that
    width and the unit of the inputs. With a single sign the block sums the elements of
    its one input: y = s_1·Σ_i u1[i] (width 1).
    """

    class Params(BlockParams):
        signs: str = Param("++", description="one '+' or '-' per input, e.g. '+-+'")

        @field_validator("signs")
        @classmethod
        def _signs(cls, v: str) -> str:
            return _check_op_string("signs", v, "+-", "+-")

    inputs = numbered_ports("u", 2, "summand")
    outputs = (Port("y", None, description="signed sum"),)
    unit_from = "*"

    output = staticmethod(sum_output)

    def __post_init__(self) -> None:
        if len(self.params.signs) > 1 and set(self.params.signs) == {"+"}:
            self.output = sum_plus_output

    def output_units(self, inputs: dict[str, str]) -> dict[str, str]:
        """The inputs' unit; for absolute temperatures (degC) the sign count decides:
        T₁ − T₂ is a difference (delta_degC), T + ΔT an absolute temperature."""
        known = {n: u for n, u in inputs.items() if n in self.unit_inputs()}
        absolute = {n: u for n, u in known.items() if u in OFFSET_TEMPERATURES}
        if not absolute:
            return super().output_units(inputs)
        if len(known) < len(self.unit_inputs()):
            return {}  # the sign count needs every input's kind
        ops = self._ops()
        net = sum(1 if ops[int(n[1:]) - 1] == "+" else -1 for n in absolute)
        unit = next(iter(absolute.values()))
        if net == 0:
            return {"y": OFFSET_TEMPERATURES[unit]}
        return {"y": unit} if net == 1 else {}

    op_field, plus = "signs", "+"
    input_description, output_description = "summand", "signed sum"

    def record(self) -> SumRecord:
        return SumRecord(signs=self._op_signs())


# --- product ---------------------------------------------------------------------------
class ProductRecord(NamedTuple):
    ops: np.ndarray  # +1.0 multiply, -1.0 divide, per input


def product_output(t, x, z, u, p, y):
    n = p.ops.shape[0]
    if n == 1:
        acc = 1.0
        for i in range(u.shape[0]):
            acc *= u[i]
        y[0] = acc if p.ops[0] > 0.0 else safe_div(1.0, acc)
        return
    w = y.shape[0]
    for i in range(w):
        num = 1.0
        den = 1.0
        for k in range(n):
            if p.ops[k] > 0.0:
                num *= u[k * w + i]
            else:
                den *= u[k * w + i]
        y[i] = num if den == 1.0 else safe_div(num, den)  # num/1 is num: no division


def product_times_output(t, x, z, u, p, y):
    """:func:`product_output` of two or more inputs that are all multiplied: the same
    products in the same order, without reading the ops (the same bits)."""
    n = p.ops.shape[0]
    w = y.shape[0]
    for i in range(w):
        num = 1.0
        for k in range(n):
            num *= u[k * w + i]
        y[i] = num


@register("math.product")
class Product(_OpPerInput):
    """Product: y = Π_k u_k^(e_k), e_k = +1 for '*' and −1 for '/' in ``ops``.

    Element-wise over inputs u1..un of one (inherited) width; the unit of ``y`` is the
    product of the input units. With a single op the block multiplies the elements of
    its one input (y = Π_i u1[i], or its reciprocal for '/'; width 1). The products of
    numerators and of denominators are formed first, then divided once; a zero
    denominator gives ±inf (nan for 0/0).
    """

    class Params(BlockParams):
        ops: str = Param("**", description="one '*' or '/' per input, e.g. '**/'")

        @field_validator("ops")
        @classmethod
        def _ops(cls, v: str) -> str:
            return _check_op_string("ops", v, "*/", "**/")

    inputs = numbered_ports("u", 2, "factor")
    outputs = (Port("y", None, description="product"),)

    output = staticmethod(product_output)

    def __post_init__(self) -> None:
        if len(self.params.ops) > 1 and set(self.params.ops) == {"*"}:
            self.output = product_times_output

    op_field, plus = "ops", "*"
    input_description, output_description = "factor (or divisor for '/')", "product"

    def record(self) -> ProductRecord:
        return ProductRecord(ops=self._op_signs())


# --- abs, sign -------------------------------------------------------------------------
def abs_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        y[i] = abs(u[i])


@register("math.abs")
class Abs(Block):
    """Absolute value: y = abs(u), element-wise  [y in u's unit]."""

    class Params(BlockParams):
        pass

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, description="abs(u)"),)
    unit_from = ("u",)

    output = staticmethod(abs_output)


def sign_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        v = u[i]
        if v > 0.0:
            y[i] = 1.0
        elif v < 0.0:
            y[i] = -1.0
        else:
            y[i] = 0.0 * v  # 0 for 0, nan for nan


@register("math.sign")
class Sign(Block):
    """Sign: y = 1 for u > 0, −1 for u < 0, 0 for u = 0 (element-wise)  [y in 1]."""

    class Params(BlockParams):
        pass

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, unit="1", description="sign(u)"),)

    output = staticmethod(sign_output)


# --- minmax ----------------------------------------------------------------------------
class MinMaxRecord(NamedTuple):
    is_max: int  # 1 for max, 0 for min
    n: int  # number of inputs


def minmax_output(t, x, z, u, p, y):
    if p.n == 1:
        acc = u[0]
        for i in range(1, u.shape[0]):
            v = u[i]
            if (p.is_max == 1 and v > acc) or (p.is_max == 0 and v < acc):
                acc = v
        y[0] = acc
        return
    w = y.shape[0]
    for i in range(w):
        acc = u[i]
        for k in range(1, p.n):
            v = u[k * w + i]
            if (p.is_max == 1 and v > acc) or (p.is_max == 0 and v < acc):
                acc = v
        y[i] = acc


@register("math.minmax")
class MinMax(Block):
    """Minimum or maximum: y[i] = op_k u_k[i] over inputs u1..un (element-wise).

    With ``n = 1`` the block reduces over the elements of its one input ``u1``:
    y = op_i u1[i] (width 1). ``op`` is ``min`` or ``max``; y has the inputs' unit.
    A nan input is skipped unless it is the first candidate.
    """

    class Params(BlockParams):
        op: Literal["min", "max"] = Param("max", description="'min' or 'max'")
        n: int = Param(2, ge=1, description="number of inputs (1: over the elements of u1)")

    inputs = numbered_ports("u", 2, "candidate")
    outputs = (Port("y", None, description="minimum or maximum"),)
    unit_from = "*"

    output = staticmethod(minmax_output)

    def input_ports(self) -> tuple[Port, ...]:
        return numbered_ports("u", self.params.n, "candidate")

    def output_ports(self) -> tuple[Port, ...]:
        w = 1 if self.params.n == 1 else None
        return (Port("y", w, description=f"{self.params.op} of the inputs"),)

    def record(self) -> MinMaxRecord:
        return MinMaxRecord(is_max=int(self.params.op == "max"), n=int(self.params.n))


# --- saturation, dead zone -------------------------------------------------------------
class LimitsRecord(NamedTuple):
    lower: np.ndarray  # one value or one per element
    upper: np.ndarray


def saturation_output(t, x, z, u, p, y):
    nl = p.lower.shape[0]
    nu = p.upper.shape[0]
    for i in range(y.shape[0]):
        lo = p.lower[0] if nl == 1 else p.lower[i]
        hi = p.upper[0] if nu == 1 else p.upper[i]
        v = u[i]
        if v > hi:
            v = hi
        elif v < lo:
            v = lo
        y[i] = v


def dead_zone_output(t, x, z, u, p, y):
    nl = p.lower.shape[0]
    nu = p.upper.shape[0]
    for i in range(y.shape[0]):
        lo = p.lower[0] if nl == 1 else p.lower[i]
        hi = p.upper[0] if nu == 1 else p.upper[i]
        v = u[i]
        if v > hi:
            y[i] = v - hi
        elif v < lo:
            y[i] = v - lo
        else:
            y[i] = 0.0 * v


def _limit_array(value: float | list[float] | None, fill: float) -> np.ndarray:
    return np.array([fill]) if value is None else as_array(value)


def _ordered(lo_name: str, lo, hi_name: str, hi) -> None:
    a, b = _limit_array(lo, -np.inf), _limit_array(hi, np.inf)
    if a.shape[0] != b.shape[0] and 1 not in (a.shape[0], b.shape[0]):
        raise ValueError(
            f"{lo_name} has {a.shape[0]} elements and {hi_name} has {b.shape[0]}: give "
            "scalars or the same number of elements"
        )
    a, b = np.broadcast_arrays(a, b)
    bad = np.nonzero(a > b)[0]
    if bad.size:
        k = int(bad[0])
        at = f" (element {k})" if a.shape[0] > 1 else ""
        raise ValueError(
            f"{lo_name} must be <= {hi_name}, but {lo_name} = {a[k]:g} > {hi_name} = "
            f"{b[k]:g}{at}: swap them or correct one"
        )


class _Limits(Block):
    lo_name = "lower"
    hi_name = "upper"

    def _limits(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        lo, hi = getattr(p, self.lo_name), getattr(p, self.hi_name)
        return _limit_array(lo, -np.inf), _limit_array(hi, np.inf)

    def check_widths(self, widths: dict[str, int]) -> str | None:
        for name, arr in zip((self.lo_name, self.hi_name), self._limits(), strict=True):
            if arr.shape[0] not in (1, widths["u"]):
                return (
                    f"{name} has {arr.shape[0]} elements but input u has width "
                    f"{widths['u']}: give a scalar or {widths['u']} values"
                )
        return super().check_widths(widths)

    def record(self) -> LimitsRecord:
        lo, hi = self._limits()
        return LimitsRecord(lower=lo, upper=hi)


@register("math.saturation")
class Saturation(_Limits):
    """Saturation: y = min(max(u, lower), upper), element-wise  [y in u's unit].

    ``lower`` and ``upper`` are scalars or one value per element, with lower <= upper;
    both must be given, null for no limit on that side (a one-sided limit).
    """

    class Params(BlockParams):
        lower: float | list[float] | None = Param(description="lower limit (null: none)")
        upper: float | list[float] | None = Param(description="upper limit (null: none)")

        @model_validator(mode="after")
        def _order(self):
            _ordered("lower", self.lower, "upper", self.upper)
            return self

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, description="u limited to [lower, upper]"),)
    unit_from = ("u",)

    output = staticmethod(saturation_output)


@register("math.dead_zone")
class DeadZone(_Limits):
    """Dead zone: y = 0 for start <= u <= end, y = u − end above, y = u − start below.

    Element-wise; ``start`` <= ``end``, scalars or one value per element  [y in u's unit].
    The output is continuous in u (it is u minus its saturation to [start, end]).
    """

    lo_name = "start"
    hi_name = "end"

    class Params(BlockParams):
        start: float | list[float] = Param(description="lower edge of the dead zone")
        end: float | list[float] = Param(description="upper edge of the dead zone")

        @model_validator(mode="after")
        def _order(self):
            _ordered("start", self.start, "end", self.end)
            return self

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, description="u outside the dead zone, shifted to 0"),)
    unit_from = ("u",)

    output = staticmethod(dead_zone_output)


# --- rate limiter ----------------------------------------------------------------------
class RateLimiterRecord(NamedTuple):
    rise: float  # largest increase per sample: R·Ts
    fall: float  # largest decrease per sample: F·Ts (negative)


def _rate_limited(z, u, p, i, n):
    v = u[i]
    if z[n] == 0.0:  # no previous output yet: pass the first sample through
        return v
    prev = z[i]
    d = v - prev
    if d > p.rise:
        d = p.rise
    elif d < p.fall:
        d = p.fall
    return prev + d


def rate_limiter_output(t, x, z, u, p, y):
    n = y.shape[0]
    for i in range(n):
        y[i] = _rate_limited(z, u, p, i, n)


def rate_limiter_update(t, x, z, u, p):
    n = z.shape[0] - 1
    for i in range(n):
        z[i] = _rate_limited(z, u, p, i, n)
    z[n] = 1.0


@register("math.rate_limiter")
class RateLimiter(Block):
    """Rate limiter: y_n = y_{n−1} + clamp(u_n − y_{n−1}, falling·Ts, rising·Ts).

    Discrete block with period ``Ts`` (make it the base step of a fixed-step run to limit
    a continuous signal at every major step). ``rising`` (> 0) and ``falling`` (< 0) are
    slew rates in u's unit per second, as in Simulink. Discrete state: the last output of
    each element plus a flag; at the first sample (or from ``y0`` if given) there is no
    previous output and ``y`` = ``u``. Direct feedthrough: y reads u at the same hit.
    ``update`` stores the output computed at the hit, so the held y equals z between hits.
    """

    class Params(BlockParams):
        rising: float = Param(unit=None, gt=0, description="largest rate of rise [u/s], > 0")
        falling: float = Param(unit=None, lt=0, description="largest rate of fall [u/s], < 0")
        Ts: float = Param(unit="s", gt=0, description="sample period (the base step)")
        y0: float | list[float] | None = Param(
            None, description="output before the first sample (none: y = u at the first one)"
        )

        @field_validator("falling", mode="before")
        @classmethod
        def _falling(cls, v):
            if isinstance(v, int | float) and v >= 0:
                raise ValueError(
                    f"falling is the (negative) limit of the rate of fall, got {v}: write "
                    f"it with a minus sign, e.g. falling: {-abs(v) if v else -1.0}"
                )
            return v

    inputs = (Port("u", None, description="input"),)
    outputs = (Port("y", None, description="rate-limited u"),)
    unit_from = ("u",)

    output = staticmethod(rate_limiter_output)
    update = staticmethod(rate_limiter_update)

    def sample_time(self) -> SampleTime:
        return SampleTime.discrete(self.params.Ts)

    def check_widths(self, widths: dict[str, int]) -> str | None:
        if self.params.y0 is not None:
            n = len(as_array(self.params.y0))
            if n not in (1, widths["u"]):
                return f"y0 has {n} elements but u has width {widths['u']}: give 1 or {widths['u']}"
        return super().check_widths(widths)

    def n_dstates(self) -> int:
        return self.width("y") + 1

    def initial_dstates(self) -> np.ndarray:
        n = self.width("y")
        z = np.zeros(n + 1)
        if self.params.y0 is not None:
            z[:n] = np.broadcast_to(as_array(self.params.y0), (n,))
            z[n] = 1.0
        return z

    def record(self) -> RateLimiterRecord:
        p = self.params
        return RateLimiterRecord(rise=float(p.rising * p.Ts), fall=float(p.falling * p.Ts))


# --- function --------------------------------------------------------------------------
FUNCTIONS: tuple[str, ...] = (
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh", "exp", "log", "log10", "log2", "sqrt", "cbrt", "square", "cube", "reciprocal",
    "floor", "ceil", "round",
)  # fmt: skip
"""Names accepted by ``math.function``; the record carries the index into this tuple."""

_EXP_MAX = 709.782712893384  # log(largest float64)
_COSH_MAX = 710.4758600739439  # acosh(largest float64)


def apply_function(code: int, v: float) -> float:
    """FUNCTIONS[code](v) with IEEE results (nan, ±inf) where ``math`` would raise."""
    if v != v:
        return v
    if code == 0:
        return math.sin(v)
    if code == 1:
        return math.cos(v)
    if code == 2:
        return math.tan(v)
    if code == 3:
        return math.asin(v) if -1.0 <= v <= 1.0 else math.nan
    if code == 4:
        return math.acos(v) if -1.0 <= v <= 1.0 else math.nan
    if code == 5:
        return math.atan(v)
    if code == 6:
        return math.sinh(v) if abs(v) < _COSH_MAX else math.copysign(math.inf, v)
    if code == 7:
        return math.cosh(v) if abs(v) < _COSH_MAX else math.inf
    if code == 8:
        return math.tanh(v)
    if code == 9:
        return math.asinh(v)
    if code == 10:
        return math.acosh(v) if v >= 1.0 else math.nan
    if code == 11:
        if -1.0 < v < 1.0:
            return math.atanh(v)
        if v == 1.0 or v == -1.0:
            return math.copysign(math.inf, v)
        return math.nan
    if code == 12:
        return math.exp(v) if v < _EXP_MAX else math.inf
    if code == 13:
        return math.log(v) if v > 0.0 else (-math.inf if v == 0.0 else math.nan)
    if code == 14:
        return math.log10(v) if v > 0.0 else (-math.inf if v == 0.0 else math.nan)
    if code == 15:
        return math.log2(v) if v > 0.0 else (-math.inf if v == 0.0 else math.nan)
    if code == 16:
        return math.sqrt(v) if v >= 0.0 else math.nan
    if code == 17:
        r = abs(v) ** (1.0 / 3.0)
        if r > 0.0 and not math.isinf(r):  # one Newton step: exact cubes come out exact
            r = r - (r * r * r - abs(v)) / (3.0 * r * r)
        return math.copysign(r, v)
    if code == 18:
        return v * v
    if code == 19:
        return v * v * v
    if code == 20:
        return safe_div(1.0, v)
    if code == 21:
        return np.floor(v)
    if code == 22:
        return np.ceil(v)
    if code == 23:  # half away from zero
        return math.copysign(np.floor(abs(v) + 0.5), v)
    return math.nan


class FunctionRecord(NamedTuple):
    code: int  # index into FUNCTIONS


def function_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        y[i] = apply_function(p.code, u[i])


@register("math.function")
class Function(Block):
    """Function of one input, element-wise: y = f(u).

    ``function`` is one of: sin, cos, tan (u in rad), asin, acos, atan (y in rad), sinh,
    cosh, tanh, asinh, acosh, atanh, exp, log (natural), log10, log2, sqrt, cbrt (real
    cube root), square (u²), cube (u³), reciprocal (1/u), floor, ceil, round (half away
    from zero). Outside a function's domain y is nan (log(0) = −inf, 1/0 = ±inf); an
    overflowing exp, sinh or cosh gives inf. Trigonometric functions expect u in rad and
    inverse ones return rad; the others need a dimensionless u (unit "1").
    """

    class Params(BlockParams):
        function: Literal[FUNCTIONS] = Param(description="name of the function")  # type: ignore[valid-type]

    inputs = (Port("u", None, description="argument"),)
    outputs = (Port("y", None, description="f(u)"),)

    output = staticmethod(function_output)

    def record(self) -> FunctionRecord:
        return FunctionRecord(code=FUNCTIONS.index(self.params.function))


# --- atan2 -----------------------------------------------------------------------------
def atan2_output(t, x, z, u, p, y):
    w = y.shape[0]
    for i in range(w):
        y[i] = math.atan2(u[i], u[w + i])


@register("math.atan2")
class Atan2(Block):
    """Four-quadrant arctangent: y = atan2(u1, u2) ∈ (−π, π]  [rad].

    ``u1`` is the ordinate (e.g. the q or β component), ``u2`` the abscissa (d or α),
    both in one unit and of one width (element-wise). atan2(0, 0) = 0.
    """

    class Params(BlockParams):
        pass

    inputs = (
        Port("u1", None, description="ordinate (sine-like component)"),
        Port("u2", None, description="abscissa (cosine-like component)"),
    )
    outputs = (Port("y", None, unit="rad", description="angle of (u2, u1)"),)

    output = staticmethod(atan2_output)
