"""Compiling a plan: its units and its loop, each from memory, the disk cache or numba/LLVM.

:class:`Compiler` owns every cache of the compiled backend (compiled units and loops of
this process, hashes of source files, failures) and counts what it compiled and loaded.
One instance serves a process (:func:`get_compiler`); tests may make their own.

What is compiled when:

- a **unit** (one kernel in one role for one record type and port widths,
  :mod:`.units`) the first time any diagram needs it; then it is loaded from the disk
  cache by every later diagram and process;
- a diagram's **loop** (:mod:`.codegen`) the first time this structure runs: only the
  loop code and the small units linked into it are optimised then, so a new diagram of
  known block types compiles in a fraction of a second.

A unit or loop that fails to compile is remembered on disk (``failed/<key>.txt``) and
the failure is reported again at once instead of being retried on every run.
"""

from __future__ import annotations

import hashlib
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...plan import Plan
from ...solvers import Tableau
from . import codegen, parallel
from .cache import DiskCache
from .intrinsics import make_view
from .jit import Jit
from .program import Program, RecordError, program
from .units import UnitSpec, compile_and_store, link_all, short_message


class NotCompilable(Exception):
    """A block's kernel cannot be compiled by numba; ``block`` names it."""

    def __init__(self, block: str, type_name: str, kernel: str, reason: str,
                 remembered: Path | None = None):
        self.block, self.type_name, self.kernel, self.reason = block, type_name, kernel, reason
        again = (f" (remembered from an earlier run: delete {remembered} to retry)"
                 if remembered else "")
        what = ("its parameter record cannot be laid out for" if kernel == "record" else
                f"its {kernel} kernel does not compile with")
        super().__init__(f"block '{block}' ({type_name}): {what} numba: {reason}{again}")


class CompileFailed(Exception):
    """The loop did not compile although every kernel does (a backend bug)."""


@dataclass
class Stats:
    """What this process compiled and loaded (tests count compilations with it)."""

    units_compiled: int = 0
    units_loaded: int = 0
    loops_compiled: int = 0
    loops_loaded: int = 0
    compile_s: float = 0.0

    @property
    def loops(self) -> int:
        return self.loops_compiled + self.loops_loaded


@dataclass
class CompiledUnit:
    library: Any
    name: str  # the function's symbol
    address: int


@dataclass
class CompiledLoop:
    """A diagram's compiled loop and what the runtime needs to drive it."""

    key: str
    library: Any
    entries: dict[str, int]  # entry point → address
    units: list[int]  # addresses of the units called by address, by UNITS slot
    sites: list[tuple[int, Any]]  # call site → (block index, role)
    groups: list[int]  # the GROUPS table
    program: Program
    compile_s: float = 0.0
    compiled_now: bool = False


#: a compile notification: ("start", label) before anything is compiled, ("done", label)
#: after, with the seconds spent
Notify = Callable[[str, float], None]


