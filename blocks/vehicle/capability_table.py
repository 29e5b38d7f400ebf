"""Build-time capability curve T_max(ω_M) of a drive, shared by the vehicle blocks.

The curve is the steady-state maximum torque of the machine under its current limit and
the voltage limit of the DC link, computed by
:func:`blocksim.blocks.control.mtpa.capability_from_params` (the same function as
``blocksim capability``; thesis Fig 3.3), never a hand-copied table:

    T_max(ω_M) = max T(i_d, i_q)  s.t.  |i| ≤ i_max,  |v(i, ω_M)| ≤ margin·v_dc/√3

Grid. ``n_speed`` speeds equally spaced on [0, w_max]; T_max is interpolated linearly.
The curve leaves its constant-torque plateau smoothly (MTPA is the maximum of T on the
current circle, so T falls quadratically at first), so a uniform grid suffices: on the
reference machine (360 V, margin 0.95, 0-1260 rad/s) the interpolation error against a
1 rad/s evaluation is at most 0.09 % with 129 points (0.29 % with 65), largest just
above the base speed. Speeds at which no current meets the voltage limit (nan from the
optimiser) get T_max = 0.

Kernel helper :func:`capability_torque`: linear interpolation in |ω_M| (the curve is
symmetric in the direction of rotation; generating uses the same curve); beyond
``w_max`` the power of the last point is held, T_max = T(w_max)·w_max/|ω_M| (constant
power: no torque out of nowhere above the grid, and continuous at w_max). The kernels
call its forms with build-time numbers in their records (the same values, bit for bit,
fewer operations): :func:`capability_at` (the cell by a product; T_0 on the plateau
without a search) and :func:`capability_clamp` (clamp(v, ±T_max), which needs no
interpolation where |v| is below a per-cell lower bound of the curve).

From an efficiency map instead (``capability_map``: an NPZ of ``blocksim efficiency-map``):
the controlled drive's envelope T_max(ω_M) of that map (motoring; its generating envelope
is 2–5 % larger, the curve is used for both directions), on the map's speed grid (uniform
from 0). With ``drive.yaml`` this is 135 N·m, not the machine's 190 N·m: the controller's
current limit on the saturating machine. A vehicle with map-based drives should use it in
its motors and its steer & brake, so that they ask for and give what the map covers.

Caching (the computation costs 1.6 s, 4.9 s on the saturating map): in-process
``functools.lru_cache`` on the numeric inputs, and on disk as ``<hash>.npz`` under
``$BLOCKSIM_CAPABILITY_CACHE`` (default ``~/.cache/blocksim/capability``). The hash
covers the machine's numbers (not its file name), the flux map file's content, v_dc,
i_max, margin, the grid, and the source of this module and of ``control/mtpa.py`` (a
changed algorithm never reads a stale curve). Files are written to a temporary name and
renamed (atomic on POSIX), so concurrent writers of the same key leave one complete file
and readers never see a partial one; an unreadable or mismatching file is recomputed. A
read-only cache directory only costs the recomputation.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from pydantic import PrivateAttr, model_validator

from blocksim import BlockParams, Param

#: machine parameters the computation reads (the others are not part of the cache key)
MACHINE_KEYS = ("p", "R_s", "psi_f", "L_d", "L_q", "T_rated")


class Capability(NamedTuple):
    """T_max(ω_M) on a speed grid: ``w`` (rad/s, increasing from 0), ``T`` (N·m, ≥ 0)."""

    w: np.ndarray
    T: np.ndarray
    i_max: float  # A, current limit used


def capability_torque(w_axis: np.ndarray, T_axis: np.ndarray, w: float) -> float:
    """T_max at motor speed w [rad/s] (kernel helper): |w| interpolated, constant power
    beyond the last grid speed. :func:`capability_at` with the scale computed here."""
    return capability_at(w_axis, T_axis, capability_scale(w_axis), 0.0, w)


def capability_scale(w_axis: np.ndarray) -> float:
    """(n − 1)/w_max: grid cells per rad/s, for :func:`capability_at` (build time)."""
    return (w_axis.shape[0] - 1) / w_axis[w_axis.shape[0] - 1]


def capability_flat(w_axis: np.ndarray, T_axis: np.ndarray) -> float:
    """The end of the curve's plateau: the highest grid speed w_j with T_0 = … = T_j
    (0 without a plateau), for :func:`capability_at` (build time)."""
    same = np.nonzero(T_axis != T_axis[0])[0]
    j = int(same[0]) - 1 if same.size else T_axis.shape[0] - 1
    return float(w_axis[j])


def capability_floor(w_axis: np.ndarray, T_axis: np.ndarray) -> np.ndarray:
    """Per guessed cell b = min(⌊|w|·scale⌋, n − 2): a lower bound of T_max for every |w|
    with that guess (its cell is b − 1, b or b + 1), for :func:`capability_clamp` (build
    time). The interpolated T between two nodes is at least the smaller of them, less its
    rounding (a few ulps; the bound keeps a margin of 1e-12)."""
    n = T_axis.shape[0]
    lo = [float(np.min(T_axis[max(b - 1, 0):min(b + 3, n)])) for b in range(n - 1)]
    return np.array(lo) * (1.0 - 1e-12)


def capability_clamp(w_axis: np.ndarray, T_axis: np.ndarray, scale: float, w_flat: float,
                     floor: np.ndarray, w: float, v: float) -> float:
    """min(max(v, −T_max(w)), T_max(w)) (kernel helper): v where |v| is below
    :func:`capability_floor`'s bound for w's cell, which is below T_max(w) (the clamp then
    returns v: the same value without the interpolation), else the clamp of
    :func:`capability_at`."""
    a = abs(w)
    n = w_axis.shape[0]
    if w_flat <= a < w_axis[n - 1]:  # (below the plateau end T_max is cheap: T_0)
        if abs(v) <= floor[min(int(a * scale), n - 2)]:
            return v
    cap = capability_at(w_axis, T_axis, scale, w_flat, w)
    return min(max(v, -cap), cap)


def capability_at(w_axis: np.ndarray, T_axis: np.ndarray, scale: float, w_flat: float,
                  w: float) -> float:
    """:func:`capability_torque` with the grid's ``scale`` (:func:`capability_scale`) and
    plateau end ``w_flat`` (:func:`capability_flat`) computed once, in the record: the
    kernels' form.

    Below w_flat both ends of the cell hold T_0, so the interpolation gives T_0 + f·0 =
    T_0 exactly: returned without the search. Elsewhere the grid is uniform from 0 (as
    built here), so the cell is guessed by one product |w|·scale and corrected by one cell
    for rounding, instead of a bisection: the same cell, hence the same value, as
    :func:`blocksim.kernels.interp1`.
    """
    a = abs(w)
    if a < w_flat:
        return T_axis[0]
    n = w_axis.shape[0]
    w_end = w_axis[n - 1]
    if a >= w_end:
        return T_axis[n - 1] * w_end / a if a > w_end else T_axis[n - 1]
    i = min(int(a * scale), n - 2)
    if a < w_axis[i]:
        i -= 1
    elif a >= w_axis[i + 1] and i < n - 2:
        i += 1
    f = (a - w_axis[i]) / (w_axis[i + 1] - w_axis[i])
    return T_axis[i] + f * (T_axis[i + 1] - T_axis[i])


# ---------------------------------------------------------------------------------------
# computation
# ---------------------------------------------------------------------------------------
def _curve(params: Mapping[str, Any], v_dc: float, w: np.ndarray, i_max: float | None,
           margin: float, flux_map: str | None) -> tuple[np.ndarray, float]:
    from blocksim.blocks.control.mtpa import capability_from_params

    c = capability_from_params(params, v_dc, np.asarray(w) * 30.0 / math.pi, i_max, margin,
                               flux_map)
    T = np.nan_to_num(np.asarray(c["T_max"], dtype=float), nan=0.0)
    return np.maximum(T, 0.0), float(c["i_max"])


def _compute(key: str) -> Capability:
    k = json.loads(key)
    w = np.linspace(0.0, k["w_max"], k["n_speed"])
    T, i_max = _curve(k["machine"], k["v_dc"], w, k["i_max"], k["margin"], k["flux_map"])
    return Capability(w, T, i_max)


def _source_digest() -> str:
    from blocksim.blocks.control import mtpa

    h = hashlib.sha256()
    for f in (Path(__file__), Path(mtpa.__file__)):
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    root = os.environ.get("BLOCKSIM_CAPABILITY_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "blocksim" / "capability"


def _read(path: Path, key: str) -> Capability | None:
    try:
        with np.load(path, allow_pickle=False) as d:
            if str(d["key"]) != key:
                return None
            return Capability(np.asarray(d["w"], float), np.asarray(d["T"], float),
                              float(d["i_max"]))
    except (OSError, ValueError, KeyError, EOFError):
        return None


def store(path: Path, key: str, cap: Capability) -> None:
    """Write ``cap`` to ``path`` atomically (temporary file in the same folder + rename)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".cap.", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, key=np.array(key), w=cap.w, T=cap.T, i_max=np.array(cap.i_max))
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        pass  # a read-only cache only costs the computation next time


