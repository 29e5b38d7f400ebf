"""The compiled backend: the whole diagram fused into one numba-compiled step loop.

From a :class:`~blocksim.plan.Plan` the backend writes the Python source of one function,
``run_chunk``, that advances the run from tick ``k0`` to tick ``k1`` with exactly the
semantics of :func:`blocksim.solvers.fixed.run_fixed` (outputs of the blocks due at k in
execution order, finite check, logging, discrete updates, one Runge–Kutta step of the
continuous state with only continuous-rate blocks recomputed in the stages). Signals,
states, stage derivatives and log rows live in flat preallocated float64 arrays; every
block's kernels are called on fixed views of them, created once before the loop, and
inlined by numba. Nothing is allocated and nothing is dispatched per step.

What makes the loop close to a hand-written one (each measured, docs/benchmarks.md):
- the loop works on stack copies of the signal, state and scratch arrays (copied in at
  the start of a chunk, back at every return; up to ``LOCAL_MAX`` values): LLVM knows a
  stack array aliases nothing, so it keeps signals in registers instead of storing and
  reloading them around every kernel call (the flat argument arrays might alias each
  other and the log, as far as LLVM can tell);
- every view (a block's y, u, x, z, a group's rows, a record's arrays) is made by
  ``fixed_view``, whose shape is a compile-time constant (a slice's or ``reshape``'s is
  computed at run time, so the kernels' loops over it were not unrolled);
- the log rows are written straight into the recorder's buffer when it has room.

What is data and what is code:
- code (part of the cache key): the plan's structure (execution order, which kernels,
  slice positions, widths, which blocks are discrete/constant), the solver method, the
  source files of every kernel and helper it calls, numba's and Python's versions;
- data (passed in, never recompiles): every parameter record, the step ``h``, periods and
  offsets in ticks, ``t_end``, the log interval and the logged signals, initial states.

The generated module is written to ``$BLOCKSIM_CACHE_DIR`` (default
``~/.cache/blocksim/numba``) under a name that is the hash of everything that is code, so
numba's on-disk cache (keyed by the file's modification time) hits in a new process.

The loop runs in chunks of ticks so that Python can report progress, honour Ctrl-C, and
move the log rows of a chunk to the recorder or stream them to a file (bounded memory).
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import threading
import time
import types
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SimulationError
from ..plan import BlockPlan, Plan
from ..solvers import TABLEAUX

#: bump when the generated code changes shape (it is part of the cache key)
CODEGEN_VERSION = 12

#: generated run functions compiled / loaded from the disk cache in this process
COMPILE_COUNT = 0
LOAD_COUNT = 0

_lock = threading.Lock()

#: the run loop works on stack copies of its arrays when they hold at most this many
#: float64 values in all (LLVM then knows they alias nothing, and keeps values in
#: registers instead of storing and reloading them around every kernel call)
LOCAL_MAX = 4096


def _make_stack_array() -> Any:
    """``stack_array(r, c)``: an uninitialised (r, c) float64 C array on the stack.

    r and c must be literal integers; r = 0 gives a 1-D array of c values.
    """
    from numba.core import cgutils
    from numba.core import types as nt
    from numba.extending import intrinsic
    from numba.np.arrayobj import make_array, populate_array

    @intrinsic(prefer_literal=True)
    def stack_array(typingctx, r, c):  # noqa: ARG001 (numba's intrinsic signature)
        if not (isinstance(r, nt.IntegerLiteral) and isinstance(c, nt.IntegerLiteral)):
            return None
        nr, nc = int(r.literal_value), int(c.literal_value)
        shape = (nc,) if nr == 0 else (nr, nc)
        arrty = nt.Array(nt.float64, len(shape), "C")

        def codegen(context, builder, signature, args):
            ty = context.get_value_type(nt.float64)
            n = max(1, nc if nr == 0 else nr * nc)
            ptr = cgutils.alloca_once(builder, ty, size=context.get_constant(nt.intp, n))
            ary = make_array(arrty)(context, builder)
            itemsize = context.get_constant(nt.intp, 8)
            strides = [8 * nc, 8] if nr else [8]
            populate_array(ary, data=ptr,
                           shape=[context.get_constant(nt.intp, d) for d in shape],
                           strides=[context.get_constant(nt.intp, d) for d in strides],
                           itemsize=itemsize, meminfo=None)
            return ary._getvalue()

        return arrty(r, c), codegen

    return stack_array


def _make_fixed_view() -> Any:
    """``fixed_view(a, start, r, c)``: the (r, c) C array of a's elements from ``start`` on.

    ``a`` is a C-contiguous array (any number of dimensions, elements counted flat),
    r and c literal integers (r = 0: a 1-D view of c elements). Unlike a slice or
    ``reshape``, the view's shape is a compile-time constant, so LLVM unrolls the
    kernels' loops over it. The bounds are the plan's, never out of range. An array
    that is not C-contiguous is returned as it is.
    """
    from numba.core import cgutils
    from numba.core import types as nt
    from numba.extending import intrinsic
    from numba.np.arrayobj import make_array, populate_array

    @intrinsic(prefer_literal=True)
    def fixed_view(typingctx, a, start, r, c):  # noqa: ARG001 (numba's intrinsic signature)
        if not (isinstance(a, nt.Array) and isinstance(r, nt.IntegerLiteral)
                and isinstance(c, nt.IntegerLiteral) and isinstance(start, nt.Integer)):
            return None
        if a.layout != "C":
            return a(a, start, r, c), lambda context, builder, signature, args: args[0]
        nr, nc = int(r.literal_value), int(c.literal_value)
        shape = (nc,) if nr == 0 else (nr, nc)
        arrty = nt.Array(a.dtype, len(shape), "C", readonly=not a.mutable)

        def codegen(context, builder, signature, args):
            src = make_array(a)(context, builder, args[0])
            off = context.cast(builder, args[1], signature.args[1], nt.intp)
            size = context.get_abi_sizeof(context.get_data_type(a.dtype))
            out = make_array(arrty)(context, builder)
            strides = [size * nc, size] if nr else [size]
            populate_array(out, data=cgutils.gep(builder, src.data, off),
                           shape=[context.get_constant(nt.intp, d) for d in shape],
                           strides=[context.get_constant(nt.intp, d) for d in strides],
                           itemsize=context.get_constant(nt.intp, size),
                           meminfo=src.meminfo, parent=src.parent)
            return out._getvalue()

        return arrty(a, start, r, c), codegen

    return fixed_view


_FIXED_VIEW: list[Any] = []


def _fixed_view() -> Any:
    if not _FIXED_VIEW:
        _FIXED_VIEW.append(_make_fixed_view())
    return _FIXED_VIEW[0]


_STACK_ARRAY: list[Any] = []


def stack_array_intrinsic() -> Any:
    """The ``stack_array(r, c)`` intrinsic (made once; also for hand-written loops)."""
    if not _STACK_ARRAY:
        _STACK_ARRAY.append(_make_stack_array())
    return _STACK_ARRAY[0]


class NotCompilable(Exception):
    """A block's kernel cannot be compiled by numba; ``block`` names it."""

    def __init__(self, block: str, type_name: str, kernel: str, reason: str):
        self.block, self.type_name, self.kernel, self.reason = block, type_name, kernel, reason
        super().__init__(f"block '{block}' ({type_name}): its {kernel} kernel does not compile "
                         f"with numba: {reason}")


