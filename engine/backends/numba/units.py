"""Units: one block kernel in one role, compiled on its own with a pointer interface.

A unit is the kernel of a block type in one role (output, derivative or update) for one
record type and one set of port widths, compiled once and reused by every diagram that
has such a block (from the disk cache in later processes). Its interface is the same
for every kernel::

    unit(t, x, z, u, y, p)   t: float64; x, z, u, y: float64*; p: the record's address

``x``/``z`` point at the block's continuous/discrete state, ``u`` at its (gathered)
input, ``y`` at its outputs (the derivative's target for a derivative unit; unused for
an update), ``p`` at its record (packed by :mod:`.records`). Inside, the unit makes
views of constant shape and calls the kernel, which numba inlines into it.

The loop code of a diagram (:mod:`.codegen`) calls units: a small unit is linked into
the loop and inlined there by LLVM (so a chain of gains runs as fast as hand-written
code); a large one is called through its address, so its machine code is compiled once
per kernel, not once per diagram.
"""

from __future__ import annotations

import enum
import functools
import hashlib
import sys
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .cache import DiskCache
from .jit import INLINE_MAX, Jit, clone, code_size, source_files
from .records import loader

#: bump when the generated unit code changes shape (part of every unit's key)
UNIT_VERSION = 4

#: units whose kernel (with its helpers) has at most this many bytes of bytecode are
#: linked into the loop and inlined by LLVM; larger ones are called through their address
LINK_MAX = 700

#: kernels larger than this many bytes of bytecode (with their helpers) are inlined into
#: their unit by LLVM rather than by numba (:func:`compile_unit`). Measured on thesis case
#: 1's units (CPU s, numba's inlining → LLVM's): control.torque_to_current 4094 B
#: 2.32 → 1.47, electrical.inverter_average 2534 B 0.39 → 0.27; every kernel below
#: 2500 B compiled faster inlined by numba (e.g. electrical.pmsm_flux_map 2348 B 0.20 →
#: 0.32, math.gain 254 B 0.09 → 0.14)
IR_INLINE_MAX = 2500

#: a fixed-step run of at least this many base steps links every unit into its loop
#: (unless the loop is in table mode or its call sites would inline more than
#: LINK_ALL_BYTES): once per diagram LLVM optimises the whole loop (thesis case 1: about
#: +30 % compile time), and every step then runs 10-35 % faster (vehicle WLTC runs;
#: docs/benchmarks.md)
LINK_ALL_STEPS = 100_000

#: bytecode of all call sites linked into one long run's loop at most (bounds LLVM's time)
LINK_ALL_BYTES = 400_000


class Role(enum.Enum):
    """Which kernel of a block a unit runs."""

    OUTPUT = "output"
    DERIVATIVE = "derivative"
    UPDATE = "update"


@dataclass(frozen=True)
class UnitSpec:
    """What a unit's machine code depends on (its key covers exactly this)."""

    kernel: types.FunctionType
    role: Role
    record: Any  # numba type of the record (arrays read-only)
    arrays: tuple  # (shape, inline offset) of the record's arrays (records.arrays)
    nx: int
    nz: int
    nu: int
    ny: int  # outputs (output), states (derivative), 0 (update)

    @property
    def linked(self) -> bool:
        """Linked into the loop (small kernels) rather than called through its address."""
        return code_size(self.kernel) <= LINK_MAX

    @property
    def label(self) -> str:
        return f"{self.kernel.__module__}.{self.kernel.__qualname__} ({self.role.value})"

    def source(self) -> str:
        call = f"view(x, {self.nx}), view(z, {self.nz}), view(u, {self.nu}), load(p)"
        if self.role is not Role.UPDATE:
            call += f", view(y, {self.ny})"
        return ("def unit(t, x, z, u, y, p):\n"
                f"    kernel(t, {call})\n")

    def key(self) -> str:
        """Content hash: the unit's code, the kernel's source files, the record type."""
        import numba

        h = hashlib.sha256()
        h.update(self.source().encode())
        h.update(f"{self.label}|{self.record}|{self.arrays}".encode())
        h.update(_record_classes(self.record).encode())
        for f in source_files([self.kernel]):
            try:
                h.update(Path(f).read_bytes())
            except OSError:
                h.update(f.encode())
        h.update(f"{numba.__version__} {sys.version} {UNIT_VERSION} {INLINE_MAX}".encode())
        h.update(_own_source_hash().encode())
        return h.hexdigest()[:24]


