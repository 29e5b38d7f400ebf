"""Routing blocks: combine, split, pick and switch signals (stateless, direct feedthrough).

| block            | inputs          | outputs | operation                                        |
|------------------|-----------------|---------|--------------------------------------------------|
| routing.mux      | u1..un          | y       | y = [u1, u2, …, un] (concatenation)              |
| routing.demux    | u               | y1..yn  | [y1, …, yn] = u (split into consecutive parts)   |
| routing.selector | u               | y       | y[j] = u[indices[j]] (0-based)                   |
| routing.switch   | u1, control, u2 | y       | y = u1 if control meets the criterion, else u2   |

Ports take any unit; a signal keeps its unit through the block.
"""

from __future__ import annotations

from typing import Any, Literal, NamedTuple

import numpy as np
from pydantic import field_validator, model_validator

from blocksim import Block, BlockParams, Param, Port, register


def _count_or_widths(v: int | list[int | None], what: str) -> int | list[int | None]:
    if isinstance(v, int):
        if v < 1:
            raise ValueError(f"{what} must be >= 1 (a count) or a list of widths, got {v}")
        return v
    if not v:
        raise ValueError(f"{what} is an empty list: give a count or one width per port")
    bad = [w for w in v if w is not None and w < 1]
    if bad:
        raise ValueError(f"{what} has widths {bad}: every width must be >= 1 (or null: inherited)")
    return v


# --- mux -------------------------------------------------------------------------------
def copy_output(t, x, z, u, p, y):
    for i in range(y.shape[0]):
        y[i] = u[i]


@register("routing.mux")
class Mux(Block):
    """Mux: y = [u1, u2, …, un], the inputs concatenated in order.

    ``inputs`` is the number of inputs (each of inherited width) or a list of one width
    per input (null = inherited). Width of y = sum of the input widths.
    """

    class Params(BlockParams):
        inputs: int | list[int | None] = Param(
            2, description="number of inputs, or one width per input (null: inherited)"
        )

        @field_validator("inputs")
        @classmethod
        def _inputs(cls, v):
            return _count_or_widths(v, "inputs")

    inputs = (Port("u1", None), Port("u2", None))
    outputs = (Port("y", None, description="concatenated inputs"),)

    output = staticmethod(copy_output)

    def output_units(self, inputs: dict[str, str]) -> dict[str, str]:
        """The inputs' unit when every input has the same one (else y's unit is mixed)."""
        units = {inputs.get(p.name) for p in self.input_ports()}
        return {"y": units.pop()} if len(units) == 1 and None not in units else {}

    def _widths(self) -> list[int | None]:
        v = self.params.inputs
        return [None] * v if isinstance(v, int) else list(v)

    def input_ports(self) -> tuple[Port, ...]:
        return tuple(
            Port(f"u{k + 1}", w, description=f"part {k + 1} of y")
            for k, w in enumerate(self._widths())
        )

    def infer_output_widths(self, input_widths: dict[str, int]) -> dict[str, int]:
        names = [p.name for p in self.input_ports()]
        if all(n in input_widths for n in names):
            return {"y": sum(input_widths[n] for n in names)}
        return {}

    def check_widths(self, widths: dict[str, int]) -> str | None:
        total = sum(widths[p.name] for p in self.input_ports())
        if widths["y"] != total:
            return f"y has width {widths['y']} but the inputs add up to {total}"
        return None


