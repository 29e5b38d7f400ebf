"""Batched compiled runs: many variants of one diagram in one compiled call.

A batch's first run is loaded as usual (its plan, its compiled loop); every other run is
a *variant* of it when only block parameters change: a run whose overrides differ only
in parameters of leaf blocks (``block.param`` with a number, a boolean, a text choice or
an absolute file path; an expression or a relative file is read in its diagram's scope,
by a separate run) builds only those blocks again; any other run (diagram parameters,
subsystem parameters) builds its model again — no check, plan or compile — and its
blocks whose parameters differ are the changed ones. Changed blocks that keep their
structure (type, ports and widths, rate, kernels, state sizes, record type and array
shapes — what the compiled loop depends on) become new records in that variant's row of
the batch; any other change (a type swap, another connection, solver or width) makes the
run a separate one.

The variants' memory has a leading run axis: records ``recs[run, byte]``, states,
signals, stage derivatives, counters and log rows ``[run, …]``, and one address table
per run pointing into its rows (the step, the schedule, the gather and call tables are
shared). :func:`_run_all` — compiled with numba, ``prange`` over the runs, so the
batch uses every core numba is given — calls the diagram's own compiled ``run_chunk``
once per run over all ticks. Nothing is recompiled, and no Python runs between a
variant's ticks. The per-variant cost is the building of the changed blocks' records
(and for a diagram parameter the model build) and the metrics: no check, plan or
runner per run.

Runs that are not variants, a variable-step solver, a diagram that does not compile
or has Python-stepped blocks (FMUs, :mod:`blocksim.stepped`), and variants that fail in
the batch (a non-finite value, a kernel that raised: the separate run gives the
message) run one by one as in :mod:`.worker`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..driver import check_backend
from ..results import Results
from .worker import Job, Settings, failed_row, load_run, row_of, run_one

_KERNEL: dict[str, Any] = {}


def _batch_kernel() -> Any:
    """``_run_all(fn, k0, k1, tables, stride, status)``: ``fn(k0, k1, &tables[r])`` for
    every run r in parallel (``fn``: a compiled loop's ``run_chunk`` address)."""
    if "kernel" in _KERNEL:
        return _KERNEL["kernel"]
    from llvmlite import ir
    from numba import njit, prange, types
    from numba.extending import intrinsic

    @intrinsic
    def call_chunk(typingctx, fn, k0, k1, table):
        sig = types.int64(types.int64, types.int64, types.int64, types.int64)

        def codegen(context, builder, signature, args):
            i64 = ir.IntType(64)
            fnty = ir.FunctionType(i64, [i64, i64, i64.as_pointer()])
            fp = builder.inttoptr(args[0], fnty.as_pointer())
            tab = builder.inttoptr(args[3], i64.as_pointer())
            return builder.call(fp, [args[1], args[2], tab])

        return sig, codegen

    @njit(parallel=True, nogil=True, cache=True)
    def run_all(fn, k0, k1, base, stride, status):
        for r in prange(status.shape[0]):
            status[r] = call_chunk(fn, k0, k1, base + r * stride)  # type: ignore[call-arg]

    _KERNEL["kernel"] = run_all
    return run_all


def _leaf(key: str, model: Any) -> tuple[str, str] | None:
    block, _, param = key.rpartition(".")
    if block in model.blocks and param != "type" and \
            param in type(model.blocks[block]).Params.model_fields:
        return block, param
    return None


def _same_structure(a: Any, b: Any) -> bool:
    """Does block ``b`` run on the compiled code of block ``a`` (both sized)?"""
    return (type(a) is type(b) and a.input_ports() == b.input_ports()
            and a.output_ports() == b.output_ports() and a.sample_time() == b.sample_time()
            and a.direct_feedthrough() == b.direct_feedthrough()
            and a.output == b.output and a.derivative == b.derivative
            and a.update == b.update and a.n_cstates() == b.n_cstates()
            and a.n_dstates() == b.n_dstates())


def _in_scope(cls: Any, key: str, value: Any) -> bool:
    """Is text ``value`` of parameter ``key`` read in its diagram's scope — an expression
    among its parameters, a file name relative to its folder — so that only a separate
    run evaluates it as ``blocksim.run`` does?"""
    from ..model import _is_path_field, _is_text_field

    info = cls.Params.model_fields.get(key)
    if not isinstance(value, str) or info is None:
        return False
    if _is_path_field(info.annotation):
        return not Path(value).is_absolute()
    return not _is_text_field(info.annotation)


class Template:
    """A batch's first run loaded and compiled: the memory every variant copies."""

    def __init__(self, checked: Any, t_end: float | None):
        from ..backends.numba import prepare
        from ..backends.numba.records import record_type
        from ..plan import plan_for

        self.checked = checked
        self.plan = plan_for(checked, t_end)
        self.runner = prepare(self.plan, checked.model.solver.method)
        self.index = {bp.name: bp for bp in self.plan.blocks}
        self._rtype = record_type
        self._types: dict[str, Any] = {}  # numba record type of a template block
        self.columns = list(self.plan.log_columns)

    def variant(self, changes: dict[str, dict[str, Any]]) -> list[tuple[Any, Any, Any]] | None:
        """The changed blocks (plan entry, new sized block, its record) of a variant of
        leaf-block parameter ``changes``, or None when one is not a pure parameter change
        of the compiled structure."""
        from ..model import evaluate_params

        new_blocks = {}
        for name, params in changes.items():
            old = self.checked.model.blocks[name]
            cls = type(old)
            if any(_in_scope(cls, k, v) for k, v in params.items()):
                return None
            try:
                values = params if all(isinstance(v, int | float) for v in params.values()) \
                    else evaluate_params(cls, params, {}, Path("/"))
                new_params = cls.Params.model_validate({**old.params.model_dump(), **values})
                new_blocks[name] = cls(name=name, params=new_params)
            except Exception:
                return None  # the separate run reports it
        return self._adopt(new_blocks)

    def rebuilt(self, settings: Settings, overrides: dict[str, Any]
                ) -> list[tuple[Any, Any, Any]] | None:
        """The changed blocks of a run with any overrides (diagram parameters too): the
        model is built again (not checked, planned or compiled) and compared with the
        template's, block by block; None when its structure differs."""
        from ..model import build

        tm = self.checked.model
        try:
            m = build(settings.diagram, overrides)
            if settings.solver:
                m.solver = m.solver.model_validate({**m.solver.model_dump(),
                                                    **settings.solver})
        except Exception:
            return None
        if list(m.blocks) != list(tm.blocks) or m.solver != tm.solver or \
                [(c.src, c.dst) for c in m.connections] != \
                [(c.src, c.dst) for c in tm.connections]:
            return None
        changed = {}
        for name, new in m.blocks.items():
            old = tm.blocks[name]
            if type(new) is not type(old):
                return None
            try:
                same = bool(new.params == old.params)
            except Exception:  # arrays in the parameters: compare the records instead
                same = False
            if not same:
                changed[name] = new
        return self._adopt(changed)

    def _adopt(self, blocks: dict[str, Any]) -> list[tuple[Any, Any, Any]] | None:
        """Sized blocks and records of new ``blocks`` that fit the compiled structure."""
        from ..checks import sized

        widths = self.checked.widths
        if self.plan.reduced_on.intersection(blocks):
            return None  # a constant the plan folded changes: planned again, on its own
        out = []
        for name, block in blocks.items():
            bp = self.index[name]
            try:
                new = sized(block, widths)
                ins = {p.name: widths[(name, p.name)] for p in new.input_ports()}
                outs = new.infer_output_widths(ins)
                if any(outs.get(p.name) not in (None, widths[(name, p.name)])
                       for p in new.output_ports()):
                    return None
                if not _same_structure(bp.block, new):
                    return None
                rec = new.record()
            except Exception:
                return None
            if name not in self._types:
                self._types[name] = self._rtype(bp.record)
            if self._rtype(rec) != self._types[name]:
                return None
            out.append((bp, new, rec))
        return out


def _changes(template_overrides: dict[str, Any], overrides: dict[str, Any], model: Any
             ) -> dict[str, dict[str, Any]] | None:
    """Leaf-block parameter changes of a run against the template's, or None."""
    keys = set(template_overrides) | set(overrides)
    out: dict[str, dict[str, Any]] = {}
    for key in keys:
        if key not in overrides or key not in template_overrides:
            return None
        a, b = template_overrides[key], overrides[key]
        if type(a) is type(b) and a == b:
            continue
        leaf = _leaf(key, model)
        if leaf is None or not isinstance(b, int | float | bool | str):
            return None
        out.setdefault(leaf[0], {})[leaf[1]] = b
    return out


def run_batched(job: Job, traces: dict[int, tuple[np.ndarray, np.ndarray]],
                on_run: Callable[[], None] | None = None) -> list[dict[str, Any]]:
    """Every run of ``job``: its variants in one compiled call, the rest one by one."""
    settings = job.settings
    rows: dict[int, dict[str, Any]] = {}
    overrides = dict(job.runs)
    first, first_over = job.runs[0]
    t0, c0 = time.perf_counter(), time.process_time()
    tpl: Template | None = None
    fixed = False
    if check_backend(settings.backend) != "python":
        from ..stepped import SteppedRun

        try:
            tpl = Template(load_run(settings, first_over), settings.t_end)
            # Python-stepped blocks (FMUs) step between chunks: not in one compiled call
            fixed = tpl.runner.tab is not None and not SteppedRun.needed(tpl.plan)
        except Exception:  # not compilable, a bad first run: every run on its own
            tpl = None
    variants: list[tuple[int, list[Any]]] = []
    alone: list[tuple[int, dict[str, Any]]] = []
    for run, over in job.runs:
        built = None
        if tpl is not None and fixed:
            ch = _changes(first_over, over, tpl.checked.model)
            built = tpl.variant(ch) if ch is not None else tpl.rebuilt(settings, over)
        if built is None:
            alone.append((run, over))
        else:
            variants.append((run, built))
    if variants and tpl is not None:
        wall = (time.perf_counter() - t0) / len(variants)
        cpu = (time.process_time() - c0) / len(variants)
        for run, res_or_exc, dt, dc in _in_groups(tpl, variants):
            if isinstance(res_or_exc, Results):
                rows[run] = row_of(settings, run, res_or_exc, tpl.plan.h * tpl.plan.log_every,
                                   wall + dt, cpu + dc, traces)
            else:
                alone.append((run, overrides[run]))  # the separate run says why
            if on_run is not None and run in rows:
                on_run()
    for run, over in alone:
        rows[run] = run_one(settings, run, over, traces)
        if on_run is not None:
            on_run()
    missing = [r for r, _ in job.runs if r not in rows]
    for r in missing:  # pragma: no cover - every run is in one of the two lists
        rows[r] = failed_row(settings, r, RuntimeError("lost in the batch"), 0.0, 0.0)
    return [rows[r] for r, _ in job.runs]


#: bytes of per-variant buffers (log rows above all) one compiled call may hold
MEMORY_BUDGET = 512 * 2**20


def _in_groups(tpl: Template, variants: list[tuple[int, list[Any]]]
               ) -> list[tuple[int, Any, float, float]]:
    """:func:`_run_variants` on groups of variants whose buffers fit MEMORY_BUDGET."""
    p = tpl.plan
    per = 8 * ((p.n_steps // p.log_every + 2) * (1 + p.log_idx.size)
               + p.n_sig + 8 * p.x0.size + p.z0.size) + tpl.runner.recs.size
    size = max(1, MEMORY_BUDGET // per)
    out = []
    for i in range(0, len(variants), size):
        out.extend(_run_variants(tpl, variants[i:i + size]))
    return out


def _run_variants(tpl: Template, variants: list[tuple[int, list[Any]]]
                  ) -> list[tuple[int, Any, float, float]]:
    """Run every variant in one compiled call; (run, Results or None, wall and CPU
    seconds each)."""
    from ..backends.numba.codegen import N_SLOTS, Slot

    t0, c0 = time.perf_counter(), time.process_time()
    r = tpl.runner
    plan, prog = tpl.plan, r.loop.program
    n = len(variants)
    keep_alive: list[Any] = []

    def per_run(a: np.ndarray, copy: bool = True) -> np.ndarray:
        out = np.empty((n, *a.shape), dtype=a.dtype)
        out[:] = a if copy else 0
        return out

    x, xs, z = per_run(plan.x0), per_run(plan.x0), per_run(plan.z0)
    recs = per_run(r.recs)
    for v, (_, built) in enumerate(variants):
        for bp, new, rec in built:
            i = bp.index
            prog.layouts[i].pack(rec, recs[v], prog.rec_offset[i])
            keep_alive.append(rec)
            x0, x1 = bp.x
            if x1 > x0:
                x[v, x0:x1] = np.asarray(new.initial_cstates(), dtype=float).reshape(-1)
                xs[v, x0:x1] = x[v, x0:x1]
            z0, z1 = bp.z
            if z1 > z0:
                z[v, z0:z1] = np.asarray(new.initial_dstates(), dtype=float).reshape(-1)
    sig, dx, st = per_run(r.sig, False), per_run(r.dx, False), per_run(r.st, False)
    ubuf, ctr, out = per_run(r.ubuf, False), per_run(r._ctr0), per_run(r.out, False)
    rows_max = plan.n_steps // plan.log_every + 2
    logt = np.zeros((n, rows_max))
    logd = np.zeros((n, rows_max, max(1, plan.log_idx.size)))
    tables = np.empty((n, N_SLOTS), dtype=np.int64)
    tables[:] = r.table
    for slot, arr in ((Slot.X, x), (Slot.XS, xs), (Slot.Z, z), (Slot.SIG, sig),
                      (Slot.DX, dx), (Slot.ST, st), (Slot.UBUF, ubuf), (Slot.RECS, recs),
                      (Slot.CTR, ctr), (Slot.OUT, out), (Slot.LOGT, logt), (Slot.LOGD, logd)):
        row = arr.strides[0] if arr.size else 0
        tables[:, slot] = arr.ctypes.data + row * np.arange(n, dtype=np.int64)
    status = np.zeros(n, dtype=np.int64)
    _batch_kernel()(r.loop.entries["run_chunk"], 0, plan.n_steps + 1, tables.ctypes.data,
                    N_SLOTS * 8, status)
    each = (time.perf_counter() - t0) / n
    each_cpu = (time.process_time() - c0) / n
    results: list[tuple[int, Any, float, float]] = []
    ncols = plan.log_idx.size
    for v, (run, _) in enumerate(variants):
        if status[v] != 0:
            results.append((run, None, each, each_cpu))
            continue
        k = int(out[v, 1])
        res = Results(logt[v, :k].copy(), logd[v, :k, :ncols].copy(), tpl.columns,
                      {}, "ok", "")
        results.append((run, res, each, each_cpu))
    del keep_alive
    return results

