"""The plan: execution order, rate schedule and the flat memory layout of a run.

Signals (every output port), continuous states and discrete states each live in one
flat float64 vector owned by the engine; a block sees slices of them. Time is the
integer tick k of the base step h (t = k·h), so discrete hits never drift.

Continuous states are integrated in *groups* (:class:`Group`): the base group, one RK
step of h at every tick, and one group per co-simulation side integrated at its
communication step H = m·h (``side_solver:``, :mod:`blocksim.cosim`): one RK step of H
every m ticks. Each group has its own slice of the state vector, its derivative blocks
and the continuous-rate blocks its stages recompute; a slow group's continuous blocks
compute their outputs (and updates) only at its exchange ticks, held in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .block import Block, SampleTime, element_names
from .checks import Checked, sized, step_count, timebase
from .errors import Diagnostic, DiagramError, Location
from .model import PortRef
from .reduction import reduce_plan


@dataclass
class BlockPlan:
    """One block's place in the run."""

    index: int
    name: str
    block: Block
    kind: str  # continuous | discrete | constant
    period: int  # ticks between hits (discrete)
    offset: int  # tick of the first hit (discrete)
    in_idx: np.ndarray  # signal indices gathered into the block's input vector
    y: tuple[int, int]  # slice of the signal vector
    x: tuple[int, int]  # slice of the continuous state vector
    z: tuple[int, int]  # slice of the discrete state vector
    record: Any
    has_output: bool
    has_derivative: bool
    has_update: bool
    group: int = 0  # the state group it belongs to (0: the base group)

    @property
    def guarded(self) -> bool:
        """Is it computed only when due (not at every tick)? Discrete and constant blocks,
        and the continuous blocks of a group integrated at a communication step."""
        return self.kind != "continuous" or self.group > 0

    def outputs_due(self, k: int) -> bool:
        """Does the block compute its outputs at tick k? (Also at k = 0 before a late
        first hit, so its output starts from its initial state.)"""
        return k == 0 or self.due(k)

    def due(self, k: int) -> bool:
        """Does the block update (and, after its first hit, compute outputs) at tick k?"""
        if self.kind == "discrete":
            return k >= self.offset and (k - self.offset) % self.period == 0
        if self.kind == "constant":
            return k == 0
        if self.group:  # at the group's exchange ticks (period m, offset 0)
            return k % self.period == 0
        return True


@dataclass
class Group:
    """Continuous states integrated together by one RK method, every ``every`` ticks
    with the step every·h: the base group (``every`` 1) or a co-simulation side."""

    index: int  # its place in Plan.groups (0: the base group)
    name: str  # "" for the base group, else the boundary's
    every: int  # ticks between its steps
    method: str  # its fixed-step method (the base group: the run's)
    x: tuple[int, int]  # its slice of the continuous state vector
    minor: list[int]  # its continuous-rate blocks with outputs, in order (stage outputs)
    derivs: list[int]  # its blocks with continuous state
    keep: np.ndarray  # signal indices of ``minor``'s outputs: restored after its step


@dataclass
class Plan:
    checked: Checked
    blocks: list[BlockPlan]
    order: list[int]  # indices into blocks; a block may appear twice
    minor: list[int]  # blocks recomputed inside a step (continuous rate), in order
    derivs: list[int]  # blocks with continuous state
    updates: list[int]  # blocks with discrete state updates, in order
    n_sig: int
    x0: np.ndarray
    z0: np.ndarray
    h: float
    n_steps: int
    log_every: int
    log_columns: list[str]
    log_idx: np.ndarray
    signal_owner: list[tuple[str, str, int]] = field(default_factory=list)  # per sig index
    #: state groups; the base group first (its ``minor``, ``derivs`` exclude the others')
    groups: list[Group] = field(default_factory=list)
    #: compiled runners of this plan not in use (a run takes one, resets it, gives it back)
    runners: list[Any] = field(default_factory=list, repr=False)
    #: the plans of its independent parts ([] when it is one part; None: not looked at
    #: yet), blocksim.parts.plan_parts
    parts: list[Plan] | None = field(default=None, repr=False)
    #: blocks the run does not compute, with the reason (blocksim.reduction)
    not_computed: dict[str, str] = field(default_factory=dict)
    #: the blocks whose parameters decided ``not_computed`` (a change re-plans)
    reduced_on: frozenset[str] = frozenset()

    @property
    def t_end(self) -> float:
        return self.n_steps * self.h

    def describe_signal(self, i: int) -> str:
        block, port, k = self.signal_owner[i]
        width = self.checked.widths[(block, port)]
        return f"{block}.{port}" + (f"[{k}]" if width > 1 else "")


def _ticks(value: float, h: float) -> int:
    return int(round(value / h))


def log_signal_names(checked: Checked) -> list[str]:
    model = checked.model
    if model.log.signals is not None:
        return list(model.log.signals)
    return [f"{b}.{p.name}" for b, blk in model.blocks.items() for p in blk.output_ports()]


