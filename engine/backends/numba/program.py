"""What the compiled loop of a plan consists of: units, inputs, records, calls, groups.

:func:`program` reads a plan once and decides everything the generated code depends on
(so :mod:`.codegen` only writes it out and :mod:`.runtime` only fills buffers):

- the unit of every block in every role it has (:mod:`.units`);
- how each block's input vector is formed: a view of the signal vector when its inputs
  are one contiguous run of it (and not its own outputs), else gathered into a buffer;
- where each block's record lies in the record buffer;
- the call lists (major outputs, continuous-rate outputs, derivatives, updates, and
  per state group its RK stages' outputs and derivatives) cut into *runs*: consecutive
  calls of one unit on continuous blocks of one group become one loop (a chain of gains,
  a bank of identical filters), so the code grows with the number of distinct kernels
  in a row, not with the number of blocks;
- the due flags: one per discrete or constant block, one per slow state group (its
  continuous blocks are due at its exchange ticks).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...plan import BlockPlan, Group, Plan
from ...solvers import TABLEAUX, Tableau
from .records import Layout, NotPackable, arrays, record_type, struct_size
from .units import Role, UnitSpec

#: consecutive same-unit calls run as one loop from this many on
MIN_GROUP = 2


class RecordError(Exception):
    """A block's record cannot be laid out in memory; names the block."""

    def __init__(self, bp: BlockPlan, reason: str):
        self.block, self.type_name, self.reason = bp.name, bp.block.type_name, reason
        super().__init__(f"block '{bp.name}' ({bp.block.type_name}): {reason}")


@dataclass(frozen=True)
class Input:
    """A block's input vector: ``sig[start:start + n]`` or ``ubuf[start:start + n]``."""

    gathered: bool
    start: int
    n: int
    gidx: int = 0  # gathered: where its signal indices start in the gather table


@dataclass(frozen=True)
class Call:
    """One unit called on one block (or, as a run, on several)."""

    unit: int  # index into Program.units
    blocks: tuple[int, ...]
    guarded: bool  # discrete/constant block: called only when due

    @property
    def run(self) -> bool:
        return len(self.blocks) > 1


@dataclass
class Program:
    plan: Plan
    units: list[UnitSpec] = field(default_factory=list)
    unit_of: dict[tuple[int, Role], int] = field(default_factory=dict)
    inputs: list[Input] = field(default_factory=list)
    gidx: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    n_ubuf: int = 0
    rec_offset: list[int] = field(default_factory=list)
    rec_size: int = 0
    layouts: list[Layout] = field(default_factory=list)
    discrete: list[int] = field(default_factory=list)  # per due flag: its (first) block
    flag: dict[int, int] = field(default_factory=dict)  # guarded block → its due flag
    major: list[Call] = field(default_factory=list)
    minor: list[Call] = field(default_factory=list)
    derivs: list[Call] = field(default_factory=list)
    updates: list[Call] = field(default_factory=list)
    #: per state group (plan.groups): its RK stages' outputs and its derivatives
    stage: list[list[Call]] = field(default_factory=list)
    group_derivs: list[list[Call]] = field(default_factory=list)

    def due_index(self, block: int) -> int:
        return self.flag[block]

    def fingerprint(self) -> tuple:
        """Everything of the program the generated loop code depends on (its cache key
        covers this and the unit keys): layout, inputs, record offsets, call lists."""
        plan = self.plan
        return (plan.n_sig, plan.x0.size, plan.z0.size, self.n_ubuf,
                tuple((bp.x, bp.z, bp.y, bp.kind) for bp in plan.blocks),
                tuple(self.inputs), tuple(self.rec_offset), tuple(self.gidx.tolist()),
                tuple(self.discrete), tuple(sorted(self.flag.items())),
                tuple((g.every, g.method, g.x, tuple(g.keep.tolist())) for g in plan.groups),
                *(tuple(calls) for calls in (self.major, self.minor, self.derivs,
                                             self.updates, *self.stage, *self.group_derivs)))

    def _fixed_lists(self) -> list[list[Call]]:
        return [self.major, *self.stage, *self.group_derivs, self.updates]

    def sites(self) -> dict[int, int]:
        """Call sites per unit index in the generated code (a run counts once)."""
        out: dict[int, int] = {}
        for calls in self._fixed_lists():
            for c in calls:
                out[c.unit] = out.get(c.unit, 0) + 1
        return out

    def n_calls(self) -> int:
        """Call sites in the generated code (a run counts once)."""
        return sum(len(c) for c in self._fixed_lists())


