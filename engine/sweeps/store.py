"""Where a sweep's results go: memory (:class:`Store`), or an output folder written
batch by batch, atomically, so that a sweep can resume (:class:`FolderStore`):

    out/sweep.json                what the sweep computes (its fingerprint) and its runs
    out/runs/batch-000012.parquet the rows of batch 12 (written when the batch is done)
    out/runs/batch-000012.json    what the batch's process compiled or loaded
    out/traces/batch-000012.npz   the kept traces of batch 12 (with ``keep:``)
    out/results.parquet           every row, in run order (rewritten at the end)

Every file is written to a temporary name in its folder and then renamed: an
interrupted sweep leaves whole batches or none. A batch whose Parquet file exists is
finished (its failed runs included) and is skipped when the sweep runs again.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import BlocksimError
from .spec import Sweep
from .worker import Outcome


def _atomic(path: Path, write: Callable[[Path], object]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise BlocksimError("sweeps write their table with pandas and pyarrow: "
                            "pip install 'blocksim[parquet,pandas]'") from None
    return pandas


def column_kinds(sweep: Sweep) -> dict[str, str]:
    """How each varied name is stored: ``number``, ``bool`` or ``text`` (one kind per
    column, so every batch's Parquet file has the same schema)."""
    kinds: dict[str, str] = {}
    for name in sweep.columns:
        values = [r[name] for r in sweep.runs if name in r]
        if all(isinstance(v, bool) for v in values):
            kinds[name] = "bool"
        elif all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
            kinds[name] = "number"
        else:
            kinds[name] = "text"
    return kinds


def _cell(value: Any, kind: str) -> Any:
    if kind == "number":
        return float(value)
    if kind == "bool":
        return bool(value)
    return value if isinstance(value, str) else json.dumps(value, default=str)


class Store:
    """The results of one sweep in memory (``blocksim.sweep`` without ``out``: nothing
    to resume, nothing written)."""

    def __init__(self, sweep: Sweep):
        self.sweep = sweep
        self.kinds = column_kinds(sweep)
        self._rows: list[dict[str, Any]] = []
        self._traces: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._stats: list[dict[str, Any]] = []

    def open(self, fresh: bool = False) -> None:
        """Ready to take batches."""

    def done(self) -> set[int]:
        """The batches already finished (in memory: none before the sweep runs)."""
        return set()

    def rows(self, out: Outcome) -> list[dict[str, Any]]:
        """A batch's rows as table rows: run, varied names, metrics, status, …"""
        names, kinds, runs = self.sweep.columns, self.kinds, self.sweep.runs
        rows = []
        for r in out.rows:
            params = runs[r["run"]]
            row = {"run": r["run"]}
            for k in names:
                row[k] = _cell(params[k], kinds[k]) if k in params else None
            row.update(r)
            rows.append(row)
        return rows

    def frame(self, rows: list[dict[str, Any]]) -> Any:
        """Table rows as a DataFrame, in run order."""
        pd = _pandas()
        if not rows:
            return pd.DataFrame()
        df = pd.DataFrame(rows)
        return df.sort_values("run", kind="stable").reset_index(drop=True)

    def write(self, out: Outcome) -> None:
        """A finished batch (its rows kept as they are: the table is made once, at the
        end)."""
        self._rows.extend(self.rows(out))
        self._traces.update(out.traces)
        self._stats.append(out.stats)

    def table(self) -> Any:
        """Every row so far, in run order."""
        return self.frame(self._rows)

    def stats(self) -> list[dict[str, Any]]:
        """What each batch's process compiled or loaded (the compile-count test)."""
        return list(self._stats)

    def kept(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return self._traces

    def traces(self, table: Any) -> Any:
        """The kept traces as an xarray Dataset: one variable per signal over (run,
        time), the runs' parameters and status as coordinates; NaN after a failed
        run's last row."""
        try:
            import xarray as xr
        except ImportError:
            raise BlocksimError("kept traces come as an xarray Dataset: "
                                "pip install xarray") from None
        keep = self.sweep.spec.keep
        if keep is None:
            raise BlocksimError("this sweep keeps no traces (add `keep:` to the sweep file)")
        runs = self.kept()
        ids = [int(r) for r in table["run"]]
        longest = max((runs[r][0] for r in ids if r in runs), key=len,
                      default=np.zeros(0))
        data = np.full((len(ids), longest.size, len(keep.signals)), math.nan)
        for i, r in enumerate(ids):
            if r in runs:
                t, y = runs[r]
                data[i, :t.size] = y
        coords: dict[str, Any] = {"run": ids, "time": longest}
        for c in [*self.sweep.columns, "status"]:
            coords[c] = ("run", table[c].to_numpy())
        return xr.Dataset({s: (("run", "time"), data[:, :, j])
                           for j, s in enumerate(keep.signals)}, coords=coords)


class FolderStore(Store):
    """The output folder of one sweep (see the module docstring)."""

    def __init__(self, folder: str | Path, sweep: Sweep):
        super().__init__(sweep)
        self.folder = Path(folder)

    def open(self, fresh: bool = False) -> None:
        """Make the folder, or check it holds this sweep (``fresh``: forget old batches)."""
        meta = self.folder / "sweep.json"
        key = self.sweep.fingerprint()
        if meta.exists() and not fresh:
            old = json.loads(meta.read_text())
            if old.get("fingerprint") != key:
                raise BlocksimError(
                    f"{self.folder} holds the results of another sweep (other diagram, "
                    "runs, metrics or settings): use another output folder, or --fresh "
                    "to discard them")
            return
        if fresh:
            for sub in ("runs", "traces"):
                for f in (self.folder / sub).glob("batch-*"):
                    f.unlink()
            (self.folder / "results.parquet").unlink(missing_ok=True)
        text = json.dumps({"fingerprint": key, "file": self.sweep.file,
                           "runs": len(self.sweep.runs), "columns": self.sweep.columns},
                          indent=1)
        _atomic(meta, lambda p: p.write_text(text))

    def done(self) -> set[int]:
        """The batches already written."""
        return {int(f.stem.split("-")[1]) for f in (self.folder / "runs").glob("batch-*.parquet")}

    def write(self, out: Outcome) -> None:
        """A finished batch: traces first, then its rows (whose file marks it done)."""
        name = f"batch-{out.index:06d}"
        if out.traces:
            arrays: dict[str, np.ndarray] = {}
            for run, (t, y) in out.traces.items():
                arrays[f"t_{run}"], arrays[f"y_{run}"] = t, y

            def save(p: Path) -> None:
                with p.open("wb") as fh:
                    np.savez(fh, **arrays)  # type: ignore[arg-type]

            _atomic(self.folder / "traces" / f"{name}.npz", save)
        df = self.frame(self.rows(out))
        _atomic(self.folder / "runs" / f"{name}.json",
                lambda p: p.write_text(json.dumps(out.stats)))
        _atomic(self.folder / "runs" / f"{name}.parquet", lambda p: df.to_parquet(p))

    def table(self) -> Any:
        """Every row written so far, in run order (also written to results.parquet)."""
        pd = _pandas()
        files = sorted((self.folder / "runs").glob("batch-*.parquet"))
        df = (pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
              .sort_values("run", kind="stable").reset_index(drop=True)
              if files else pd.DataFrame())
        if len(df):
            _atomic(self.folder / "results.parquet", lambda p: df.to_parquet(p))
        return df

    def stats(self) -> list[dict[str, Any]]:
        return [json.loads(f.read_text()) for f in sorted((self.folder / "runs").glob("*.json"))]

    def kept(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        runs: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for f in sorted((self.folder / "traces").glob("batch-*.npz")):
            with np.load(f) as z:
                for k in z.files:
                    if k.startswith("t_"):
                        run = int(k[2:])
                        runs[run] = (z[k], z[f"y_{run}"])
        return runs
