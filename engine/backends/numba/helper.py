"""The helper process of :mod:`.parallel`: compiles units into the disk cache.

Warms numba up, then reads from standard input ``(cache folder, sys.path, claims
folder)`` and ``[(unit key, unit spec), ...]``, pickled one after the other (nothing:
it ends); for each unit in turn that it can claim (:func:`.parallel.claim`: the process
that started it takes units from the same list), compiles it and stores it in the cache
(a failure is remembered there, where the other process finds and reports it); exits at
the end of the list, or when the claims folder is gone.
"""

from __future__ import annotations

import io
import pickle
import select
import sys
from pathlib import Path

#: seconds a helper started ahead waits for its list before it ends
WAIT_S = 120.0


def main() -> None:
    from .cache import DiskCache
    from .intrinsics import make_view
    from .jit import Jit
    from .parallel import claim
    from .units import compile_and_store

    _warm_up()
    ready, _, _ = select.select([sys.stdin], [], [], WAIT_S)
    data = sys.stdin.buffer.read() if ready else b""
    if not data:  # started ahead, and nothing to compile after all (or not in time)
        return
    stream = io.BytesIO(data)
    root, path, claims = pickle.load(stream)
    sys.path[:] = path
    jobs = pickle.load(stream)  # imports the kernels' modules, found on that path

    disk = DiskCache(Path(root))
    jit, view = Jit(python_callable=False), make_view()
    for key, spec in jobs:
        if not claim(Path(claims), key, default=False):
            if not Path(claims).is_dir():
                return
            continue
        try:
            compile_and_store(spec, key, jit, view, disk)
        except Exception:  # remembered in the cache; the other process reports it
            pass


def _warm_up() -> None:
    """numba's first compile sets up its typing and target (about 0.3 s), and the block
    contract's module is what every kernel's module imports: done while the other process
    still loads the diagram."""
    import numba

    import blocksim.block  # noqa: F401

    numba.njit(lambda v: v + 1.0)(1.0)


if __name__ == "__main__":
    main()