@functools.cache
def _own_source_hash() -> str:
    """Hash of the modules that shape a unit's machine code (how records are laid out and
    loaded, how units are wrapped and jitted): a change there is a new key for every unit,
    so a cache folder shared between versions never hands out stale code."""
    from . import intrinsics, jit, records

    h = hashlib.sha256()
    for mod in (intrinsics, jit, records, sys.modules[__name__]):
        h.update(Path(mod.__file__ or "").read_bytes())
    return h.hexdigest()


def link_all(sites: dict[int, int], specs: list[UnitSpec], steps: int) -> bool:
    """Link every unit into the loop of a run of ``steps`` base steps? ``sites``: call
    sites per unit index in the generated code."""
    if steps < LINK_ALL_STEPS:
        return False
    return sum(n * code_size(specs[i].kernel) for i, n in sites.items()) <= LINK_ALL_BYTES


def _record_classes(ty: Any) -> str:
    """Module and name of every record class in a record type (they are part of it)."""
    out = []
    stack = [ty]
    while stack:
        t = stack.pop()
        cls = getattr(t, "instance_class", None)
        if cls is not None:
            out.append(f"{cls.__module__}.{cls.__qualname__}")
        stack.extend(getattr(t, "types", ()))
    return ",".join(out)


def signature() -> tuple:
    """The argument types of every unit."""
    from numba.core import types as nt

    ptr = nt.CPointer(nt.float64)
    return (nt.float64, ptr, ptr, ptr, ptr, nt.voidptr)


def compile_unit(spec: UnitSpec, key: str, jit: Jit, view: Any) -> Any:
    """Compile a unit; returns numba's compile result (its library and function name).

    The unit makes the views and loads the record, then calls the kernel, which is
    inlined into it: by numba (its IR copied into the unit's) for kernels up to
    :data:`IR_INLINE_MAX` bytes of bytecode; a larger kernel is compiled on its own for
    the unit's argument types and marked ``alwaysinline`` in the module the unit links,
    so that LLVM inlines it (the same machine code: numba's copy of a kernel's IR takes
    time quadratic in its size). The unit's module is named by its key, so its symbol is
    unique among the units of every process (units from the disk cache are loaded side
    by side).
    """
    import numba
    from numba.core import types as nt

    by_llvm = code_size(spec.kernel) > IR_INLINE_MAX
    kernel = numba.njit(**jit.options(inline=not by_llvm))(
        clone(spec.kernel, jit.helpers(spec.kernel)))
    if by_llvm:
        arr = nt.Array(nt.float64, 1, "C")
        ksig = (nt.float64, arr, arr, arr, spec.record) + (
            (arr,) if spec.role is not Role.UPDATE else ())
        kernel.compile(ksig)
        kres = kernel.overloads[ksig]
        shared = kres.library._get_module_for_linking()
        shared.get_function(kres.fndesc.llvm_func_name).add_function_attribute("alwaysinline")
    ns: dict[str, Any] = {"__name__": f"blocksim_unit_{key}", "kernel": kernel, "view": view,
                          "load": loader(spec.record, spec.arrays)}
    exec(compile(spec.source(), f"<blocksim unit {spec.label}>", "exec"), ns)
    dispatcher = numba.njit(**jit.options(inline=False))(ns["unit"])
    sig = signature()
    dispatcher.compile(sig)
    return dispatcher.overloads[sig]


def compile_and_store(spec: UnitSpec, key: str, jit: Jit, view: Any, disk: DiskCache
                      ) -> tuple[Any, str]:
    """Compile a unit and store it in the disk cache (a failure is remembered there);
    returns its library and function name."""
    try:
        cres = compile_unit(spec, key, jit, view)
    except Exception as exc:
        disk.remember_failure(key, short_message(exc))
        raise
    lib, name = cres.library, cres.fndesc.llvm_func_name
    if not getattr(lib, "has_dynamic_globals", False):
        disk.store("units", key, (lib.serialize_using_object_code(), name))
    return lib, name


def short_message(exc: BaseException) -> str:
    """The first line of an exception's message (numba's are long)."""
    msg = str(exc).strip().splitlines()
    return next((s for s in msg if s.strip()), type(exc).__name__)[:300]
