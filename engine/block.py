"""The block contract: metadata a checker can read, and pure numeric kernels.

A block class declares
- ``Params``: a pydantic model of its parameters (validated once, at build time);
- ``inputs`` / ``outputs``: ports with a width (``None`` = inherited) and a unit;
- ``feedthrough``: for each output, the inputs it depends on at the same instant
  (``None`` = every output depends on every input);
- its sample time, state sizes and initial states (methods, so they may depend on
  parameters and on the port widths resolved by the engine);
- ``record()``: the numeric parameter record the kernels receive (a ``NamedTuple`` of
  floats, ints and float64 arrays, defined at module level so numba can cache it);
- three kernels, plain functions without ``self`` (static methods), numba-compatible,
  that never allocate and never keep state:

  ``output(t, x, z, u, p, y)``      writes the block's outputs ``y``
  ``derivative(t, x, z, u, p, dx)``  writes ``dx/dt`` of the continuous state ``x``
  ``update(t, x, z, u, p)``          advances the discrete state ``z`` in place

``u`` is the concatenation of the block's input ports (in declared order), ``y`` the
concatenation of its outputs, ``x``/``z`` its slices of the engine-owned state vectors.
The engine owns every state vector; a block is stateless between calls. ``u`` may be a
view of the engine's signal vector: kernels read it and never write into it. A kernel
that allocates does not compile on the numba backend (``--backend auto`` then falls back
to the python backend and names the block).

Semantics of a discrete block (period T, offset o): at each hit t = o + n*T the engine
first computes every block's outputs (``output`` sees the current ``z``), then calls
``update`` of every block that has a hit, in execution order. Between hits its outputs
are held (zero-order hold). A continuous or inherited-continuous block may also have a
discrete state (a relay's on/off, a rate limiter's last output): its ``update`` runs at
every major step (every base-step tick), after all outputs of that tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

Kernel = Any  # a plain function; numba-compatible


class BlockParams(BaseModel):
    """Base of every block's ``Params``: unknown keys and non-finite floats are errors."""

    # defer_build: a block type's validator is built when first used, not at import
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True,
                              defer_build=True)


@dataclass(frozen=True)
class Port:
    """A typed port: float64 vector of ``width`` elements (``None`` = inherited).

    ``unit`` is a pint unit string (``"N*m"``, ``"rad/s"``, ``"1"`` for dimensionless);
    ``None`` means the port takes any unit (generic blocks; an output's unit then follows
    from its inputs, see :meth:`Block.output_units`). ``degC`` is an absolute temperature,
    ``delta_degC`` (or ``K``) a temperature difference. ``elements`` names the elements of
    a vector port (``("i_d", "i_q")``); without it names ending in ``_dq``, ``_ab`` or
    ``_abc`` are split by :func:`element_names`.
    """

    name: str
    width: int | None = 1
    unit: str | None = None
    description: str = ""
    elements: tuple[str, ...] = ()


#: frame suffixes of vector port names and the names of their components
FRAME_COMPONENTS = {"dq": ("d", "q"), "ab": ("alpha", "beta"), "abc": ("a", "b", "c")}


def element_names(port: Port, width: int) -> list[str]:
    """Names of the ``width`` elements of ``port``: its ``elements``, else split from a frame
    suffix (``i_dq`` → ``i_d, i_q``; ``v_ab_ref`` → ``v_alpha_ref, v_beta_ref``), else
    ``port[k]``."""
    if len(port.elements) == width:
        return list(port.elements)
    parts = port.name.split("_")
    for k, part in enumerate(parts):
        comps = FRAME_COMPONENTS.get(part)
        if k > 0 and comps is not None and len(comps) == width:
            return ["_".join([*parts[:k], c, *parts[k + 1:]]) for c in comps]
    return [port.name] if width == 1 else [f"{port.name}[{k}]" for k in range(width)]


@dataclass(frozen=True)
class SampleTime:
    """When a block runs. ``kind``: continuous, discrete, inherited or constant."""

    kind: str
    period: float = 0.0
    offset: float = 0.0

    @staticmethod
    def continuous() -> SampleTime:
        return SampleTime("continuous")

    @staticmethod
    def discrete(period: float, offset: float = 0.0) -> SampleTime:
        if not (period > 0 and math.isfinite(period)):
            raise ValueError(f"a discrete period must be positive and finite, got {period}")
        if not (0 <= offset < period):
            raise ValueError(f"a discrete offset must be in [0, period), got {offset}")
        return SampleTime("discrete", float(period), float(offset))

    @staticmethod
    def inherited() -> SampleTime:
        return SampleTime("inherited")

    @staticmethod
    def constant() -> SampleTime:
        return SampleTime("constant")

    def __str__(self) -> str:
        if self.kind == "discrete":
            off = f", offset {self.offset:g} s" if self.offset else ""
            return f"discrete {self.period:g} s{off}"
        return self.kind


class EmptyRecord(NamedTuple):
    """Record of a block whose kernels need no parameters."""

    unused: float = 0.0