class Compiler:
    """Compiles units and loops (or loads them from the disk cache); owns their caches."""

    def __init__(self, disk: DiskCache | None = None):
        self.disk = disk or DiskCache()
        self.jit = Jit(python_callable=False)
        self.view = make_view()
        self.stats = Stats()
        self._units: dict[str, CompiledUnit] = {}
        self._loops: dict[str, CompiledLoop] = {}
        self._file_hashes: dict[tuple[str, float], str] = {}
        self._keys: dict[UnitSpec, str] = {}
        self._lock = threading.RLock()

    # --- keys ---------------------------------------------------------------------------
    def unit_key(self, spec: UnitSpec) -> str:
        if spec not in self._keys:
            self._keys[spec] = spec.key()
        return self._keys[spec]

    @staticmethod
    def target() -> str:
        """The CPU the machine code is for (part of every key)."""
        from numba.core.registry import cpu_target

        return repr(cpu_target.target_context.codegen().magic_tuple())

    # --- units --------------------------------------------------------------------------
    def unit(self, prog: Program, index: int) -> CompiledUnit:
        spec = prog.units[index]
        key = self.unit_key(spec) + self._target_key()
        if key in self._units:
            return self._units[key]
        state = self.disk.load("units", key)
        if state is not None:
            lib_state, name = state
            lib = self._codegen().unserialize_library(lib_state)
            self.stats.units_loaded += 1
        else:
            reason = self.disk.failure(key)
            if reason is not None:
                raise self._not_compilable(prog, index, reason, self.disk.failure_path(key))
            try:
                lib, name = self.compile_unit(spec, key)
            except Exception as exc:  # numba raises many kinds
                raise self._not_compilable(prog, index, short_message(exc)) from None
        unit = CompiledUnit(lib, name, lib.get_pointer_to_function(name))
        self._units[key] = unit
        return unit

    def compile_unit(self, spec: UnitSpec, key: str) -> tuple[Any, str]:
        """Compile a unit and store it in the disk cache (a failure is remembered there)."""
        lib, name = compile_and_store(spec, key, self.jit, self.view, self.disk)
        self.stats.units_compiled += 1
        return lib, name

    def units_of(self, prog: Program, needed: list[int], first: list[int] | None = None,
                 then: Callable[[dict[int, CompiledUnit]], Any] | None = None
                 ) -> tuple[dict[int, CompiledUnit], Any]:
        """The units ``needed``, and what ``then`` returned. When there are enough to
        compile, a helper process compiles some of them at once (on a machine with 2
        cores), each process taking the next unit of one list, largest first
        (:mod:`.parallel`). This process gets the units ``first`` itself, before the
        others, and calls ``then`` with them (the loop, which needs only its linked
        units, compiles there while the helper goes on with the large ones)."""
        mine = set(first or ())
        todo = [i for i in needed if self._unit_key(prog, i) not in self._units
                and not self.disk.has("units", self._unit_key(prog, i))
                and self.disk.failure(self._unit_key(prog, i)) is None]
        todo, shared = parallel.order(prog, [i for i in todo if i not in mine])
        if shared and not self.disk.writable():  # its units could not reach this process
            shared = []
        helper = parallel.start(self.disk, [(self._unit_key(prog, i), prog.units[i])
                                            for i in shared]) if shared else None
        out: dict[int, CompiledUnit] = {}
        theirs_allowed = set(shared)
        theirs: list[str] = []
        result = None
        try:
            out.update({i: self.unit(prog, i) for i in first or ()})
            if then is not None:
                result = then(out)
            for i in todo:
                key = self._unit_key(prog, i)
                if helper is None or i not in theirs_allowed or helper.claim(key):
                    out[i] = self.unit(prog, i)
                else:
                    theirs.append(key)
        finally:
            if helper is not None:
                helper.wait_for(self.disk, theirs)
        out.update({i: self.unit(prog, i) for i in needed if i not in out})
        return out, result

    def _unit_key(self, prog: Program, index: int) -> str:
        return self.unit_key(prog.units[index]) + self._target_key()

    def _not_compilable(self, prog: Program, index: int, reason: str,
                        remembered: Path | None = None) -> NotCompilable:
        spec = prog.units[index]
        block = next(prog.plan.blocks[b] for (b, role), u in prog.unit_of.items()
                     if u == index)
        return NotCompilable(block.name, block.block.type_name, spec.role.value, reason,
                             remembered)

    # --- loops --------------------------------------------------------------------------
    def loop(self, plan: Plan, tab: Tableau | None, notify: Notify | None = None
             ) -> CompiledLoop:
        """The compiled loop of ``plan``: the fixed-step loop of the RK method ``tab``, or
        (``tab`` None) the pieces a variable-step solver drives."""
        with self._lock:
            return self._loop(plan, tab, notify)

    def _loop(self, plan: Plan, tab: Tableau | None, notify: Notify | None) -> CompiledLoop:
        from numba.core.compiler_lock import global_compiler_lock

        t0 = time.perf_counter()
        variable = tab is None
        try:
            prog = program(plan)
        except RecordError as exc:
            raise NotCompilable(exc.block, exc.type_name, "record", exc.reason) from None
        keys = [self.unit_key(u) + self._target_key() for u in prog.units]
        table = codegen.table_mode(prog)  # large: every unit called through its address
        every = not table and not variable and link_all(prog.sites(), prog.units,
                                                          plan.n_steps)
        linked = [(u.linked or every) and not table for u in prog.units]
        slots: dict[int, int] = {}
        for i, is_linked in enumerate(linked):
            if not is_linked:
                slots[i] = len(slots)
        key = self._loop_key(prog, tab, keys, linked)
        if key in self._loops:
            cached = self._loops[key]
            return CompiledLoop(key, cached.library, cached.entries, cached.units, cached.sites,
                                cached.groups, prog, time.perf_counter() - t0, False)
        with global_compiler_lock:
            state = self.disk.load("loops", key)
            # every unit, also those linked into a cached loop: its object code may refer
            # to symbols of their libraries (without them, the cached loop of 60 s of
            # examples/cycle_energy_udds_detailed.yaml segfaulted in a new process)
            needed = list(range(len(prog.units)))
            compiling = state is None or any(
                keys[i] not in self._units and not self.disk.has("units", keys[i])
                for i in needed)
            if compiling and notify is not None:
                notify("start", 0.0)
            try:
                if state is not None:
                    units, _ = self.units_of(prog, needed)
                    lib_state, sites, groups = state
                    lib = self._codegen().unserialize_library(lib_state)
                    self.stats.loops_loaded += 1
                    compiled_now = False
                else:
                    gen = codegen.Codegen(prog, tab, keys, linked, slots)
                    text = gen.text(variable)
                    sites, groups = gen.sites, gen.groups

                    def compile_loop(got: dict[int, CompiledUnit]) -> Any:
                        return self._compile_loop(key, text, got, linked, keys)

                    # the loop needs its linked units only: with some called, it compiles
                    # right after them, while the helper compiles the large ones
                    first = [i for i in needed if linked[i]] if not all(linked) else None
                    units, lib = self.units_of(prog, needed, first,
                                               compile_loop if first is not None else None)
                    if first is None:
                        lib = compile_loop(units)
                    if not getattr(lib, "has_dynamic_globals", False):
                        self.disk.store("loops", key,
                                        (lib.serialize_using_object_code(), sites, groups))
                    self.stats.loops_compiled += 1
                    compiled_now = True
            finally:
                if compiling and notify is not None:
                    notify("done", time.perf_counter() - t0)
            names = codegen.VARIABLE_ENTRIES if variable else codegen.FIXED_ENTRIES
            entries = {n: lib.get_pointer_to_function(n) for n in names}
        addresses = [units[i].address for i in sorted(slots, key=slots.__getitem__)]
        loop = CompiledLoop(key, lib, entries, addresses, sites, groups, prog,
                            time.perf_counter() - t0, compiled_now)
        if compiled_now:
            self.stats.compile_s += loop.compile_s
        self._loops[key] = loop
        return loop

    def _compile_loop(self, key: str, text: str, units: dict[int, CompiledUnit],
                      linked: list[bool], keys: list[str]) -> Any:
        """Parse the loop's IR, link its small units in, optimise and emit machine code."""
        import llvmlite.binding as llvm

        reason = self.disk.failure(key)
        if reason is not None:
            raise CompileFailed(f"{reason} (remembered from an earlier run: delete "
                                f"{self.disk.failure_path(key)} to retry)")
        try:
            for i, is_linked in enumerate(linked):
                if is_linked:
                    text = text.replace(f'"{codegen.placeholder(keys[i])}"',
                                        f'"{units[i].name}"')
            mod = llvm.parse_assembly(text)
            for i, is_linked in enumerate(linked):
                if is_linked:
                    unit_mod = units[i].library._get_module_for_linking().clone()
                    for fn in unit_mod.functions:
                        if fn.name == units[i].name:
                            fn.add_function_attribute("alwaysinline")
                    mod.link_in(unit_mod)
            entries = set(codegen.FIXED_ENTRIES + codegen.VARIABLE_ENTRIES)
            # the loop's own entries stay visible, nothing else; what was linked in is
            # renamed for this loop: with the names of the units' functions and helpers
            # kept, a unit compiled after a loop that linked the same helper called a
            # wrong address (cycle_energy_udds_detailed linked whole, then a coupling)
            for fn in mod.functions:
                if not fn.is_declaration and fn.name not in entries:
                    fn.linkage = llvm.Linkage.internal
                    fn.name = f"{fn.name}.{key}"
            for gv in mod.global_variables:
                if not gv.is_declaration:
                    gv.linkage = llvm.Linkage.internal
                    gv.name = f"{gv.name}.{key}"
            mod.verify()
            lib = self._codegen().create_library(f"blocksim_loop_{key}")
            lib.enable_object_caching()
            lib.add_llvm_module(mod)
            lib.finalize()
        except Exception as exc:
            msg = f"the compiled loop did not build: {type(exc).__name__}: {str(exc)[:1500]}"
            self.disk.remember_failure(key, msg)
            raise CompileFailed(f"numba/LLVM could not compile this diagram's loop (please "
                                f"report it): {msg}") from exc
        return lib

    def _loop_key(self, prog: Program, tab: Tableau | None, unit_keys: list[str],
                  linked: list[bool]) -> str:
        """Content key of a loop: the program's structure, the RK method's shape, the
        units, the code generator (its source and settings), numba, Python, the CPU."""
        import numba

        method = None if tab is None else (tab.name, tab.stages, tuple(
            (i, j) for i in range(tab.stages) for j in range(i) if tab.a[i, j] != 0.0))
        h = hashlib.sha256(repr((prog.fingerprint(), method, unit_keys, linked)).encode())
        h.update(self._codegen_source().encode())
        h.update(f"{numba.__version__} {sys.version} {codegen.CODEGEN_VERSION}".encode())
        h.update(repr(codegen.settings()).encode())
        h.update(self._target_key().encode())
        return h.hexdigest()[:24]

    _codegen_hash: str | None = None

    def _codegen_source(self) -> str:
        """Hash of the code generator's own source files and of this module (which links
        and renames the loop's code): a change there is a new key."""
        if self._codegen_hash is None:
            from . import program as program_module

            h = hashlib.sha256()
            for mod in (codegen, program_module, sys.modules[__name__]):
                h.update(Path(mod.__file__ or "").read_bytes())
            self._codegen_hash = h.hexdigest()
        return self._codegen_hash

    _target: str | None = None

    def _target_key(self) -> str:
        if self._target is None:
            self._target = hashlib.sha256(self.target().encode()).hexdigest()[:8]
        return self._target

    @staticmethod
    def _codegen() -> Any:
        from numba.core.registry import cpu_target

        return cpu_target.target_context.codegen()


_COMPILER: list[Compiler] = []


def get_compiler() -> Compiler:
    """The compiler of this process (made on first use)."""
    if not _COMPILER:
        _COMPILER.append(Compiler())
    return _COMPILER[0]
