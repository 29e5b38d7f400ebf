"""Independent parts of a diagram: the groups of blocks that exchange no signal.

Three cars of thesis case 3, the two approaches of case 2 or the variants of case 4 sit
in one diagram so that one run gives one results file and one set of figures, but no
signal passes between them. :func:`split` finds such parts — the connected components
of the block graph, where a source block (no inputs) read by several parts is copied
into each, as it computes the same values wherever it sits — and gives each the
:class:`~blocksim.checks.Checked` of a diagram of its own: the blocks, connections,
rates, execution order (the whole diagram's, restricted), co-simulation boundaries and
logged signals of the part, with the whole diagram's base step.

A part computes exactly what its blocks compute in the whole diagram: the same kernels
in the same relative order, the same states, the same Runge–Kutta steps (each state is
advanced by its own derivatives only), so its log columns are bitwise the same. The
driver runs the parts side by side (:mod:`blocksim.side_by_side`).

A diagram is not split (None) when it has one part, when a co-simulation boundary
spans parts or integrates its *outside* at its step (that side would then be the rest
of the whole diagram), or when a part's time grid would differ from the whole's.
"""

from __future__ import annotations

import dataclasses

import networkx as nx

from .checks import Checked
from .model import Model
from .plan import Plan, log_signal_names, make_plan, resolve_signal


def _components(checked: Checked) -> list[set[str]]:
    """Blocks grouped by connections, sources (no inputs) left out."""
    model = checked.model
    sources = {n for n, b in model.blocks.items() if not b.input_ports()}
    g = nx.Graph()
    g.add_nodes_from(n for n in model.blocks if n not in sources)
    g.add_edges_from((c.src[0], c.dst[0]) for c in model.connections
                     if c.src[0] not in sources)
    parts = [set(c) for c in nx.connected_components(g)]
    position = {n: i for i, n in enumerate(model.blocks)}
    parts.sort(key=lambda p: min(position[n] for n in p))
    return parts


def _boundaries_fit(model: Model, parts: list[set[str]]) -> bool:
    """Does every co-simulation boundary lie within one part (and integrate at its step
    only its inside, if any side)?"""
    for inserted in model.boundaries:
        b = inserted.boundary
        names = {n for n in model.blocks if b.is_inside(n)}
        names |= {c.hold for c in inserted.crossings if c.hold}
        names |= {end[0] for src, dst in b.connections for end in (src, dst)}
        touched = [i for i, p in enumerate(parts) if p & names]
        if len(touched) > 1 or (b.slow_side == "outside" and len(parts) > 1):
            return False
    return True


def _restrict(checked: Checked, own: set[str], copied: set[str],
              logged_by: dict[str, str]) -> Checked:
    """The part of ``checked`` made of the blocks ``own`` (and the sources ``copied``,
    computed again but logged by the part that owns them); ``logged_by``: each logged
    signal's source block."""
    model = checked.model
    names = own | copied
    logged = [s for s, block in logged_by.items() if block in own]
    sub = dataclasses.replace(
        model,
        blocks={n: b for n, b in model.blocks.items() if n in names},
        connections=[c for c in model.connections if c.dst[0] in names],
        log=model.log.model_copy(update={"signals": logged}),
        plots=[],
        aliases={a: src for a, src in model.aliases.items() if src[0] in names},
        where={n: w for n, w in model.where.items() if n in names},
        boundaries=[i for i in model.boundaries
                    if any(i.boundary.is_inside(n) for n in own)
                    or any(c.hold in own for c in i.crossings)],
    )
    return Checked(
        model=sub,
        drivers={k: c for k, c in checked.drivers.items() if k[0] in names},
        widths={k: w for k, w in checked.widths.items() if k[0] in names},
        rates={n: r for n, r in checked.rates.items() if n in names},
        order=[n for n in checked.order if n in names],
        base_step=checked.base_step,
        graph=checked.graph.subgraph(n for n in checked.graph if n[0] in names).copy(),
        units={k: u for k, u in checked.units.items() if k[0] in names},
    )


def split(checked: Checked) -> list[Checked] | None:
    """The independent parts of ``checked`` (None: it is one part, or cannot be split)."""
    model = checked.model
    parts = _components(checked)
    if len(parts) < 2 or not _boundaries_fit(model, parts):
        return None
    sources = [n for n in model.blocks if not model.blocks[n].input_ports()]
    readers: dict[str, set[int]] = {n: set() for n in sources}
    for c in model.connections:
        if c.src[0] in readers:
            readers[c.src[0]].update(i for i, p in enumerate(parts) if c.dst[0] in p)
    owner = {n: min(readers[n], default=0) for n in sources}
    logged_by = {s: resolve_signal(checked, s)[0] for s in log_signal_names(checked)}
    out = []
    for i, own in enumerate(parts):
        mine = own | {n for n in sources if owner[n] == i}
        copied = {n for n in sources if i in readers[n] and owner[n] != i}
        out.append(_restrict(checked, mine, copied, logged_by))
    return out


def plan_parts(p: Plan) -> list[Plan] | None:
    """The plans of the independent parts of plan ``p`` (made once per plan), each on
    ``p``'s time grid; None when ``p``'s diagram is one part."""
    if p.parts is None:
        checked_parts = split(p.checked)
        plans = [make_plan(c, p.t_end) for c in checked_parts] if checked_parts else []
        if any((q.h, q.n_steps, q.log_every) != (p.h, p.n_steps, p.log_every)
               for q in plans):
            plans = []
        p.parts = plans
    return p.parts or None
