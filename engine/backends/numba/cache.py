"""The disk cache of compiled units and loops, and of compiles that failed.

Everything lies under ``$BLOCKSIM_CACHE_DIR`` (default ``~/.cache/blocksim/numba``), one
file per entry named by its content key (a hash of everything the machine code depends
on: generated code, kernel source files, record types, numba's and Python's versions,
the CPU), so an entry is never stale and never rewritten::

    units/<key>.bin    a unit's machine code (numba's object-code serialisation)
    loops/<key>.bin    a diagram's loop, with its small units linked in
    failed/<key>.txt   why a unit or loop did not compile (not retried; delete to retry)

Files are written atomically (temporary file, then rename): processes that share the
folder (a sweep's workers) may write the same entry at the same time.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any

#: bump when the format of the entries changes
CACHE_FORMAT = 1


def cache_dir() -> Path:
    """``$BLOCKSIM_CACHE_DIR``, else ``~/.cache/blocksim/numba``."""
    root = os.environ.get("BLOCKSIM_CACHE_DIR")
    return Path(root) if root else Path.home() / ".cache" / "blocksim" / "numba"


class DiskCache:
    """Entries by kind and key; an unwritable folder makes a cache that keeps nothing."""

    def __init__(self, root: Path | None = None):
        self.root = root

    @property
    def folder(self) -> Path:
        return self.root if self.root is not None else cache_dir()

    def _path(self, kind: str, key: str, suffix: str) -> Path:
        return self.folder / kind / f"{key}{suffix}"

    def load(self, kind: str, key: str) -> Any | None:
        try:
            data = self._path(kind, key, ".bin").read_bytes()
        except OSError:
            return None
        try:
            fmt, value = pickle.loads(data)
        except Exception:  # a damaged entry is as good as none
            return None
        return value if fmt == CACHE_FORMAT else None

    def writable(self) -> bool:
        """Can entries be stored (the folder, or the nearest folder above it that exists,
        is writable)?"""
        folder = self.folder
        while not folder.exists() and folder != folder.parent:
            folder = folder.parent
        return folder.is_dir() and os.access(folder, os.W_OK)

    def has(self, kind: str, key: str) -> bool:
        return self._path(kind, key, ".bin").exists()

    def store(self, kind: str, key: str, value: Any) -> None:
        self._write(self._path(kind, key, ".bin"), pickle.dumps((CACHE_FORMAT, value)))

    def failure(self, key: str) -> str | None:
        try:
            return self._path("failed", key, ".txt").read_text(encoding="utf-8")
        except OSError:
            return None

    def remember_failure(self, key: str, reason: str) -> Path | None:
        path = self._path("failed", key, ".txt")
        return path if self._write(path, reason.encode()) else None

    def failure_path(self, key: str) -> Path:
        return self._path("failed", key, ".txt")

    @staticmethod
    def _write(path: Path, data: bytes) -> bool:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        except OSError:
            return False
        return True
