"""First compiles on two cores: a helper process shares the compiling of units.

Units compile independently, so when a diagram needs several new ones, a helper process
(``python -m blocksim.backends.numba.helper``) compiles some of them into the disk cache
while this process compiles others; this process then loads the helper's units from the
disk cache. Both go down the same list, largest unit first, and each takes the next unit
that neither has claimed yet (a claim is a file created exclusively in a folder of this
compile's own), so the two stay busy until the list is done whatever each unit costs.
The helper costs its start (about 0.6 s: Python, numba, the block libraries, numba's
first compile), so it is only started when there is enough work for both, and only when
a core is idle (no other process runnable on it: on a busy machine the two would only
take turns). On the very first use (no unit in the disk cache yet) it is started
as the diagram is loaded (:func:`prestart`), so that its start overlaps the loading and
planning; it then waits for its list, and ends if no list comes.
``$BLOCKSIM_COMPILE_HELPER=0`` turns it off, ``=1`` on regardless of the load; if it
cannot start or fails, this process compiles what is missing itself.
"""

from __future__ import annotations

import atexit
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path
from typing import Any

from .cache import DiskCache
from .jit import code_size

#: estimated seconds to start the helper process, and to compile a unit: a fixed part
#: and a part per byte of the kernel's bytecode (measured on thesis case 1's units)
HELPER_START_S = 0.7
UNIT_S = 0.08
UNIT_S_PER_BYTE = 1.5e-4
#: a helper that has not finished after this many seconds is abandoned
HELPER_TIMEOUT_S = 600.0
#: the module the helper process runs
HELPER_MODULE = f"{__package__}.helper"
#: seconds between looks for the helper's units in the disk cache
POLL_S = 0.01


def _cost(spec: Any) -> float:
    return UNIT_S + UNIT_S_PER_BYTE * code_size(spec.kernel)


def enabled() -> bool:
    """A helper is allowed, and a core is free for it."""
    setting = os.environ.get("BLOCKSIM_COMPILE_HELPER", "auto").strip().lower()
    if setting not in ("0", "1", "auto"):
        warnings.warn(f"BLOCKSIM_COMPILE_HELPER={setting!r} is not 0, 1 or auto: taken as "
                      "auto (a helper process compiles when a core is free)", stacklevel=2)
        setting = "auto"
    cores = os.cpu_count() or 1
    if setting == "0" or cores < 2:
        return False
    if setting == "1":
        return True
    return busy_cores() < cores - 1


def busy_cores() -> float:
    """Cores other processes keep busy now: the fewest runnable tasks but this one in
    three looks 2 ms apart (``/proc/loadavg``); elsewhere the last minute's load average.
    (The load average lags by a minute: after a previous command it said "busy" on an
    idle machine, and a first compile took 7 s instead of 5.)"""
    try:
        seen = []
        for k in range(3):
            if k:
                time.sleep(0.002)
            with open("/proc/loadavg", encoding="ascii") as f:
                seen.append(int(f.read().split()[3].split("/")[0]) - 1)
        return float(max(0, min(seen)))
    except (OSError, ValueError, IndexError):
        try:
            return os.getloadavg()[0]
        except OSError:
            return float("inf")


def order(prog: Any, todo: list[int]) -> tuple[list[int], list[int]]:
    """(units to compile, largest first; those of them the helper may take), the second
    empty when a helper does not pay."""
    cost = {i: _cost(prog.units[i]) for i in todo}
    ordered = sorted(todo, key=cost.__getitem__, reverse=True)
    started = bool(_WAITING)  # (its own start-up keeps a core busy now)
    if (not (started or enabled()) or len(todo) < 4
            or (sum(cost.values()) - (0.0 if started else HELPER_START_S)) / 2 < 0.5):
        return ordered, []
    return ordered, [i for i in ordered if _importable(prog.units[i])]


def _importable(spec: Any) -> bool:
    """Can a new process find the kernel and record classes by name?"""
    fn = spec.kernel
    mod = sys.modules.get(fn.__module__)
    return (mod is not None and fn.__module__ != "__main__" and "<locals>" not in
            fn.__qualname__ and getattr(mod, fn.__name__, None) is fn)