@lru_cache(maxsize=64)
def _cached(key: str) -> Capability:
    path = cache_dir() / f"{hashlib.sha256(key.encode()).hexdigest()[:32]}.npz"
    cap = _read(path, key)
    if cap is None:
        cap = _compute(key)
        store(path, key, cap)
    for a in (cap.w, cap.T):
        a.setflags(write=False)
    return cap


def capability_key(machine: Mapping[str, Any], v_dc: float, i_max: float | None = None,
                   margin: float = 1.0, flux_map: str | Path | None = None,
                   w_max: float = 1260.0, n_speed: int = 129) -> str:
    """The cache key (JSON text) of a capability computation."""
    fmap: str | None = None
    fmap_digest = None
    if flux_map is not None:
        if str(flux_map) == "reference":
            fmap = "reference"
        else:
            fmap = str(Path(flux_map).resolve())
            fmap_digest = hashlib.sha256(Path(fmap).read_bytes()).hexdigest()
    used = [k for k in MACHINE_KEYS if k in machine]
    if fmap is not None:
        used = [k for k in used if k not in ("psi_f", "L_d", "L_q")]
    if i_max is not None:
        used = [k for k in used if k != "T_rated"]
    return json.dumps({
        "machine": {k: float(machine[k]) for k in used}, "flux_map": fmap,
        "flux_map_sha256": fmap_digest, "v_dc": float(v_dc),
        "i_max": None if i_max is None else float(i_max), "margin": float(margin),
        "w_max": float(w_max), "n_speed": int(n_speed), "source": _source_digest(),
    }, sort_keys=True)