def _kernel(bp: BlockPlan, role: Role) -> Any:
    return {Role.OUTPUT: bp.block.output, Role.DERIVATIVE: bp.block.derivative,
            Role.UPDATE: bp.block.update}[role]


def program(plan: Plan) -> Program:
    """The program of ``plan``: what its compiled loop calls, on which memory."""
    prog = Program(plan)
    _records(prog)
    _inputs(prog)
    _units(prog)
    used = set(plan.order) | set(plan.updates)
    groups: dict[int, int] = {}  # slow group → its flag
    for i in sorted(used):
        bp = plan.blocks[i]
        if bp.kind in ("discrete", "constant"):
            prog.flag[i] = len(prog.discrete)
            prog.discrete.append(i)
        elif bp.group:
            if bp.group not in groups:
                groups[bp.group] = len(prog.discrete)
                prog.discrete.append(i)
            prog.flag[i] = groups[bp.group]
    major = [i for i in plan.order if plan.blocks[i].has_output]
    prog.major = _calls(prog, Role.OUTPUT, major, at_ticks=True)
    prog.minor = _calls(prog, Role.OUTPUT, plan.minor)
    prog.derivs = _calls(prog, Role.DERIVATIVE, plan.derivs)
    prog.updates = _calls(prog, Role.UPDATE, plan.updates, at_ticks=True)
    for g in plan.groups:
        prog.stage.append(_calls(prog, Role.OUTPUT, stage_minor(plan, g.minor, g.derivs)))
        prog.group_derivs.append(_calls(prog, Role.DERIVATIVE, g.derivs))
    return prog


@dataclass(frozen=True)
class GroupStep:
    """Where a state group's RK step finds its coefficients and stage rows: ``CA`` from
    ``ca0`` (stages × stages), ``CB`` and ``CC`` from ``cb0``, stage derivative rows from
    ``row0`` of ``ST`` (full rows of the state vector; the group uses its slice)."""

    group: Group
    tab: Tableau
    ca0: int
    cb0: int
    row0: int

    def coefficients(self, h: float) -> tuple[list[float], list[float], list[float]]:
        """H·a_ij, H·b_i and m·c_i (H = m·h), computed as the python backend does."""
        tab, m = self.tab, self.group.every
        step = m * h
        s = tab.stages
        return ([step * tab.a[i, j] for i in range(s) for j in range(s)],
                [step * b for b in tab.b], [m * c for c in tab.c])


def group_steps(plan: Plan, tab: Tableau) -> list[GroupStep]:
    """The RK steps of the plan's state groups (the base group with ``tab``)."""
    out, ca0, cb0, row0 = [], 0, 0, 0
    for i, g in enumerate(plan.groups):
        tg = tab if i == 0 else TABLEAUX[g.method]
        out.append(GroupStep(g, tg, ca0, cb0, row0))
        ca0 += tg.stages ** 2
        cb0 += tg.stages
        row0 += tg.stages
    return out


