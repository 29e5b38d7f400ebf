"""The compiled backend: a diagram's loop in machine code, its kernels compiled once.

One job per module:

- :mod:`.jit` — kernels and their helpers → numba dispatchers;
- :mod:`.records` — parameter records: numba types, memory layout, packing, loading;
- :mod:`.intrinsics` — LLVM-level helpers used inside units;
- :mod:`.units` — one kernel in one role, compiled on its own with a pointer interface;
- :mod:`.program` — what a plan's loop consists of (units, inputs, records, call runs);
- :mod:`.codegen` — a program → the loop's LLVM IR (fixed step, or variable-step pieces);
- :mod:`.cache` — the disk cache (content-keyed entries, remembered failures);
- :mod:`.compiler` — units and loops from memory, disk or numba/LLVM; owns the caches;
- :mod:`.runtime` — the compiled runner: buffers and entry points behind the runner
  contract.

:func:`prepare` makes the compiled runner of a plan (compiling what is not cached);
:func:`select` is the backend choice of ``--backend auto|numba``.
"""

from __future__ import annotations

import importlib
import warnings
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ...plan import Plan
    from .compiler import CompileFailed, Compiler, NotCompilable, Notify, get_compiler
    from .jit import jit_tree
    from .runtime import CompiledRunner

__all__ = ["CompileFailed", "CompiledRunner", "Compiler", "NotCompilable", "get_compiler",
           "jit_tree", "prepare", "select"]

#: names imported on first use (the compile helper process imports this package but
#: needs none of the planning machinery behind them)
_LAZY = {"CompileFailed": "compiler", "Compiler": "compiler", "NotCompilable": "compiler",
         "get_compiler": "compiler", "jit_tree": "jit", "CompiledRunner": "runtime"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def prepare(plan: Plan, method: str, notify: Notify | None = None) -> CompiledRunner:
    """The compiled runner of ``plan`` for solver ``method`` (compiled or loaded)."""
    from numba.core.errors import NumbaWarning

    from ...solvers import SOLVERS
    from .compiler import get_compiler
    from .runtime import CompiledRunner

    tab = SOLVERS[method].tableau
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=NumbaWarning)
        loop = get_compiler().loop(plan, tab, notify)
    return CompiledRunner(plan, loop, tab)


def select(plan: Plan, method: str, backend: str, notify: Notify | None = None
           ) -> tuple[CompiledRunner | None, str, bool]:
    """The compiled runner for ``backend`` "numba" or "auto" (None: use python), a note,
    and whether the runner is one this plan used before (reset, nothing prepared).

    "numba" raises when a block's kernel does not compile; "auto" falls back to the
    python backend, warning with the block's name.
    """
    from ...errors import BlocksimError
    from ...solvers import SOLVERS
    from .compiler import CompileFailed, NotCompilable

    variable = not SOLVERS[method].fixed_step
    runner: Any = None
    try:
        runner = plan.runners.pop()  # atomic: two threads never get the same one
    except IndexError:
        pass
    if runner is not None and runner.variable == variable:
        runner.reset()
        return runner, "", True
    try:
        return prepare(plan, method, notify), "", False
    except (NotCompilable, CompileFailed) as exc:
        if backend == "numba":
            raise BlocksimError(f"--backend numba: {exc}") from None
        note = f"running on the python backend: {exc}"
    warnings.warn(note, stacklevel=3)
    return None, note, False