class CompileFailed(Exception):
    """The generated loop did not compile although every kernel does (a backend bug)."""


# --------------------------------------------------------------------------------------
# kernels and their helpers → numba dispatchers
# --------------------------------------------------------------------------------------
_JITTED: dict[Any, Any] = {}


def _helper_functions(fn: types.FunctionType) -> dict[str, types.FunctionType]:
    """Plain Python functions a kernel refers to by global name (helpers to compile)."""
    out = {}
    for name in fn.__code__.co_names:
        obj = fn.__globals__.get(name)
        if isinstance(obj, types.FunctionType):
            out[name] = obj
    return out


#: kernels (with their helpers) up to this many bytes of bytecode are inlined by numba
#: into the generated loop; larger ones are compiled once and called (LLVM may still
#: inline them). Measured: 100 and 1100 give the same loop speed on W1, W2 and case 1,
#: case 1 compiles in 21 s instead of 29 s with 100
INLINE_MAX = 100


def code_size(fn: types.FunctionType, seen: set | None = None) -> int:
    """Bytecode size of ``fn`` plus the helpers it calls (each counted once)."""
    seen = set() if seen is None else seen
    if fn in seen or not hasattr(fn, "__code__"):
        return 0
    seen.add(fn)
    return len(fn.__code__.co_code) + sum(code_size(h, seen)
                                          for h in _helper_functions(fn).values())


def jit_tree(fn: types.FunctionType) -> Any:
    """``numba.njit`` of ``fn`` with every plain function it calls compiled (same way).

    The kernel is cloned with a copy of its globals in which each helper function is
    replaced by its own compiled clone; the block module itself is left untouched.
    Small functions are marked ``inline="always"`` (numba inlines them where called).
    """
    import numba

    if fn in _JITTED:
        return _JITTED[fn]
    if hasattr(fn, "py_func"):  # already a numba dispatcher
        return fn
    g = dict(fn.__globals__)
    for name, helper in _helper_functions(fn).items():
        g[name] = jit_tree(helper)
    clone = types.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)
    clone.__module__ = fn.__module__
    clone.__qualname__ = fn.__qualname__
    inline = "always" if code_size(fn) <= INLINE_MAX else "never"
    jitted = numba.njit(inline=inline, error_model="numpy", _nrt=False)(clone)
    _JITTED[fn] = jitted
    return jitted


def _source_files(fns: list[types.FunctionType]) -> list[str]:
    """Source files of the kernels and (recursively) of the helpers they call."""
    seen: set[Any] = set()
    files: set[str] = set()
    stack = list(fns)
    while stack:
        fn = stack.pop()
        if fn in seen:
            continue
        seen.add(fn)
        f = inspect.getsourcefile(fn) or fn.__code__.co_filename
        files.add(f)
        stack.extend(_helper_functions(fn).values())
    return sorted(files)


# --------------------------------------------------------------------------------------
# code generation
# --------------------------------------------------------------------------------------
@dataclass
class Generated:
    source: str
    kernels: dict[str, Any]  # global name → plain kernel function
    key: str
    files: list[str] = field(default_factory=list)


def _contiguous(idx: np.ndarray) -> bool:
    return idx.size > 0 and bool(np.all(np.diff(idx) == 1))


def _field_spec(v: Any) -> tuple | None:
    """Type signature of one record field, or None when it cannot be stacked."""
    if isinstance(v, bool | np.bool_):
        return ("s", "b")
    if type(v) is int or isinstance(v, np.int64):
        return ("s", "i")
    if type(v) is float or isinstance(v, np.float64):
        return ("s", "f")
    if isinstance(v, np.ndarray) and v.dtype in (np.float64, np.int64, np.bool_):
        if v.ndim == 1:
            return ("a1", v.dtype.str)
        return ("an", v.dtype.str, v.shape)
    return None


def _record_spec(rec: Any) -> tuple | None:
    """(record class, field specs) when ``rec`` is a NamedTuple that can be stacked."""
    cls = type(rec)
    if not (isinstance(rec, tuple) and hasattr(cls, "_fields")):
        return None
    specs = tuple(_field_spec(v) for v in rec)
    if any(s is None for s in specs):
        return None
    return (cls, specs)


_DTYPES = {"s": {"b": np.bool_, "i": np.int64, "f": np.float64}}


def stack_records(recs: list[Any], specs: tuple) -> tuple:
    """Field-wise arrays of same-typed records (the data of one group loop)."""
    out: list[np.ndarray] = []
    for q, spec in enumerate(specs):
        vals = [r[q] for r in recs]
        if spec[0] == "s":
            out.append(np.array(vals, dtype=_DTYPES["s"][spec[1]]))
        elif spec[0] == "a1":
            off = np.zeros(len(vals) + 1, dtype=np.int64)
            off[1:] = np.cumsum([v.size for v in vals])
            flat = (np.concatenate(vals) if vals else np.zeros(0)).astype(np.dtype(spec[1]))
            out.extend([np.ascontiguousarray(flat), off])
        else:
            out.append(np.ascontiguousarray(np.stack(vals).astype(np.dtype(spec[1]))))
    return tuple(out)


#: above this much inlined bytecode per stage, rk stages call separately compiled passes
SPLIT_MIN = 2500

MIN_GROUP = 2  # consecutive same-kernel calls run as one loop from this many on