def _records(prog: Program) -> None:
    layouts: dict[Any, Layout] = {}
    sizes: dict[Any, int] = {}
    off = 0
    for bp in prog.plan.blocks:
        try:
            ty = record_type(bp.record)
            if ty not in sizes:
                sizes[ty] = struct_size(ty)
            array_layout, size = arrays(bp.record, sizes[ty])
            if (ty, array_layout) not in layouts:
                layouts[(ty, array_layout)] = Layout(ty, array_layout, size)
            lay = layouts[(ty, array_layout)]
        except NotPackable as exc:
            raise RecordError(bp, str(exc)) from None
        except Exception as exc:  # numba cannot type it at all
            raise RecordError(bp, f"its record cannot be typed by numba: {exc}") from None
        off = -(-off // 8) * 8
        prog.rec_offset.append(off)
        prog.layouts.append(lay)
        off += lay.size
    prog.rec_size = -(-off // 8) * 8


def _inputs(prog: Program) -> None:
    gidx: list[int] = []
    nu = 0
    for bp in prog.plan.blocks:
        idx = bp.in_idx
        own = set(range(bp.y[0], bp.y[1]))
        contiguous = idx.size > 0 and bool(np.all(np.diff(idx) == 1))
        if contiguous and not own.intersection(idx.tolist()):
            prog.inputs.append(Input(False, int(idx[0]), int(idx.size)))
        else:
            prog.inputs.append(Input(True, nu, int(idx.size), len(gidx)))
            gidx.extend(int(s) for s in idx)
            nu += int(idx.size)
    prog.gidx = np.asarray(gidx, dtype=np.int64)
    prog.n_ubuf = nu


def _units(prog: Program) -> None:
    index: dict[UnitSpec, int] = {}
    for bp in prog.plan.blocks:
        if bp.name in prog.plan.not_computed:
            continue
        nx, nz = bp.x[1] - bp.x[0], bp.z[1] - bp.z[0]
        roles = [(Role.OUTPUT, bp.has_output, bp.y[1] - bp.y[0]),
                 (Role.DERIVATIVE, bp.has_derivative, nx), (Role.UPDATE, bp.has_update, 0)]
        for role, has, ny in roles:
            if not has:
                continue
            lay = prog.layouts[bp.index]
            spec = UnitSpec(_kernel(bp, role), role, lay.type, lay.arrays, nx, nz,
                            int(bp.in_idx.size), ny)
            if spec not in index:
                index[spec] = len(prog.units)
                prog.units.append(spec)
            prog.unit_of[(bp.index, role)] = index[spec]


def _calls(prog: Program, role: Role, blocks: list[int], at_ticks: bool = False
           ) -> list[Call]:
    """Calls of ``role`` on ``blocks`` in order; runs of one unit on continuous blocks of
    one group with inputs of one kind (views or gathered) become one call on several
    blocks. ``at_ticks``: the calls of a tick (major outputs, updates), where a slow
    group's continuous blocks are guarded by its flag (within a step they are not)."""
    plan = prog.plan
    out: list[Call] = []
    run: list[int] = []

    def flush() -> None:  # a run is of one group: guarded by its one flag, or not at all
        guarded = at_ticks and bool(run) and plan.blocks[run[0]].guarded
        if len(run) >= MIN_GROUP:
            out.append(Call(prog.unit_of[(run[0], role)], tuple(run), guarded))
        else:
            out.extend(Call(prog.unit_of[(i, role)], (i,), guarded) for i in run)
        run.clear()

    key = None
    for i in blocks:
        bp = plan.blocks[i]
        groupable = bp.kind == "continuous"
        k = (prog.unit_of[(i, role)], prog.inputs[i].gathered, bp.group) if groupable else None
        if k is not None and k == key:
            run.append(i)
            continue
        flush()
        key = k
        if k is not None:
            run.append(i)
        else:
            out.append(Call(prog.unit_of[(i, role)], (i,), True))
    flush()
    return out


def stage_minor(plan: Plan, minor_blocks: list[int], derivs: list[int]) -> list[int]:
    """Blocks of ``minor_blocks`` (continuous-rate, in order) the derivatives ``derivs``
    depend on (the others need no stage value).

    Outputs not read, directly or through other continuous blocks, by a derivative
    kernel cannot change the step's result and are recomputed at the next tick (or, in
    a slow group, restored after its step), so RK stages skip them.
    """
    owner = {}
    for bp in plan.blocks:
        for s in range(bp.y[0], bp.y[1]):
            owner[s] = bp.index
    minor = set(minor_blocks)
    need: set[int] = set()
    stack = [int(s) for i in derivs for s in plan.blocks[i].in_idx]
    while stack:
        b = owner.get(stack.pop())
        if b is None or b in need or b not in minor:
            continue
        need.add(b)
        stack.extend(int(s) for s in plan.blocks[b].in_idx)
    return [i for i in minor_blocks if i in need]