def resolve_signal(checked: Checked, name: str) -> PortRef:
    """``block.port`` (flat, dotted through subsystems) or a subsystem outport → source."""
    model = checked.model
    if name in model.aliases:
        return model.aliases[name]
    block, _, port = name.rpartition(".")
    if block in model.blocks and (block, port) in checked.widths:
        return (block, port)
    if block in model.blocks:
        outs = ", ".join(p.name for p in model.blocks[block].output_ports())
        raise DiagramError(
            f"cannot log '{name}': block '{block}' has no output '{port}' (outputs: {outs})",
            Location(model.file),
        )
    import difflib

    candidates = [f"{b}.{p.name}" for b, blk in model.blocks.items() for p in blk.output_ports()]
    close = difflib.get_close_matches(name, candidates + list(model.aliases), n=3)
    hint = f" Did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    raise DiagramError(f"cannot log '{name}': no such signal.{hint}", Location(model.file))


def log_column_info(checked: Checked) -> dict[str, dict[str, str | None]]:
    """Per logged column: ``unit`` (None if not known), ``description`` of the port and a
    ``label`` with the element's name (``motor.i_dq[0]`` → ``motor.i_d``)."""
    model = checked.model
    info: dict[str, dict[str, str | None]] = {}
    for sname in log_signal_names(checked):
        src = resolve_signal(checked, sname)
        port = next(p for p in model.blocks[src[0]].output_ports() if p.name == src[1])
        w = checked.widths[src]
        prefix = sname.rpartition(".")[0]
        names = element_names(port, w)
        for k in range(w):
            column = sname if w == 1 else f"{sname}[{k}]"
            label = sname if w == 1 else f"{prefix}.{names[k]}" if prefix else names[k]
            info[column] = {"unit": checked.units.get(src), "description": port.description,
                            "label": label}
    return info


def plan_for(checked: Checked, t_end: float | None = None) -> Plan:
    """The plan of ``checked`` for ``t_end`` (made once per model and end time)."""
    key = checked.model.solver.t_end if t_end is None else t_end
    p = checked.plans.get(key)
    if p is None:
        p = checked.plans[key] = make_plan(checked, key)
    return p  # type: ignore[return-value]


def make_plan(checked: Checked, t_end: float | None = None) -> Plan:
    model = checked.model
    t_end = model.solver.t_end if t_end is None else t_end
    if not (t_end > 0 and math.isfinite(t_end)):
        raise DiagramError(f"t_end must be positive and finite, got {t_end}")
    h, log_interval = timebase(model, checked.rates, t_end)
    names = list(model.blocks)
    sig_start: dict[PortRef, int] = {}
    owner: list[tuple[str, str, int]] = []
    n_sig = 0
    for name in names:
        for port in model.blocks[name].output_ports():
            w = checked.widths[(name, port.name)]
            sig_start[(name, port.name)] = n_sig
            owner.extend((name, port.name, k) for k in range(w))
            n_sig += w
    slow, member = _slow_sides(checked, h)
    sized_blocks = {name: sized(model.blocks[name], checked.widths) for name in names}
    x_start: dict[str, int] = {}
    nx_ = 0
    for g in range(len(slow) + 1):  # each group's states one slice, the base group first
        for name in names:
            if member.get(name, 0) == g:
                x_start[name] = nx_
                nx_ += sized_blocks[name].n_cstates()
    blocks: list[BlockPlan] = []
    x_parts: dict[str, np.ndarray] = {}
    z_parts = []
    nz_ = 0
    for i, name in enumerate(names):
        block = sized_blocks[name]
        in_idx: list[int] = []
        for port in block.input_ports():
            src = checked.drivers[(name, port.name)].src
            start = sig_start[src]
            in_idx.extend(range(start, start + checked.widths[src]))
        outs = block.output_ports()
        y0 = sig_start[(name, outs[0].name)] if outs else 0
        y1 = y0 + sum(checked.widths[(name, p.name)] for p in outs)
        ncs, nds = block.n_cstates(), block.n_dstates()
        x_parts[name] = np.asarray(block.initial_cstates(), dtype=float).reshape(ncs)
        z_parts.append(np.asarray(block.initial_dstates(), dtype=float).reshape(nds))
        rate: SampleTime = checked.rates[name]
        kind = "continuous" if rate.kind in ("continuous", "inherited") else rate.kind
        group = member.get(name, 0)
        every = slow[group - 1][1] if group and kind == "continuous" else 1
        try:
            record = block.record()
        except (ValueError, OSError) as exc:
            where = model.where[name]
            raise DiagramError(
                f"block '{name}' ({block.type_name}): {exc}", Location(where.file, where.line, name)
            ) from None
        blocks.append(
            BlockPlan(
                index=i,
                name=name,
                block=block,
                kind=kind,
                period=_ticks(rate.period, h) if kind == "discrete" else every,
                offset=_ticks(rate.offset, h) if kind == "discrete" else 0,
                in_idx=np.asarray(in_idx, dtype=np.int64),
                y=(y0, y1),
                x=(x_start[name], x_start[name] + ncs),
                z=(nz_, nz_ + nds),
                record=record,
                has_output=block.output is not None and y1 > y0,
                has_derivative=block.derivative is not None and ncs > 0,
                has_update=block.update is not None,
                group=group,
            )
        )
        nz_ += nds
    order = [names.index(n) for n in checked.order]
    unique = list(dict.fromkeys(order))
    log_every = _ticks(log_interval, h) if log_interval else 1
    columns, idx = [], []
    for sname in log_signal_names(checked):
        src = resolve_signal(checked, sname)
        w = checked.widths[src]
        start = sig_start[src]
        for k in range(w):
            columns.append(sname if w == 1 else f"{sname}[{k}]")
            idx.append(start + k)
    reduced = reduce_plan(checked, blocks, {owner[i][0] for i in idx})
    for i, (simpler, reads) in reduced.simpler.items():
        blocks[i].block, blocks[i].in_idx = simpler, reads
    skip = reduced.skipped
    order = [i for i in order if i not in skip]
    unique = [i for i in unique if i not in skip]
    minor = [i for i in order if blocks[i].kind == "continuous" and blocks[i].has_output]
    derivs = [i for i in unique if blocks[i].has_derivative]
    x_order = sorted(names, key=x_start.__getitem__)
    return Plan(
        checked=checked,
        blocks=blocks,
        order=order,
        minor=minor,
        derivs=derivs,
        updates=[i for i in unique if blocks[i].has_update],
        n_sig=n_sig,
        x0=np.concatenate([x_parts[n] for n in x_order]) if x_parts else np.zeros(0),
        z0=np.concatenate(z_parts) if z_parts else np.zeros(0),
        h=h,
        n_steps=step_count(model, h, t_end),
        log_every=max(1, log_every),
        log_columns=columns,
        log_idx=np.asarray(idx, dtype=np.int64),
        signal_owner=owner,
        groups=_groups(blocks, minor, derivs, slow, model.solver.method),
        not_computed={blocks[i].name: why for i, why in skip.items()},
        reduced_on=reduced.read,
    )


