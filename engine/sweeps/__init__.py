"""Sweeps: many runs of one diagram with parameters varied, a table of metrics back.

One job per module:

- :mod:`.spec` — the sweep file (pydantic models, file:line errors) → the list of runs;
- :mod:`.sampling` — grids, zipped and explicit lists, random and Latin-hypercube samples;
- :mod:`.metrics` — one number per run from its logged signals, decimated traces;
- :mod:`.worker` — a batch of runs in whatever process runs it;
- :mod:`.reuse` — a sweep's diagram loaded once per process, later runs as variants;
- :mod:`.batch` — a batch's variants in one compiled call (``batched: true``);
- :mod:`.executors` — this process, a local process pool, or a Dask cluster;
- :mod:`.store` — the output folder, written batch by batch (resume);
- :mod:`.api` — :func:`sweep`; :mod:`.cli` — ``blocksim sweep``.

See docs/sweeps.md.
"""

from __future__ import annotations

from .api import sweep
from .spec import Sweep, load_sweep

__all__ = ["Sweep", "load_sweep", "sweep"]