class _Gen:
    """Writes the source of ``run_chunk`` and ``evaluate`` for one plan.

    Consecutive calls of one kernel on blocks of one record type (a chain of gains, a
    bank of identical filters) become one loop over field-wise stacked records and
    integer slice bounds, so that the compile time grows with the number of distinct
    kernels in a row, not with the number of blocks. Every other call is written out
    with constant slices (views made once, before the loop).
    """

    def __init__(self, plan: Plan, method: str):
        self.plan = plan
        self.method = method
        self.tab = TABLEAUX[method]
        self.kernel_names: dict[Any, str] = {}
        self.kernels: dict[str, Any] = {}
        self.classes: dict[str, Any] = {}  # global name → record class used in groups
        self.slots: list[tuple] = []  # what recs[i] holds: ("rec", b) | ("group", ...)
        self.gidx: list[int] = []  # gather indices into sig for non-contiguous inputs
        self.n_ubuf = 0
        self.u_mode: dict[int, tuple] = {}  # block → ("view", a, b) | ("gather", ...)
        self.slot_of: dict[tuple, int] = {}
        self.single_used: set[int] = set()
        self.groups_used: set[int] = set()
        self.kinds_used: set[tuple] = set()
        self.st_used: set[str] = set()
        self.extra_views: list[str] = []
        self.dx_target = "dx"  # where derivative kernels write: dx, or a stage row stN
        self.group_views: dict[int, list[str]] = {}
        self.group_ids: dict[tuple, int] = {}
        self.group_rows: dict[int, np.ndarray] = {}
        self.group_lens: dict[int, list[set[int]]] = {}
        self.group_slots: list[tuple] = []
        self._layout()
        self.stage_minor = self._stage_minor()

    def kname(self, fn: Any) -> str:
        if fn not in self.kernel_names:
            name = f"K{len(self.kernel_names)}"
            self.kernel_names[fn] = name
            self.kernels[name] = fn
        return self.kernel_names[fn]

    def _layout(self) -> None:
        """Input of every block: a view of sig (contiguous) or a gathered ubuf slice."""
        nu = 0
        for bp in self.plan.blocks:
            idx = bp.in_idx
            own = set(range(bp.y[0], bp.y[1]))
            if idx.size and _contiguous(idx) and not own.intersection(idx.tolist()):
                self.u_mode[bp.index] = ("view", int(idx[0]), int(idx[-1]) + 1)
            else:
                g0 = len(self.gidx)
                self.gidx.extend(int(s) for s in idx)
                self.u_mode[bp.index] = ("gather", nu, nu + idx.size, g0, g0 + idx.size)
                nu += idx.size
        self.n_ubuf = nu

    # --- singletons -------------------------------------------------------------------
    def begin(self) -> None:
        """Start a new generated function (its own set of views)."""
        self.single_used = set()
        self.groups_used: set[int] = set()
        self.kinds_used: set[tuple] = set()
        self.st_used: set[str] = set()
        self.extra_views: list[str] = []  # hoisted views of group loops in this function
        self.dx_target = "dx"

    def record_line(self, i: int) -> str:
        """``p<i> = ...``: block i's record, its arrays as views of constant shape."""
        bp = self.plan.blocks[i]
        s = self.slot_of[("rec", i)]
        spec = _record_spec(bp.record)
        if spec is None or not any(f[0] != "s" for f in spec[1]):
            return f"p{i} = recs[{s}]"
        cls, specs = spec
        name = f"Q{i}"
        self.classes[name] = cls
        args = []
        for q, f in enumerate(specs):
            v = bp.record[q]
            if f[0] == "a1":
                args.append(f"fixed_view(recs[{s}][{q}], 0, 0, {v.size})")
            elif f[0] == "an" and v.ndim == 2:
                args.append(f"fixed_view(recs[{s}][{q}], 0, {v.shape[0]}, {v.shape[1]})")
            else:
                args.append(f"recs[{s}][{q}]")
        return f"p{i} = {name}({', '.join(args)})"

    def views(self) -> list[str]:
        nx = self.plan.x0.size
        lines = [f"{tgt} = fixed_view(st, {int(tgt[2:]) * nx}, 0, {nx})"
                 for tgt in sorted(self.st_used)]

        def fv(arr: str, a: int, b: int) -> str:
            return f"fixed_view({arr}, {a}, 0, {b - a})"

        for i in sorted(self.single_used):
            bp = self.plan.blocks[i]
            lines.append(self.record_line(i))
            lines.append(f"x{i} = {fv('xs', *bp.x)}")
            lines.append(f"z{i} = {fv('z', *bp.z)}")
            if ("out", i) in self.kinds_used:
                lines.append(f"y{i} = {fv('sig', *bp.y)}")
            if ("der", i) in self.kinds_used:
                lines.append(f"dx{i} = {fv('dx', *bp.x)}")
            for tgt in sorted(self.st_used):
                if ("der", i, tgt) in self.kinds_used:
                    lines.append(f"{tgt}_{i} = {fv(tgt, *bp.x)}")
            mode = self.u_mode[i]
            if mode[0] == "view":
                lines.append(f"u{i} = {fv('sig', mode[1], mode[2])}")
            else:
                lines.append(f"u{i} = {fv('ubuf', mode[1], mode[2])}")
        for g in sorted(self.groups_used):
            lines += self.group_views[g]
        return lines + list(dict.fromkeys(self.extra_views))

    def slot(self, key: tuple, value: tuple) -> int:
        if key not in self.slot_of:
            self.slot_of[key] = len(self.slots)
            self.slots.append(value)
        return self.slot_of[key]

    def gather_lines(self, i: int) -> list[str]:
        mode = self.u_mode[i]
        if mode[0] == "view":
            return []
        _, u0, u1, g0, g1 = mode
        if u1 - u0 <= 8:
            return [f"u{i}[{j}] = sig[{s}]" for j, s in enumerate(self.gidx[g0:g1])]
        return [f"for j in range({u1 - u0}):", f"    u{i}[j] = sig[gidx[{g0} + j]]"]

    def single(self, what: str, bp: BlockPlan, t: str) -> list[str]:
        i = bp.index
        self.single_used.add(i)
        self.kinds_used.add((what, i))
        self.slot(("rec", i), ("rec", i))
        fn = {"out": bp.block.output, "der": bp.block.derivative, "upd": bp.block.update}[what]
        k = self.kname(fn)
        tgt = self.dx_target
        if what == "der" and tgt != "dx":
            self.kinds_used.add(("der", i, tgt))
            self.st_used.add(tgt)
        last = {"out": f", y{i}", "der": f", dx{i}" if tgt == "dx" else f", {tgt}_{i}",
                "upd": ""}[what]
        return [*self.gather_lines(i), f"{k}({t}, x{i}, z{i}, u{i}, p{i}{last})"]

    # --- groups -----------------------------------------------------------------------
    def _key(self, what: str, bp: BlockPlan) -> tuple | None:
        if bp.kind != "continuous":
            return None
        spec = _record_spec(bp.record)
        if spec is None:
            return None
        fn = {"out": bp.block.output, "der": bp.block.derivative, "upd": bp.block.update}[what]
        return (what, fn, spec, self.u_mode[bp.index][0])

    def group(self, what: str, members: list[int], t: str) -> list[str]:
        bps = [self.plan.blocks[i] for i in members]
        fn = {"out": bps[0].block.output, "der": bps[0].block.derivative,
              "upd": bps[0].block.update}[what]
        k = self.kname(fn)
        cls, specs = _record_spec(bps[0].record)  # type: ignore[misc]
        gkey = (tuple(members), specs)
        if gkey not in self.group_ids:
            g = self.group_ids[gkey] = len(self.group_ids)
            self.classes[f"R{g}"] = cls
            rows = []
            for bp in bps:
                mode = self.u_mode[bp.index]
                u = (mode[1], mode[2], 0, 0) if mode[0] == "view" else mode[1:]
                rows.append([bp.x[0], bp.x[1], bp.z[0], bp.z[1], u[0], u[1], bp.y[0],
                             bp.y[1], u[2], u[3]])
            s = self.slot(("group", g), ("group", tuple(members), specs,
                                         np.array(rows, dtype=np.int64)))
            gv = [f"G{g} = recs[{s}]", f"B{g} = G{g}[0]"]
            col = 1
            for q, spec in enumerate(specs):
                if spec[0] == "a1":
                    gv += [f"F{g}_{q} = G{g}[{col}]", f"O{g}_{q} = G{g}[{col + 1}]"]
                    col += 2
                else:
                    gv.append(f"F{g}_{q} = G{g}[{col}]")
                    col += 1
            self.group_views[g] = gv
            self.group_rows[g] = np.array(rows, dtype=np.int64)
            self.group_lens[g] = [
                {int(np.asarray(self.plan.blocks[i].record[q]).size) for i in members}
                for q in range(len(specs))]
        g = self.group_ids[gkey]
        self.groups_used.add(g)
        rname = f"R{g}"
        args = []
        for q, spec in enumerate(specs):
            lens = self.group_lens[g][q]
            if spec[0] == "a1" and len(lens) == 1 and next(iter(lens)) > 0:  # equal lengths
                n = next(iter(lens))
                self.group_views[g].append(
                    f"F{g}_{q}r = fixed_view(F{g}_{q}, 0, {len(members)}, {n})")
                args.append(f"F{g}_{q}r[j]")
            elif spec[0] == "a1":
                args.append(f"F{g}_{q}[O{g}_{q}[j]:O{g}_{q}[j + 1]]")
            else:
                args.append(f"F{g}_{q}[j]")
        rows = self.group_rows[g]
        m = len(members)

        def b(c: int) -> str:
            """Column c of the bounds: an affine expression of j when it is one."""
            col = rows[:, c]
            d = int(col[1] - col[0]) if len(col) > 1 else 0
            if np.array_equal(col, col[0] + d * np.arange(len(col))):
                return f"{int(col[0])}" if d == 0 else f"({int(col[0])} + {d} * j)"
            return f"B{g}[j, {c}]"

        def view(arr: str, c0: int) -> str:
            """The members' slices of ``arr`` (bounds in columns c0, c0 + 1).

            Equal widths laid out back to back: rows of a 2-D view made before the loop
            (no slice arithmetic per call); one common slice: that view; else a slice.
            """
            start, stop = rows[:, c0], rows[:, c0 + 1]
            w = stop - start
            if np.all(w == w[0]):
                w0, s0 = int(w[0]), int(start[0])
                name = f"V{g}_{arr}_{c0}"
                if np.all(start == s0):
                    self.extra_views.append(f"{name} = fixed_view({arr}, {s0}, 0, {w0})")
                    return name
                if w0 > 0 and np.array_equal(start, s0 + w0 * np.arange(m)):
                    self.extra_views.append(f"{name} = fixed_view({arr}, {s0}, {m}, {w0})")
                    return f"{name}[j]"
            return f"{arr}[{b(c0)}:{b(c0 + 1)}]"

        gather = self.u_mode[members[0]][0] == "gather"
        src = "ubuf" if gather else "sig"
        if what == "der" and self.dx_target != "dx":
            self.st_used.add(self.dx_target)
        last = {"out": f", {view('sig', 6)}", "der": f", {view(self.dx_target, 0)}",
                "upd": ""}[what]
        body = []
        if gather:
            body += [f"for q in range({b(8)}, {b(9)}):",
                     f"    ubuf[{b(4)} + q - {b(8)}] = sig[gidx[q]]"]
        body.append(f"{k}({t}, {view('xs', 0)}, {view('z', 2)}, "
                    f"{view(src, 4)}, {rname}({', '.join(args)}){last})")

        return [f"for j in range({len(members)}):", *("    " + s for s in body)]

    def calls(self, what: str, blocks: list[int], t: str, guard: bool) -> list[str]:
        out: list[str] = []
        run: list[int] = []
        key = None

        def flush() -> None:
            if len(run) >= MIN_GROUP:
                out.extend(self.group(what, list(run), t))
            else:
                for i in run:
                    out.extend(self.single(what, self.plan.blocks[i], t))
            run.clear()

        for i in blocks:
            bp = self.plan.blocks[i]
            kk = self._key(what, bp)
            if kk is not None and kk == key:
                run.append(i)
                continue
            flush()
            key = kk
            if kk is not None:
                run.append(i)
                continue
            lines = self.single(what, bp, t)
            out.extend(self.guarded(bp, lines) if guard else lines)
        flush()
        return out

    # --- pieces of the loop ---------------------------------------------------------------
    def discrete(self) -> list[BlockPlan]:
        """Blocks whose outputs/updates depend on the tick (discrete or constant)."""
        used = set(self.plan.order) | set(self.plan.updates)
        return [self.plan.blocks[i] for i in sorted(used)
                if self.plan.blocks[i].kind in ("discrete", "constant")]

    def due_lines(self) -> list[str]:
        out = []
        for bp in self.discrete():
            i = bp.index
            if bp.kind == "constant":
                out.append(f"d{i} = k == 0")
            else:
                out += [f"d{i} = k == nxt{i}", f"if d{i}:", f"    nxt{i} += per[{i}]"]
        return out

    def guarded(self, bp: BlockPlan, lines: list[str]) -> list[str]:
        if bp.kind in ("discrete", "constant"):
            return [f"if d{bp.index}:", *("    " + s for s in lines)]
        return lines

    def major_outputs(self) -> list[str]:
        blocks = [i for i in self.plan.order if self.plan.blocks[i].has_output]
        return self.calls("out", blocks, "t", guard=True)

    def minor_outputs(self, t: str, stage: bool = False) -> list[str]:
        return self.calls("out", self.stage_minor if stage else self.plan.minor, t,
                          guard=False)

    def _stage_minor(self) -> list[int]:
        """Continuous-rate blocks a derivative depends on (the others need no stage value).

        Outputs not read, directly or through other continuous blocks, by a derivative
        kernel cannot change the step's result and are recomputed at the next tick
        anyway, so RK stages skip them.
        """
        plan = self.plan
        owner = {}
        for bp in plan.blocks:
            for s in range(bp.y[0], bp.y[1]):
                owner[s] = bp.index
        minor = set(plan.minor)
        need: set[int] = set()
        stack = [int(s) for i in plan.derivs for s in plan.blocks[i].in_idx]
        while stack:
            b = owner.get(stack.pop())
            if b is None or b in need or b not in minor:
                continue
            need.add(b)
            stack.extend(int(s) for s in plan.blocks[b].in_idx)
        return [i for i in plan.minor if i in need]

    def derivatives(self, t: str) -> list[str]:
        return self.calls("der", self.plan.derivs, t, guard=False)

    def updates(self) -> list[str]:
        return self.calls("upd", self.plan.updates, "t", guard=True)

    def rk_step(self) -> list[str]:
        """One explicit RK step with the interpreter's arithmetic, operation for operation.

        The interpreter forms xs = x, then xs += (h·a_ij)·k_j for each j in turn, and
        x += (h·b_i)·k_i for each i in turn; the same left-to-right sums are written here
        per element. Without split passes the derivative kernels write straight into the
        stage rows st[i] (the interpreter copies dx into its stage array).
        """
        tab = self.tab
        nx = self.plan.x0.size
        if nx == 0:
            return []

        def derivs(i: int, t: str) -> list[str]:
            if self.split:
                return [f"deriv_pass({t}, xs, z, sig, dx, ubuf, gidx, recs)",
                        f"for m in range({nx}):", f"    st[{i}, m] = dx[m]"]
            self.dx_target = f"st{i}"
            try:
                return self.derivatives(t)
            finally:
                self.dx_target = "dx"

        out = derivs(0, "t")
        for i in range(1, tab.stages):
            terms = [f" + ca[{i}, {j}] * st[{j}, m]" for j in range(i) if tab.a[i, j] != 0.0]
            out += [f"for m in range({nx}):", f"    xs[m] = x[m]{''.join(terms)}"]
            out.append(f"ti = (k + cc[{i}]) * h")
            if self.split:
                out.append("stage_pass(ti, xs, z, sig, dx, ubuf, gidx, recs)")
            else:
                out += self.minor_outputs("ti", stage=True)
            out += derivs(i, "ti")
        terms = "".join(f" + cb[{i}] * st[{i}, m]" for i in range(tab.stages))
        out += [f"for m in range({nx}):", f"    x[m] = x[m]{terms}"]
        return out

    def finite_check(self) -> list[str]:
        n_sig, nx = self.plan.n_sig, self.plan.x0.size
        out = ["bad = False"]
        if n_sig:
            out += [f"for m in range({n_sig}):", "    bad |= sig[m] - sig[m] != 0.0"]
        if nx:
            out += [f"for m in range({nx}):", "    bad |= xs[m] - xs[m] != 0.0"]
        return out

    def log_lines(self) -> list[str]:
        """Copy of the logged signals into log row ``row``.

        The logged signals are data (``log_idx``): logging others does not recompile.
        Constant indices were measured no faster (W1, W2), docs/benchmarks.md.
        """
        return ["for c in range(log_idx.shape[0]):", "    logd[row, c] = sig[log_idx[c]]"]

    # --- the module ---------------------------------------------------------------------
    def stage_size(self) -> int:
        """Bytecode inlined by one minor-outputs-and-derivatives pass (split criterion)."""
        n = 0
        for lst, attr in ((self.stage_minor, "output"), (self.plan.derivs, "derivative")):
            for i in lst:
                s = code_size(getattr(self.plan.blocks[i].block, attr))
                n += s if s <= INLINE_MAX else 50
        return n

    def function(self, header: str, make_body: Callable[[], list[str]],
                 pre: list[str] | None = None,
                 prelude: list[str] | None = None) -> list[str]:
        """One generated function: its prelude, its views, then its body."""
        self.begin()
        body = make_body()
        ind = "    "
        return ["", "", "@njit(cache=CACHE, error_model='numpy', nogil=True, _nrt=False)", header,
                *(ind + s for s in prelude or []),
                *(ind + s for s in self.views()), *(ind + s for s in pre or []),
                *(ind + s for s in body)]

    #: the run loop's state and scratch arrays, which can become stack copies
    LOCAL = ("x", "xs", "z", "sig", "dx", "ubuf")

    def local_arrays(self) -> tuple[list[str], list[str]]:
        """Stack copies of the loop's arrays: (lines that make and fill them, copy-back).

        The arguments are named ``<name>_in``; the loop works on ``<name>``, a fixed-size
        array on the stack. Empty lists when the arrays are too large for the stack.
        """
        plan = self.plan
        nx = plan.x0.size
        sizes = {"x": nx, "xs": nx, "z": plan.z0.size, "sig": plan.n_sig, "dx": nx,
                 "ubuf": self.n_ubuf}
        ns = self.tab.stages
        if sum(sizes.values()) + ns * nx > LOCAL_MAX:
            return [], []
        make: list[str] = []
        back: list[str] = []
        for a in self.LOCAL:
            n = sizes[a]
            make.append(f"{a} = stack_array(0, {n})")
            if n:
                make += [f"for m in range({n}):", f"    {a}[m] = {a}_in[m]"]
                back += [f"for m in range({n}):", f"    {a}_in[m] = {a}[m]"]
        make.append(f"st = stack_array({ns}, {nx})")
        if nx:
            make += [f"for m in range({ns}):", f"    for q in range({nx}):",
                     "        st[m, q] = st_in[m, q]"]
            back += [f"for m in range({ns}):", f"    for q in range({nx}):",
                     "        st_in[m, q] = st[m, q]"]
        return make, back

    def source(self) -> str:
        plan = self.plan
        nx = plan.x0.size
        disc = self.discrete()
        self.split = self.tab.stages > 1 and self.stage_size() > SPLIT_MIN
        load_ctr = [f"nxt{bp.index} = ctr[{1 + j}]" for j, bp in enumerate(disc)]
        make_local, copy_back = self.local_arrays()
        save_ctr = ["ctr[0] = nlog"] + [f"ctr[{1 + j}] = nxt{bp.index}"
                                        for j, bp in enumerate(disc)] + copy_back
        args = "xs, z, sig, dx, ubuf, gidx, recs"
        ind = "    "
        lines = ["# generated by blocksim.backends.numba_backend; do not edit",
                 "from numba import njit"]
        lines += self.function(f"def minor_pass(t, {args}):",
                               lambda: [*self.minor_outputs("t"), "return 0"])
        lines += self.function(f"def stage_pass(t, {args}):",
                               lambda: [*self.minor_outputs("t", stage=True), "return 0"])
        lines += self.function(f"def deriv_pass(t, {args}):",
                               lambda: [*self.derivatives("t"), "return 0"])

        def chunk_body() -> list[str]:
            loop: list[str] = [
                "t = k * h",
                *([f"for m in range({nx}):", "    xs[m] = x[m]"] if nx else []),
                *self.due_lines(),
                *self.major_outputs(),
                *self.finite_check(),
                "if bad:",
                *("    " + s for s in [*save_ctr, "return 1, k, row"]),
                "if k == nlog:",
                "    nlog += log_every",
                "    logt[row] = t",
                *("    " + s for s in self.log_lines()),
                "    row += 1",
                *self.updates(),
                "if k == n:",
                *("    " + s for s in [*save_ctr, "return 0, k + 1, row"]),
                *self.rk_step(),
            ]
            return ["nlog = ctr[0]", *load_ctr, "row = 0", "for k in range(k0, k1):",
                    *(ind + s for s in loop), *save_ctr, "return 0, k1, row"]

        arrs = ("x, xs, z, sig, dx, st, ubuf" if not make_local else
                "x_in, xs_in, z_in, sig_in, dx_in, st_in, ubuf_in")
        lines += self.function(
            f"def run_chunk(k0, k1, n, h, log_every, ca, cb, cc, per, ctr, {arrs}, "
            "gidx, log_idx, logt, logd, recs):", chunk_body, prelude=make_local)

        def eval_body() -> list[str]:
            return [
                *self._due_modulo(),
                "if what == 0:  # major outputs at tick k",
                *(ind + s for s in self.major_outputs() or ["pass"]),
                "elif what == 1:  # discrete updates at tick k",
                *(ind + s for s in self.updates() or ["pass"]),
                "elif what == 3:  # outputs of the continuous-rate blocks at t",
                ind + f"minor_pass(t, {args})",
                "elif what == 4:  # derivatives at t",
                ind + f"deriv_pass(t, {args})",
                "elif what == 5:  # continuous-rate outputs, then derivatives at t",
                ind + f"minor_pass(t, {args})",
                ind + f"deriv_pass(t, {args})",
                "return 0",
            ]

        lines += self.function(
            "def evaluate(what, k, t, per, off, xs, z, sig, dx, ubuf, gidx, recs):", eval_body)

        def log_body() -> list[str]:  # variable step: log rows from the solver's states
            return [
                "for row in range(ks.shape[0]):",
                ind + "t = ks[row] * h",
                *([ind + f"for m in range({nx}):", ind * 2 + "xs[m] = states[row, m]"]
                  if nx else []),
                ind + f"minor_pass(t, {args})",
                *(ind + s for s in self.finite_check()),
                ind + "if bad:",
                ind * 2 + "return row",
                ind + "logt[row] = t",
                *(ind + s for s in self.log_lines()),
                "return -1",
            ]

        lines += self.function(
            f"def log_pass(ks, h, states, {args}, log_idx, logt, logd):", log_body)
        return "\n".join(lines) + "\n"

    def _due_modulo(self) -> list[str]:
        """Due flags of tick k from periods and offsets (no counters: any tick order)."""
        out = []
        for bp in self.discrete():
            i = bp.index
            if bp.kind == "constant":
                out.append(f"d{i} = k == 0")
            else:
                out.append(f"d{i} = k >= off[{i}] and (k - off[{i}]) % per[{i}] == 0")
        return out