def _slow_sides(checked: Checked, h: float
                ) -> tuple[list[tuple[str, int, str | None]], dict[str, int]]:
    """The co-simulation sides integrated at their step — (boundary, ticks per step,
    method) each — and the group (1, 2, …) of each of their blocks."""
    model = checked.model
    slow: list[tuple[str, int, str | None]] = []
    member: dict[str, int] = {}
    errors: list[Diagnostic] = []
    for inserted in model.boundaries:
        b = inserted.boundary
        if not b.slow_side:
            continue
        if not model.solver.fixed_step:
            raise DiagramError(
                f"co-simulation boundary '{b.name}' integrates its {b.slow_side} at the "
                f"communication step (side_solver), which needs a fixed-step solver "
                f"(euler, heun, rk4), not {model.solver.method}", b.where)
        every = _ticks(b.step, h)
        slow.append((b.name, every, b.slow_method))
        for name in b.slow_blocks(model.blocks):
            if name in member:
                other = slow[member[name] - 1][0]
                errors.append(Diagnostic(
                    f"block '{name}' is on the side integrated at the communication step "
                    f"of two boundaries ('{other}' and '{b.name}'); a block may be in one",
                    b.where))
                continue
            member[name] = len(slow)
            rate = checked.rates[name]
            if rate.kind == "discrete" and (_ticks(rate.period, h) % every
                                            or _ticks(rate.offset, h) % every):
                w = model.where[name]
                errors.append(Diagnostic(
                    f"block '{name}' (sample time {rate.period:g} s, offset {rate.offset:g} "
                    f"s) is on the {b.slow_side} of co-simulation boundary '{b.name}', "
                    f"which is integrated at its step {b.step:g} s: a discrete block there "
                    "must run at a multiple of that step (from an exchange instant); "
                    "change its sample time or move it out of that side",
                    Location(w.file, w.line, name)))
    if errors:
        raise DiagramError(errors)
    return slow, member


def _groups(blocks: list[BlockPlan], minor: list[int], derivs: list[int],
            slow: list[tuple[str, int, str | None]], method: str) -> list[Group]:
    out = []
    for g, (name, every, side_method) in enumerate([("", 1, None), *slow]):
        xs = [bp.x for bp in blocks if bp.group == g and bp.x[1] > bp.x[0]]
        x = (min(a for a, _ in xs), max(b for _, b in xs)) if xs else (0, 0)
        gminor = [i for i in minor if blocks[i].group == g]
        keep = [s for i in gminor for s in range(*blocks[i].y)] if g else []
        out.append(Group(g, name, every, side_method or method, x, gminor,
                         [i for i in derivs if blocks[i].group == g],
                         np.asarray(keep, dtype=np.int64)))
    return out