@dataclass
class Block:
    """Base class of every block. Subclasses set the class attributes and kernels."""

    name: str
    params: BlockParams
    widths: dict[str, int] = field(default_factory=dict)

    type_name: ClassVar[str] = ""
    Params: ClassVar[type[BlockParams]] = BlockParams
    inputs: ClassVar[tuple[Port, ...]] = ()
    outputs: ClassVar[tuple[Port, ...]] = ()
    feedthrough: ClassVar[dict[str, tuple[str, ...]] | None] = None

    #: inputs whose common unit the outputs declared without a unit take ("*": every
    #: input); the checker requires their known units to agree. None: no such rule.
    unit_from: ClassVar[str | tuple[str, ...] | None] = None

    output: ClassVar[Kernel | None] = None
    derivative: ClassVar[Kernel | None] = None
    update: ClassVar[Kernel | None] = None

    def __post_init__(self) -> None:
        """Hook after construction: a block may pick its kernels from its parameters here.

        Assign ``self.output``/``derivative``/``update`` (e.g. a limit-free integrator
        when no limit is set). Which kernel runs is structure (the numba backend compiles
        once per choice); the values in :meth:`record` stay data.
        """

    # --- metadata that may depend on parameters (override when it does) -------------
    def input_ports(self) -> tuple[Port, ...]:
        return self.inputs

    def output_ports(self) -> tuple[Port, ...]:
        return self.outputs

    def direct_feedthrough(self) -> dict[str, tuple[str, ...]]:
        """Output port name → input port names it reads at the same instant."""
        if self.feedthrough is None:
            names = tuple(p.name for p in self.input_ports())
            return {p.name: names for p in self.output_ports()}
        return dict(self.feedthrough)

    def sample_time(self) -> SampleTime:
        return SampleTime.inherited()

    def reduced(self, constant: dict[str, np.ndarray]) -> tuple[tuple[str, ...], Kernel] | None:
        """The block with some inputs' values known: ``constant`` maps each input fed by a
        constant block to its value. Return (the inputs its outputs still depend on, an
        output kernel that computes the same outputs from those inputs alone, their
        values concatenated in that order), or None (no simpler form). A switch with a
        constant control passes one data input: ``(("u1",), copy)``. The engine then
        computes neither the other inputs nor what feeds only them
        (:mod:`blocksim.reduction`). Asked of blocks without states only (a derivative
        or update kernel reads every input). Default: None."""
        return None

    def infer_output_widths(self, input_widths: dict[str, int]) -> dict[str, int]:
        """Widths of the outputs, given the input widths known so far.

        Outputs declared ``None`` take the width of the inherited-width inputs as soon as
        one of them is known (``check_widths`` then checks they agree). Blocks whose output
        width comes from a parameter override this. The engine calls it until every width
        is known; return only what is known.
        """
        inherited = [p.name for p in self.input_ports() if p.width is None]
        known = [input_widths[n] for n in inherited if n in input_widths]
        common = max(known) if known else None
        out: dict[str, int] = {}
        for port in self.output_ports():
            if port.width is not None:
                out[port.name] = port.width
            elif common is not None:
                out[port.name] = common
        return out

    def unit_inputs(self) -> tuple[str, ...]:
        """The inputs named by ``unit_from``."""
        if self.unit_from == "*":
            return tuple(p.name for p in self.input_ports())
        return tuple(self.unit_from or ())

    def output_units(self, inputs: dict[str, str]) -> dict[str, str]:
        """Units of the outputs declared without one, from the input units known so far
        (``inputs``: port → unit). Default: the unit of the first known ``unit_from``
        input (a unit-preserving block), else nothing (the unit is not known)."""
        known = [inputs[n] for n in self.unit_inputs() if n in inputs]
        if not known:
            return {}
        return {p.name: known[0] for p in self.output_ports() if p.unit is None}

    def check_widths(self, widths: dict[str, int]) -> str | None:
        """Return a message if the resolved port widths are not acceptable."""
        inherited = [p.name for p in self.input_ports() if p.width is None]
        values = {widths[n] for n in inherited}
        outs = {widths[p.name] for p in self.output_ports() if p.width is None}
        if len(values | outs) > 1:
            listed = ", ".join(f"{n}={widths[n]}" for n in inherited)
            return f"inputs of inherited width must share one width ({listed})"
        return None

    # --- sizes and initial values (called after widths are resolved) -------------------
    def width(self, port: str) -> int:
        return self.widths[port]

    def n_cstates(self) -> int:
        return 0

    def n_dstates(self) -> int:
        return 0

    def initial_cstates(self) -> np.ndarray:
        return np.zeros(self.n_cstates())

    def initial_dstates(self) -> np.ndarray:
        return np.zeros(self.n_dstates())

    def record(self) -> NamedTuple:
        return EmptyRecord()

    # --- conveniences -------------------------------------------------------------------
    @classmethod
    def summary(cls) -> str:
        doc = (cls.__doc__ or "").strip()
        return doc.splitlines()[0] if doc else ""

    def __str__(self) -> str:
        return f"{self.name} ({self.type_name})"


def as_array(values: Any) -> np.ndarray:
    """Parameter value (scalar or sequence) → 1-D float64 array."""
    return np.atleast_1d(np.asarray(values, dtype=np.float64)).ravel().copy()


def Param(default: Any = ..., *, unit: str | None = None, description: str = "", **kw: Any) -> Any:
    """A block parameter: pydantic ``Field`` carrying its unit in the metadata.

    ``unit`` is a pint unit string shown by ``blocksim blocks`` and in the docs.
    Physical values get no default (pass none); switches and options may.
    """
    extra: dict[str, Any] | None = {"unit": unit} if unit else None
    return Field(default, description=description, json_schema_extra=extra, **kw)


def param_unit(params_cls: type[BlockParams], name: str) -> str | None:
    extra = params_cls.model_fields[name].json_schema_extra
    return extra.get("unit") if isinstance(extra, dict) else None  # type: ignore[return-value]