_GEN_MEMO: dict[tuple, Generated] = {}


def _fingerprint(plan: Plan, method: str) -> tuple:
    """Everything the generated source depends on (so a memoised module can be reused)."""
    blocks = []
    for bp in plan.blocks:
        spec = _record_spec(bp.record)
        lens = tuple(np.asarray(v).size for v in bp.record) if spec is not None else None
        blocks.append((bp.block.output, bp.block.derivative, bp.block.update, bp.kind,
                       bp.offset, bp.x, bp.z, bp.y, tuple(bp.in_idx.tolist()),
                       bp.has_output, bp.has_derivative, bp.has_update, spec, lens))
    return (method, tuple(blocks), tuple(plan.order), tuple(plan.minor), tuple(plan.derivs),
            tuple(plan.updates), plan.n_sig, plan.x0.size)


def generate(plan: Plan, method: str) -> Generated:
    """The generated module of a plan (memoised in-process by the plan's structure)."""
    try:
        fp = _fingerprint(plan, method)
    except TypeError:  # an unhashable record field: generate every time
        return _generate(plan, method)
    if fp not in _GEN_MEMO:
        _GEN_MEMO[fp] = _generate(plan, method)
        _GEN_MEMO[fp].memoised = True  # type: ignore[attr-defined]
    return _GEN_MEMO[fp]