class Helper:
    """A running helper process and the claims folder it shares with this process."""

    def __init__(self, proc: subprocess.Popen[bytes], claims: Path):
        self.proc = proc
        self.claims = claims

    def send(self, disk: DiskCache | None, jobs: list[tuple[str, Any]]) -> bool:
        """Give the helper its list (``disk`` None: nothing, it ends); False if it is
        gone."""
        try:
            assert self.proc.stdin is not None
            if disk is not None:
                head = (str(disk.folder), list(sys.path), str(self.claims))
                self.proc.stdin.write(pickle.dumps(head) + pickle.dumps(jobs))
            self.proc.stdin.close()
        except Exception:  # no pickling, no process: compile here
            shutil.rmtree(self.claims, ignore_errors=True)
            return False
        if disk is None:
            shutil.rmtree(self.claims, ignore_errors=True)
        return True

    def claim(self, key: str) -> bool:
        """Take the unit ``key`` (False: the helper has it)."""
        return claim(self.claims, key, default=True)

    def wait_for(self, disk: DiskCache, keys: list[str]) -> None:
        """Until the helper's units ``keys`` are in the disk cache (or failed), or the
        helper has ended or run out of time; then the claims are removed (what is still
        missing, this process compiles)."""
        deadline = time.monotonic() + HELPER_TIMEOUT_S
        try:
            while any(not disk.has("units", k) and disk.failure(k) is None for k in keys):
                if self.proc.poll() is not None:
                    break
                if time.monotonic() > deadline:
                    self.proc.kill()
                    break
                time.sleep(POLL_S)
        finally:
            shutil.rmtree(self.claims, ignore_errors=True)
            threading.Thread(target=self.proc.wait, daemon=True).start()  # reap it


def claim(folder: Path, key: str, default: bool) -> bool:
    """Create ``folder/key`` exclusively: True if this call made it, False if it was
    there; ``default`` if the folder cannot be written (gone: the compile is over)."""
    try:
        os.close(os.open(folder / key, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return False
    except OSError:
        return default
    return True


def _spawn() -> Helper | None:
    claims = None
    try:
        claims = Path(tempfile.mkdtemp(prefix="blocksim-claims-"))
        proc = subprocess.Popen([sys.executable, "-m", HELPER_MODULE],
                                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
    except Exception:  # no process: compile here
        if claims is not None:
            shutil.rmtree(claims, ignore_errors=True)
        return None
    return Helper(proc, claims)


#: a helper started ahead of its list (:func:`prestart`), not yet given one
_WAITING: list[Helper] = []
#: the disk cache had units once: later loads of this process do not look again
_SEEN_UNITS: list[bool] = []


def prestart() -> None:
    """Start a helper now if this is the first compile ever into the disk cache (no unit
    in it), numba is installed and a core is free; :func:`start` gives it its list,
    :func:`release` none. Cheap when it does nothing (every diagram load asks)."""
    if _WAITING or _SEEN_UNITS or os.name != "posix":
        return
    disk = DiskCache()
    if any((disk.folder / "units").glob("*.bin")):
        _SEEN_UNITS.append(True)  # not the first use: never again in this process
        return
    if not disk.writable():  # the helper's units could not reach this process
        return
    import importlib.util

    if importlib.util.find_spec("numba") is None or not enabled():
        return
    helper = _spawn()
    if helper is not None:
        _WAITING.append(helper)
        atexit.register(release)


def release() -> None:
    """End a helper started ahead that got no list (nothing to compile)."""
    while _WAITING:
        _WAITING.pop().send(None, [])


def start(disk: DiskCache, jobs: list[tuple[str, Any]]) -> Helper | None:
    """A helper on ``jobs`` ((key, unit spec) pairs, in the order to take them): the one
    started ahead, else a new one; None if it cannot start."""
    helper = _WAITING.pop() if _WAITING else None
    if helper is None or helper.proc.poll() is not None:  # (it waits for WAIT_S at most)
        helper = _spawn()
    if helper is None or not helper.send(disk, jobs):
        return None
    return helper
