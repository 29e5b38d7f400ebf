"""Dimensional analysis of port units with pint, memoised on disk.

Importing pint and building its registry costs ≈ 0.4 s, more than loading a cached
compiled diagram. The dimensionality pint finds for a unit string is stored in
``~/.cache/blocksim/units.json`` (or ``$BLOCKSIM_UNIT_CACHE``), keyed by the pint version,
so later processes check the same units without importing pint. pint stays the only
source of truth: an unknown string always goes to pint.
"""

from __future__ import annotations

import json
import os
import tempfile
from functools import lru_cache
from importlib.metadata import version
from pathlib import Path


def _cache_file() -> Path:
    path = os.environ.get("BLOCKSIM_UNIT_CACHE")
    return Path(path) if path else Path.home() / ".cache" / "blocksim" / "units.json"


@lru_cache(maxsize=1)
def _memo() -> dict[str, str]:
    try:
        data = json.loads(_cache_file().read_text())
        return dict(data["units"]) if data.get("pint") == version("pint") else {}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _save(memo: dict[str, str]) -> None:
    path = _cache_file()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".units.", suffix=".json")
        with os.fdopen(fd, "w") as fh:
            json.dump({"pint": version("pint"), "units": memo}, fh)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only home only costs the pint import next time


@lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()


def dimensionality(unit: str) -> str:
    """pint's dimensionality of ``unit`` as text, e.g. ``N*m`` → ``[length] ** 2 * …``.

    Raises pint's errors for strings it cannot parse.
    """
    memo = _memo()
    if unit not in memo:
        memo[unit] = str(_registry().parse_units(unit).dimensionality)
        _save(memo)
    return memo[unit]