def _generate(plan: Plan, method: str) -> Generated:
    gen = _Gen(plan, method)
    src = gen.source()
    import numba

    files = _source_files(list(gen.kernels.values()))
    h = hashlib.sha256()
    h.update(src.encode())
    for name, fn in gen.kernels.items():
        h.update(f"{name}={fn.__module__}.{fn.__qualname__}".encode())
    for f in files:
        try:
            h.update(Path(f).read_bytes())
        except OSError:
            h.update(f.encode())
    h.update(f"{numba.__version__} {sys.version} {CODEGEN_VERSION}".encode())
    h.update(f"{INLINE_MAX} {SPLIT_MIN} {MIN_GROUP}".encode())
    for name, cls in gen.classes.items():
        h.update(f"{name}={cls.__module__}.{cls.__qualname__}".encode())
    g = Generated(src, {**gen.kernels, **gen.classes}, h.hexdigest()[:20], files)
    g.slots = gen.slots  # type: ignore[attr-defined]
    g.n_ubuf = gen.n_ubuf  # type: ignore[attr-defined]
    g.gidx = np.asarray(gen.gidx, dtype=np.int64)  # type: ignore[attr-defined]
    g.discrete = [bp.index for bp in gen.discrete()]  # type: ignore[attr-defined]
    return g


