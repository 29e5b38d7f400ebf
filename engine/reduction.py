"""Constants folded at plan time: switches with a constant control, and what they drop.

A block may have a simpler form once the values of its inputs fed by constant blocks are
known (:meth:`blocksim.Block.reduced`): ``routing.switch`` with a constant control is a
copy of the one data input it passes. A diagram that picks a mission, a model variant or
an internal/external source by a constant and a switch (the shipped vehicles do) would
otherwise compute, at every step, the branch it throws away.

At plan time the constant blocks' outputs are evaluated (their output kernels at t = 0,
as the run's first tick computes them) and every block with a simpler form is asked.
Such a block then runs its simpler kernel on the inputs it still reads. The blocks *not
computed* are those upstream of an input no longer read that nothing else needs: a block
is needed when it is not upstream of such an input at all (nothing changes for it), when
a signal of it is logged, when it has continuous states (its group's RK slice stays
whole), when it is stepped from Python (an FMU), or when a needed block reads it. A block
not computed keeps its initial outputs (zeros) and states, and nothing reads them: every
logged value is bit for bit what the whole diagram computes. The choice depends on the
constants' and the reduced blocks' parameters (:attr:`Reduced.read`): a sweep that
changes one of them plans its run again.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .block import Block, Port
from .errors import BlocksimError

if TYPE_CHECKING:
    from .checks import Checked
    from .plan import BlockPlan


@dataclass
class Reduced:
    """What :func:`reduce_plan` found."""

    #: block index → why it is not computed
    skipped: dict[int, str] = field(default_factory=dict)
    #: block index → (its simpler form, the signal indices it reads)
    simpler: dict[int, tuple[Block, np.ndarray]] = field(default_factory=dict)
    #: names of the blocks whose parameters decided it (constants, the reduced blocks)
    read: frozenset[str] = frozenset()


def reduce_plan(checked: Checked, blocks: list[BlockPlan], logged: Iterable[str]) -> Reduced:
    """The simpler forms and the blocks not computed of a plan's ``blocks``
    (``logged``: the names of the blocks with a logged signal)."""
    from .stepped import is_stepped

    candidates = [bp for bp in blocks if type(bp.block).reduced is not Block.reduced
                  and not (bp.has_derivative or bp.has_update)]  # (kernels of all inputs)
    if not candidates:
        return Reduced()
    index = {bp.name: bp for bp in blocks}
    drivers = checked.drivers
    values = _Constants(checked, index)
    out = Reduced()
    dropped: dict[tuple[str, str], str] = {}  # (block, input) no longer read → by whom
    read: set[str] = set()
    for bp in candidates:
        constant: dict[str, np.ndarray] = {}
        sources: set[str] = set()
        for port in bp.block.input_ports():
            src = drivers[(bp.name, port.name)].src
            v = values.of(src)
            if v is not None:
                constant[port.name] = v
                sources |= _upstream(checked, {src[0]})
        form = bp.block.reduced(constant) if constant else None
        if form is None:
            continue
        reads, kernel = form
        names = [p.name for p in bp.block.input_ports()]
        unknown = [r for r in reads if r not in names]
        if unknown or not callable(kernel):
            what = (f"inputs it does not have ({', '.join(map(repr, unknown))}; its inputs: "
                    f"{', '.join(names)})" if unknown else f"a kernel that is not a function "
                    f"({kernel!r})")
            raise BlocksimError(f"block '{bp.name}' ({bp.block.type_name}): its reduced() "
                                f"gave {what}; a fault of the block type: report it to its "
                                "author")
        simpler = copy.copy(bp.block)
        simpler.output = kernel  # type: ignore[misc]
        out.simpler[bp.index] = (simpler, _indices(checked, bp, reads))
        read |= sources | {bp.name}
        for port in bp.block.input_ports():
            if port.name not in reads:
                known = " and ".join(constant)
                dropped[(bp.name, port.name)] = (
                    f"'{bp.name}' ({bp.block.type_name}) does not read its input "
                    f"'{port.name}' (its {known} {'are' if len(constant) > 1 else 'is'} "
                    "constant)")
    out.read = frozenset(read)
    if not dropped:
        return out
    upstream = _upstream(checked, {drivers[e].src[0] for e in dropped})
    owners = set(logged)
    needed = {n for n in index if n not in upstream}
    needed |= {n for n in upstream
               if n in owners or index[n].x[1] > index[n].x[0] or is_stepped(index[n].block)}
    stack = list(needed)
    while stack:  # what a needed block reads is needed
        name = stack.pop()
        for port in index[name].block.input_ports():
            if (name, port.name) not in dropped:
                feeder = drivers[(name, port.name)].src[0]
                if feeder not in needed:
                    needed.add(feeder)
                    stack.append(feeder)
    for name in [n for n in index if n in upstream and n not in needed]:  # diagram order
        why = [reason for (dst, port), reason in dropped.items()
               if drivers[(dst, port)].src[0] == name]
        out.skipped[index[name].index] = "; ".join(why) or "it feeds only blocks not computed"
    return out


def _indices(checked: Checked, bp: BlockPlan, ports: tuple[str, ...]) -> np.ndarray:
    """The signal indices of inputs ``ports`` of ``bp``, in that order."""
    at = _slices(checked, bp.name, bp.block.input_ports())
    parts = [bp.in_idx[at[p]] for p in ports]
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)


def _slices(checked: Checked, name: str, ports: Iterable[Port]) -> dict[str, slice]:
    """Where each of ``ports`` (a block's inputs or outputs, in order) sits in the
    block's vector of them."""
    out, offset = {}, 0
    for port in ports:
        w = checked.widths[(name, port.name)]
        out[port.name] = slice(offset, offset + w)
        offset += w
    return out


def _upstream(checked: Checked, names: set[str]) -> set[str]:
    """``names`` and every block they read from, transitively."""
    out, stack = set(names), list(names)
    model = checked.model
    while stack:
        name = stack.pop()
        for port in model.blocks[name].input_ports():
            src = checked.drivers[(name, port.name)].src[0]
            if src not in out:
                out.add(src)
                stack.append(src)
    return out


class _Constants:
    """Outputs of the constant blocks without state, evaluated on demand at t = 0."""

    def __init__(self, checked: Checked, index: dict[str, BlockPlan]):
        self.checked = checked
        self.index = index
        self._y: dict[str, np.ndarray | None] = {}

    def outputs(self, name: str) -> np.ndarray | None:
        """The block's output vector (all its ports), or None when it is not a constant
        evaluated here: a block of another rate or with state, one whose kernel raised or
        gave a non-finite value (the run reports those)."""
        if name in self._y:
            return self._y[name]
        self._y[name] = None
        bp = self.index[name]
        if not (bp.kind == "constant" and bp.has_output and bp.x[1] == bp.x[0]
                and bp.z[1] == bp.z[0]):
            return None
        parts = []
        for port in bp.block.input_ports():
            v = self.of(self.checked.drivers[(name, port.name)].src)
            if v is None:
                return None
            parts.append(v)
        u = np.concatenate(parts) if parts else np.zeros(0)
        y = np.zeros(bp.y[1] - bp.y[0])
        try:
            bp.block.output(0.0, np.zeros(0), np.zeros(0), u, bp.record, y)  # type: ignore[misc]
        except Exception:
            return None
        if not np.all(np.isfinite(y)):
            return None
        self._y[name] = y
        return y

    def of(self, ref: tuple[str, str]) -> np.ndarray | None:
        """The value of output ``ref`` (block, port), or None."""
        name, port = ref
        y = self.outputs(name)
        if y is None:
            return None
        return y[_slices(self.checked, name, self.index[name].block.output_ports())[port]]