def capability(machine: Mapping[str, Any], v_dc: float, i_max: float | None = None,
               margin: float = 1.0, flux_map: str | Path | None = None,
               w_max: float = 1260.0, n_speed: int = 129) -> Capability:
    """T_max(ω_M) of a machine parameter set (see the module docstring); cached.

    ``machine``: p, R_s and psi_f, L_d, L_q (or a ``flux_map``: file or "reference"),
    T_rated when ``i_max`` is not given (i_max is then the MTPA current of T_rated).
    The returned arrays are read-only (shared by the cache).
    """
    return _cached(capability_key(machine, v_dc, i_max, margin, flux_map, w_max, n_speed))


def map_capability(path: str | Path) -> Capability:
    """T_max(ω_M) of an efficiency map's envelope (motoring), checked for the uniform
    speed grid from 0 that :func:`capability_torque` needs."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as d:
            w = np.asarray(d["w"], float)
            T = np.asarray(d["T_max"], float)
    except (OSError, ValueError, KeyError, EOFError) as exc:
        raise ValueError(f"capability_map {path}: not an efficiency map of `blocksim "
                         f"efficiency-map` ({exc})") from None
    if w.ndim != 1 or w.size < 2 or T.shape != w.shape:
        raise ValueError(f"capability_map {path}: w and T_max must be vectors of one length")
    if w[0] != 0.0 or not np.allclose(np.diff(w), w[-1] / (w.size - 1), rtol=1e-9, atol=0):
        raise ValueError(f"capability_map {path}: the speed axis must be uniform from 0")
    if not np.all(np.isfinite(T)) or np.any(T < 0.0):
        raise ValueError(f"capability_map {path}: T_max must be finite and >= 0")
    for a in (w, T):
        a.setflags(write=False)
    return Capability(w, T, float("nan"))


# ---------------------------------------------------------------------------------------
# parameters shared by the blocks that need the curve
# ---------------------------------------------------------------------------------------
class CapabilityParams(BlockParams):
    """Parameters of the drive whose capability curve a block uses (mixin)."""

    machine: Path | None = Param(None, description="machine parameter file (YAML with "
                                 "parameters: p, R_s, psi_f, L_d, L_q, T_rated), e.g. "
                                 "../params/machine_ref.yaml (none: capability_map)")
    capability_map: Path | None = Param(None, description="efficiency-map NPZ (blocksim "
                                        "efficiency-map) whose envelope T_max(ω_M) is the "
                                        "capability, instead of the machine's")
    flux_map: Path | None = Param(None, description="flux-map file, or 'reference' for the "
                                  "shipped saturating map (none: constant parameters)")
    v_dc: float = Param(unit="V", description="DC-link voltage of the drive", gt=0)
    i_max: float | None = Param(None, unit="A", description="current limit (none: MTPA "
                                "current of the machine's T_rated)", gt=0)
    margin: float = Param(0.95, unit="1", description="usable fraction of v_dc/√3 (as "
                          "control.torque_to_current's voltage_margin)", gt=0, le=1)
    w_max: float = Param(1260.0, unit="rad/s", description="highest speed of the grid "
                         "(constant power beyond)", gt=0)
    n_speed: int = Param(129, description="equally spaced speeds of the grid", ge=5, le=2000)

    _machine: dict = PrivateAttr(default_factory=dict)
    _map_capability: Capability | None = PrivateAttr(None)

    @model_validator(mode="after")
    def _load_machine(self) -> CapabilityParams:
        from blocksim.model import load_parameters

        if self.capability_map is not None:
            if self.machine is not None:
                raise ValueError("give machine (capability of the machine) or capability_map "
                                 "(envelope of an efficiency map), not both")
            self._map_capability = map_capability(self.capability_map)
            return self
        if self.machine is None:
            raise ValueError("give machine (a machine parameter file, e.g. "
                             "../params/machine_ref.yaml) or capability_map (an efficiency-map "
                             "NPZ)")
        if not self.machine.is_file():
            raise ValueError(f"machine file {self.machine} does not exist (a relative path is "
                             "taken relative to the diagram that sets it)")
        try:
            values = load_parameters(self.machine)
        except Exception as exc:  # noqa: BLE001 - any loader error is a parameter error
            raise ValueError(f"machine file {self.machine}: {exc}") from None
        need = ["p", "R_s"] + ([] if self.flux_map is not None else ["psi_f", "L_d", "L_q"])
        need += [] if self.i_max is not None else ["T_rated"]
        missing = [k for k in need if k not in values]
        if missing:
            raise ValueError(
                f"machine file {self.machine} lacks {', '.join(missing)} (T_rated is needed "
                "only without i_max, psi_f/L_d/L_q only without a flux map)")
        if self.flux_map is not None and self.flux_map_ref() != "reference":
            if not self.flux_map.is_file():
                raise ValueError(f"flux_map file {self.flux_map} does not exist; give a file "
                                 "or 'reference' for the shipped map")
        self._machine = {k: float(values[k]) for k in MACHINE_KEYS if k in values}
        return self

    def flux_map_ref(self) -> str | Path | None:
        """'reference', a file, or None ('reference' arrives as a path ending in it)."""
        f = self.flux_map
        if f is not None and f.name == "reference" and not f.exists():
            return "reference"
        return f

    def capability(self) -> Capability:
        """The cached T_max(ω_M) of these parameters."""
        if self._map_capability is not None:
            return self._map_capability
        return capability(self._machine, self.v_dc, self.i_max, self.margin,
                          self.flux_map_ref(), self.w_max, self.n_speed)