# --------------------------------------------------------------------------------------
# loading (cached on disk) and compiling
# --------------------------------------------------------------------------------------
def cache_dir() -> Path:
    root = os.environ.get("BLOCKSIM_CACHE_DIR")
    return Path(root) if root else Path.home() / ".cache" / "blocksim" / "numba"


_MODULES: dict[str, types.ModuleType] = {}
#: (id of a memoised Generated, variable-step?) whose entry point is compiled in-process;
#: memoised Generated objects live as long as the process, so their ids stay unique
_READY: set[tuple[int, bool]] = set()


def _load_module(g: Generated, cache: bool) -> types.ModuleType:
    """Import the generated module from ``<cache dir>/bs_<key>.py`` (written once)."""
    if g.key in _MODULES:
        return _MODULES[g.key]
    name = f"_blocksim_gen_{g.key}"
    text = g.source.replace("cache=CACHE", f"cache={bool(cache)}")
    path = None
    if cache:
        try:
            d = cache_dir()
            d.mkdir(parents=True, exist_ok=True)
            path = d / f"bs_{g.key}.py"
            if not path.exists() or path.read_text() != text:
                tmp = path.with_suffix(f".{os.getpid()}.tmp")
                tmp.write_text(text)
                os.replace(tmp, path)
        except OSError:
            path = None
            text = text.replace("cache=True", "cache=False")
    if path is not None:
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
    else:
        mod = types.ModuleType(name)
    for kname, fn in g.kernels.items():
        setattr(mod, kname, fn if isinstance(fn, type) else jit_tree(fn))
    mod.stack_array = stack_array_intrinsic()
    mod.fixed_view = _fixed_view()
    sys.modules[name] = mod
    if path is not None:
        spec.loader.exec_module(mod)  # type: ignore[union-attr]
    else:
        exec(compile(text, f"<blocksim generated {g.key}>", "exec"), mod.__dict__)
    _MODULES[g.key] = mod
    return mod


def _kernel_types(plan: Plan) -> None:
    """Compile each kernel alone with its argument types; raise NotCompilable naming it."""
    import numba
    from numba import typeof

    arr = numba.types.float64[::1]
    for bp in plan.blocks:
        rec_t = typeof(bp.record)
        for kind, fn, n_arr in (("output", bp.block.output if bp.has_output else None, 5),
                                ("derivative",
                                 bp.block.derivative if bp.has_derivative else None, 5),
                                ("update", bp.block.update if bp.has_update else None, 4)):
            if fn is None:
                continue
            args = [numba.types.float64, arr, arr, arr, rec_t] + ([arr] if n_arr == 5 else [])
            try:
                _probe(fn, tuple(args))
            except Exception as exc:  # numba raises many kinds
                msg = str(exc).strip().splitlines()
                short = next((s for s in msg if s.strip()), type(exc).__name__)[:300]
                raise NotCompilable(bp.name, bp.block.type_name, kind, short) from None


_PROBED: dict[Any, bool] = {}


def _probe(fn: Any, argtypes: tuple) -> None:
    """Type-check a kernel (without inlining) so an error can name its block."""
    import numba

    key = (fn, argtypes)
    if key in _PROBED:
        return
    g = dict(fn.__globals__)
    for name, helper in _helper_functions(fn).items():
        g[name] = jit_tree(helper)
    clone = types.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)
    numba.njit(error_model="numpy", _nrt=False)(clone).compile(argtypes)
    _PROBED[key] = True


