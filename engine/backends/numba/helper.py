"""The helper process of :mod:`.parallel`: compiles units into the disk cache.

Reads ``(cache folder, sys.path, claims folder, [(unit key, unit spec), ...])`` pickled
on standard input; for each unit in turn that it can claim (:func:`.parallel.claim`:
the process that started it takes units from the same list), compiles it and stores it
in the cache (a failure is remembered there, where the other process finds and reports
it); exits at the end of the list, or when the claims folder is gone.
"""

from __future__ import annotations

import pickle
import sys
from pathlib import Path


def main() -> None:
    root, path, claims, jobs = pickle.loads(sys.stdin.buffer.read())
    sys.path[:] = path
    from .cache import DiskCache
    from .compiler import Compiler
    from .parallel import claim

    disk = DiskCache(Path(root))
    compiler = Compiler(disk)
    for key, spec in jobs:
        if not claim(Path(claims), key, default=False):
            if not Path(claims).is_dir():
                return
            continue
        try:
            compiler.compile_unit(spec, key)
        except Exception:  # remembered in the cache; the other process reports it
            pass


if __name__ == "__main__":
    main()