# --- demux -----------------------------------------------------------------------------
@register("routing.demux")
class Demux(Block):
    """Demux: [y1, y2, …, yn] = u, u split into consecutive parts.

    ``outputs`` is the number of outputs (u split into n equal parts; its width must be a
    multiple of n) or a list of one width per output (their sum must equal the width
    of u; at most one may be null, taking what is left).
    """

    class Params(BlockParams):
        outputs: int | list[int | None] = Param(
            2, description="number of equal parts, or one width per output"
        )

        @field_validator("outputs")
        @classmethod
        def _outputs(cls, v):
            v = _count_or_widths(v, "outputs")
            if isinstance(v, list) and v.count(None) > 1:
                raise ValueError(
                    "outputs has more than one null width; at most one output can take "
                    "what is left of u"
                )
            return v

    inputs = (Port("u", None, description="vector to split"),)
    outputs = (Port("y1", None), Port("y2", None))
    unit_from = ("u",)

    output = staticmethod(copy_output)

    def output_ports(self) -> tuple[Port, ...]:
        v = self.params.outputs
        ws = [None] * v if isinstance(v, int) else list(v)
        return tuple(
            Port(f"y{k + 1}", w, description=f"part {k + 1} of u") for k, w in enumerate(ws)
        )

    def _split(self, n_in: int) -> list[int] | str:
        v = self.params.outputs
        if isinstance(v, int):
            if n_in % v:
                return (
                    f"input u has width {n_in}, which does not split into {v} equal parts: "
                    "give outputs as a list of widths"
                )
            return [n_in // v] * v
        fixed = sum(w for w in v if w is not None)
        if None in v:
            rest = n_in - fixed
            if rest < 1:
                return f"input u has width {n_in}, too small for the given widths {v}"
            return [rest if w is None else w for w in v]
        if fixed != n_in:
            return f"outputs widths {v} add up to {fixed} but input u has width {n_in}"
        return list(v)

    def infer_output_widths(self, input_widths: dict[str, int]) -> dict[str, int]:
        ports = self.output_ports()
        if "u" not in input_widths:
            return {p.name: p.width for p in ports if p.width is not None}
        split = self._split(input_widths["u"])
        if isinstance(split, str):  # reported by check_widths
            return {p.name: p.width for p in ports if p.width is not None}
        return {p.name: w for p, w in zip(ports, split, strict=True)}

    def check_widths(self, widths: dict[str, int]) -> str | None:
        split = self._split(widths["u"])
        if isinstance(split, str):
            return split
        got = [widths[p.name] for p in self.output_ports()]
        if got != split:
            return f"output widths {got} do not split input u of width {widths['u']}"
        return None


# --- selector --------------------------------------------------------------------------
class SelectorRecord(NamedTuple):
    indices: np.ndarray  # float64 holding 0-based integer indices


def selector_output(t, x, z, u, p, y):
    for j in range(y.shape[0]):
        y[j] = u[int(p.indices[j])]


@register("routing.selector")
class Selector(Block):
    """Selector: y[j] = u[indices[j]], 0-based; width of y = len(indices).

    Indices may repeat and come in any order (e.g. [2, 0] swaps and drops).
    """

    class Params(BlockParams):
        indices: int | list[int] = Param(description="0-based element indices of u")

        @field_validator("indices")
        @classmethod
        def _indices(cls, v):
            items = [v] if isinstance(v, int) else v
            if not items:
                raise ValueError("indices is empty: give at least one 0-based index")
            neg = [i for i in items if i < 0]
            if neg:
                raise ValueError(
                    f"indices {neg} are negative: indices count from 0 at the first element"
                )
            return v

    inputs = (Port("u", None, description="vector to pick from"),)
    outputs = (Port("y", None, description="selected elements"),)
    unit_from = ("u",)

    output = staticmethod(selector_output)

    def _indices(self) -> list[int]:
        v = self.params.indices
        return [v] if isinstance(v, int) else list(v)

    def output_ports(self) -> tuple[Port, ...]:
        return (Port("y", len(self._indices()), description="selected elements"),)

    def check_widths(self, widths: dict[str, int]) -> str | None:
        n = widths["u"]
        bad = [i for i in self._indices() if i >= n]
        if bad:
            return (
                f"indices {bad} are out of range for input u of width {n}: valid indices "
                f"are 0..{n - 1} (0-based)"
            )
        return None

    def record(self) -> SelectorRecord:
        return SelectorRecord(indices=np.array(self._indices(), dtype=np.float64))


# --- switch ----------------------------------------------------------------------------
CRITERIA = (">=", ">", "!=0")


class SwitchRecord(NamedTuple):
    criterion: int  # index into CRITERIA
    threshold: float


def switch_output(t, x, z, u, p, y):
    w = y.shape[0]
    wc = u.shape[0] - 2 * w  # width of control: 1 or w
    for i in range(w):
        c = u[w] if wc == 1 else u[w + i]
        if p.criterion == 0:
            on = c >= p.threshold
        elif p.criterion == 1:
            on = c > p.threshold
        else:
            on = c != 0.0
        y[i] = u[i] if on else u[w + wc + i]


@register("routing.switch")
class Switch(Block):
    """Switch: y = u1 if the control passes the criterion, else y = u2.

    ``criterion``: ``>=`` (control >= threshold), ``>`` (control > threshold) or ``!=0``
    (control not zero; ``threshold`` unused). ``u1`` and ``u2`` share one width (that of
    y); ``control`` has width 1 (switches every element) or the same width (element by
    element). A nan control selects u2 with ``>=`` and ``>``, u1 with ``!=0`` (nan is not
    zero). With a constant control (fed by a constant block) y is a copy of the input it
    passes, and what feeds only the other input is not computed (:meth:`reduced`).
    """

    class Params(BlockParams):
        criterion: Literal[">=", ">", "!=0"] = Param(
            ">=", description="'>=', '>' (against threshold) or '!=0'"
        )
        threshold: float = Param(0.0, description="threshold of the control (control's unit)")

        @model_validator(mode="after")
        def _threshold(self):
            if self.criterion == "!=0" and self.threshold != 0.0:
                raise ValueError(
                    "criterion '!=0' does not use threshold: remove it, or use '>=' / '>'"
                )
            return self

    inputs = (
        Port("u1", None, description="passed when the criterion holds"),
        Port("control", None, description="signal tested against the criterion"),
        Port("u2", None, description="passed otherwise"),
    )
    outputs = (Port("y", None, description="u1 or u2"),)
    unit_from = ("u1", "u2")

    output = staticmethod(switch_output)

    def infer_output_widths(self, input_widths: dict[str, int]) -> dict[str, int]:
        for n in ("u1", "u2"):
            if n in input_widths:
                return {"y": input_widths[n]}
        return {}

    def check_widths(self, widths: dict[str, int]) -> str | None:
        w1, w2, wc, wy = widths["u1"], widths["u2"], widths["control"], widths["y"]
        if w1 != w2:
            return f"u1 has width {w1} but u2 has width {w2}: both data inputs need one width"
        if wy != w1:
            return f"y has width {wy} but the data inputs have width {w1}"
        if wc not in (1, w1):
            return f"control has width {wc}: give a scalar control or one of width {w1}"
        return None

    def passes_u1(self, control: float) -> bool:
        """Does ``control`` pass the criterion (y = u1)? The kernel's comparisons."""
        c, threshold = float(control), float(self.params.threshold)
        if self.params.criterion == ">=":
            return c >= threshold
        if self.params.criterion == ">":
            return c > threshold
        return c != 0.0

    def reduced(self, constant: dict[str, np.ndarray]) -> tuple[tuple[str, ...], Any] | None:
        """With a constant control that picks one data input for every element: y is a
        copy of that input."""
        if "control" not in constant:
            return None
        on = {self.passes_u1(c) for c in np.asarray(constant["control"]).ravel()}
        if len(on) != 1:
            return None
        return ("u1",) if on == {True} else ("u2",), copy_output

    def record(self) -> SwitchRecord:
        return SwitchRecord(CRITERIA.index(self.params.criterion), float(self.params.threshold))