def build_recs(plan: Plan, slots: list[tuple]) -> tuple:
    """The ``recs`` argument: records of single calls, stacked data of group loops."""
    out: list[Any] = []
    for slot in slots:
        if slot[0] == "rec":
            out.append(plan.blocks[slot[1]].record)
            continue
        _, members, specs, rows = slot
        out.append((rows,
                    *stack_records([plan.blocks[i].record for i in members], specs)))
    return tuple(out)


# --------------------------------------------------------------------------------------
# the compiled run
# --------------------------------------------------------------------------------------
class Compiled:
    """A plan's generated functions plus the engine-owned buffers they work on."""

    def __init__(self, plan: Plan, method: str, cache: bool = True):
        self.plan = plan
        self.method = method
        t0 = time.perf_counter()
        self.gen = generate(plan, method)
        self.module = _load_module(self.gen, cache)
        self.fn = self.module.run_chunk
        self.evaluate_fn = self.module.evaluate
        tab = TABLEAUX[method]
        h = plan.h
        self.ca = np.array([[h * tab.a[i, j] for j in range(tab.stages)]
                            for i in range(tab.stages)], dtype=np.float64)
        self.cb = np.array([h * b for b in tab.b], dtype=np.float64)
        self.cc = np.array(tab.c, dtype=np.float64)
        self.per = np.array([bp.period for bp in plan.blocks], dtype=np.int64)
        self.off = np.array([bp.offset for bp in plan.blocks], dtype=np.int64)
        self.ctr = np.array([0] + [plan.blocks[i].offset for i in self.gen.discrete],
                            dtype=np.int64)
        self.x = plan.x0.copy()
        self.xs = plan.x0.copy()
        self.z = plan.z0.copy()
        self.sig = np.zeros(plan.n_sig)
        self.dx = np.zeros_like(self.x)
        self.st = np.zeros((tab.stages, self.x.size))
        self.ubuf = np.zeros(self.gen.n_ubuf)
        self.gidx = self.gen.gidx
        self.recs = build_recs(plan, self.gen.slots)  # type: ignore[attr-defined]
        self.t_generate = time.perf_counter() - t0
        self.t_compile = 0.0
        self.compiled_now = False
        self.variable = False  # compiled for the variable-step solver (evaluate)?

    # --- compilation ----------------------------------------------------------------------
    def _args(self, k0: int, k1: int, logt: np.ndarray, logd: np.ndarray) -> tuple:
        p = self.plan
        return (k0, k1, p.n_steps, p.h, p.log_every, self.ca, self.cb, self.cc, self.per,
                self.ctr, self.x, self.xs, self.z, self.sig, self.dx, self.st, self.ubuf,
                self.gidx, p.log_idx, logt, logd, self.recs)

    def _eval_args(self, what: int, k: int, t: float) -> tuple:
        return (what, k, t, self.per, self.off, self.xs, self.z, self.sig, self.dx,
                self.ubuf, self.gidx, self.recs)

    def _log_args(self, ks: np.ndarray, states: np.ndarray, logt: np.ndarray,
                  logd: np.ndarray) -> tuple:
        return (ks, self.plan.h, states, self.xs, self.z, self.sig, self.dx, self.ubuf,
                self.gidx, self.recs, self.plan.log_idx, logt, logd)

    def compile(self, variable: bool = False) -> float:
        """Compile (or load from the disk cache) the run function; returns seconds spent.

        Variable step: ``evaluate`` (the solver's right-hand side) and ``log_pass``.
        """
        t0 = time.perf_counter()
        ready = (id(self.gen), variable)
        if ready in _READY:  # this process compiled (or loaded) it already
            self.t_compile = time.perf_counter() - t0
            return self.t_compile
        if variable:
            n_log = self.plan.log_idx.size
            self._compile_one(self.evaluate_fn, self._eval_args(0, 0, 0.0))
            self._compile_one(self.module.log_pass, self._log_args(
                np.zeros(0, np.int64), np.zeros((0, self.x.size)), np.zeros(0),
                np.zeros((0, n_log))))
        else:
            self._compile_one(self.fn, self._args(0, 0, np.zeros(0),
                                                  np.zeros((0, self.plan.log_idx.size))))
        if getattr(self.gen, "memoised", False):
            _READY.add(ready)
        self.t_compile = time.perf_counter() - t0
        return self.t_compile

    def _compile_one(self, fn: Any, args: tuple) -> None:
        global COMPILE_COUNT, LOAD_COUNT
        from numba import typeof

        sig = tuple(typeof(a) for a in args)
        with _lock:
            before = len(fn.signatures)
            hits = sum(fn.stats.cache_hits.values())
            if sig not in [tuple(s) for s in fn.signatures]:
                try:
                    fn.compile(sig)
                except Exception as exc:
                    _kernel_types(self.plan)  # names the offending block if it is one
                    raise CompileFailed(f"numba could not compile this diagram's loop "
                                        f"(please report it): {str(exc).strip()[:2000]}"
                                        ) from exc
            if len(fn.signatures) > before:
                # a compile happened unless it came from the disk cache
                if sum(fn.stats.cache_hits.values()) == hits:
                    COMPILE_COUNT += 1
                    self.compiled_now = True
                else:
                    LOAD_COUNT += 1

    # --- running ----------------------------------------------------------------------
    def reset(self) -> None:
        plan = self.plan
        self.x[:] = plan.x0
        self.xs[:] = plan.x0
        self.z[:] = plan.z0
        self.sig[:] = 0.0
        self.dx[:] = 0.0
        self.st[:] = 0.0
        self.ubuf[:] = 0.0
        self.ctr[:] = [0] + [plan.blocks[i].offset for i in self.gen.discrete]

    def run_chunk(self, k0: int, k1: int, logt: np.ndarray, logd: np.ndarray
                  ) -> tuple[int, int, int]:
        status, k, rows = self.fn(*self._args(k0, k1, logt, logd))
        return int(status), int(k), int(rows)

    def interpreter(self) -> CompiledInterpreter:
        return CompiledInterpreter(self)

    def fail(self, k: int, t: float | None = None) -> SimulationError:
        """The python backend's message for the first non-finite value at tick k."""
        from .python import Interpreter

        it = Interpreter(self.plan)
        it.sig[:] = self.sig
        it.xs[:] = self.xs
        t = k * self.plan.h if t is None else t
        try:
            it.check_finite(t)
        except SimulationError as exc:
            return exc
        return SimulationError(f"non-finite value at t = {t:.9g} s", t)


class CompiledInterpreter:
    """The :class:`~blocksim.backends.python.Interpreter` interface over compiled pieces.

    Used by the variable-step solver: scipy calls the right-hand side, which evaluates
    the continuous-rate outputs and the derivatives in two compiled calls.
    """

    def __init__(self, c: Compiled):
        self.c = c
        self.plan = c.plan
        self.x, self.xs, self.z, self.sig, self.dx = c.x, c.xs, c.z, c.sig, c.dx
        self.current: str | None = None
        self._ev = c.evaluate_fn

    def _call(self, what: int, k: int, t: float) -> None:
        c = self.c
        self._ev(what, k, t, c.per, c.off, c.xs, c.z, c.sig, c.dx, c.ubuf, c.gidx, c.recs)

    def outputs(self, k: int, t: float, major: bool) -> None:
        self._call(0 if major else 3, k, t)

    def derivatives(self, t: float) -> np.ndarray:
        self._call(4, 0, t)
        return self.dx

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        self.xs[:] = x
        self._call(5, 0, t)
        return self.dx.copy()

    def log_states(self, ks: list[int], states: np.ndarray, rec: Any) -> None:
        """Compute and log the rows of a segment in one compiled call."""
        n = len(ks)
        rec.reserve(n)
        a = rec.count
        c = self.c
        bad = c.module.log_pass(*c._log_args(np.asarray(ks, dtype=np.int64),
                                             np.ascontiguousarray(states),
                                             rec.time[a:a + n], rec.data[a:a + n]))
        if bad >= 0:
            rec.count += int(bad)
            raise c.fail(int(ks[bad]))
        rec.count += n

    def updates(self, k: int, t: float) -> None:
        self._call(1, k, t)

    def check_finite(self, t: float) -> None:
        if np.isfinite(self.sig).all() and np.isfinite(self.xs).all():
            return
        raise self.c.fail(int(round(t / self.plan.h)), t)

    def state(self) -> dict[str, Any]:
        return {"x": self.x.copy(), "z": self.z.copy()}


# --------------------------------------------------------------------------------------
# fixed-step driver
# --------------------------------------------------------------------------------------
Progress = Callable[[int], None]

#: bytes of log rows kept in memory per chunk when streaming (configurable per run)
DEFAULT_CHUNK_BUDGET = 64 * 2**20


class Sink:
    """Receives the log rows of each chunk."""

    def write(self, t: np.ndarray, d: np.ndarray) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def direct(self, rows: int) -> tuple[np.ndarray, np.ndarray] | None:
        """Buffers with room for ``rows`` rows that the loop may fill in place, or None."""
        return None

    def advance(self, rows: int) -> None:  # pragma: no cover - only with direct()
        """``rows`` rows were written in place into the buffers of :meth:`direct`."""
        raise NotImplementedError


class RecorderSink(Sink):
    """Copies chunks into an engine :class:`~blocksim.recorder.Recorder`."""

    def __init__(self, rec: Any):
        self.rec = rec

    def write(self, t: np.ndarray, d: np.ndarray) -> None:
        rec = self.rec
        n = t.shape[0]
        rec.reserve(n)
        rec.time[rec.count:rec.count + n] = t
        rec.data[rec.count:rec.count + n] = d
        rec.count += n

    def direct(self, rows: int) -> tuple[np.ndarray, np.ndarray] | None:
        """The recorder's own rows from ``count`` on when they have room (no copy)."""
        rec = self.rec
        if (rec.count + rows > rec.time.shape[0] or not rec.data.flags.c_contiguous
                or not rec.time.flags.c_contiguous):
            return None
        return rec.time[rec.count:], rec.data[rec.count:]

    def advance(self, rows: int) -> None:
        self.rec.count += rows


def run_fixed_numba(c: Compiled, sink: Sink, progress: Progress | None = None,
                    chunk_budget: int = DEFAULT_CHUNK_BUDGET,
                    chunk_ticks: int | None = None) -> int:
    """Run the whole plan through the compiled loop in chunks (state carried in ``c``).

    A chunk's log rows fit ``chunk_budget`` bytes. Chunks grow until one takes about
    0.2 s of wall time (few calls for short runs, Ctrl-C and progress stay responsive for
    long ones); with ``progress`` a chunk is at most 1 % of the run. Returns the number of
    chunks.
    """
    plan = c.plan
    n = plan.n_steps
    every = plan.log_every
    row_bytes = 8 * (1 + plan.log_idx.size)
    max_ticks = max(1, chunk_budget // row_bytes) * every
    if progress is not None:
        max_ticks = min(max_ticks, max(every, (n + 1) // 100 + 1))
    max_ticks = min(max_ticks, n + 1)
    step = min(max_ticks, chunk_ticks or 20000)
    rows_max = max_ticks // every + 2
    bufs: tuple[np.ndarray, np.ndarray] | None = None
    k = 0
    chunks = 0
    while k <= n:
        k1 = min(n + 1, k + step)
        nlog = int(c.ctr[0])  # the next log tick: rows of this chunk, exactly
        direct = sink.direct(0 if nlog >= k1 else (k1 - 1 - nlog) // every + 1)
        if direct is None and bufs is None:
            bufs = (np.zeros(rows_max), np.zeros((rows_max, plan.log_idx.size)))
        logt, logd = direct or bufs  # type: ignore[misc]
        t0 = time.perf_counter()
        status, k_done, rows = c.run_chunk(k, k1, logt, logd)
        dt = time.perf_counter() - t0
        chunks += 1
        if rows and direct is not None:
            sink.advance(rows)
        elif rows:
            sink.write(logt[:rows], logd[:rows])
        if status:
            raise c.fail(k_done)
        k = k_done
        if progress is not None:
            progress(min(k, n))
        if chunk_ticks is None and dt < 0.1:
            step = int(min(max_ticks, step * 4))
    return chunks


def check_compilable(plan: Plan) -> NotCompilable | None:
    """None if every kernel of the plan compiles, else the first failure (naming the block)."""
    try:
        _kernel_types(plan)
    except NotCompilable as exc:
        return exc
    return None


def prepare(plan: Plan, method: str, cache: bool = True, variable: bool = False) -> Compiled:
    """Generate, load and compile (or load from the disk cache) a plan's compiled run."""
    c = Compiled(plan, method if method in TABLEAUX else "euler", cache=cache)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=_numba_warning())
        c.compile(variable=variable)
    c.variable = variable
    return c


def _numba_warning() -> type[Warning]:
    from numba.core.errors import NumbaWarning

    return NumbaWarning


def select(plan: Plan, method: str, fixed_step: bool, backend: str
           ) -> tuple[Compiled | None, str]:
    """The compiled run for ``backend`` "numba" or "auto" (None: use python), and a note.

    "numba" raises when a block's kernel does not compile; "auto" falls back to the
    python backend, warning with the block's name.
    """
    from ..errors import BlocksimError

    try:
        idle = plan.idle_compiled.pop()  # atomic: two threads never get the same one
    except IndexError:
        idle = None
    if idle is not None and idle.variable == (not fixed_step):
        idle.reset()
        idle.t_compile = 0.0
        return idle, ""
    try:
        return prepare(plan, method, variable=not fixed_step), ""
    except NotCompilable as exc:
        if backend == "numba":
            raise BlocksimError(f"--backend numba: {exc}") from None
        note = f"running on the python backend: {exc}"
    except CompileFailed as exc:
        if backend == "numba":
            raise BlocksimError(f"--backend numba: {exc}") from None
        note = f"running on the python backend: {exc}"
    warnings.warn(note, stacklevel=3)
    return None, note
