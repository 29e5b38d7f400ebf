"""Road profile by distance (thesis §3.4, eqs 3.11-3.12, Figs 3.5-3.6) and the road block.

A road is a table over the distance s along it (m):

    μ(s)   peak tyre-road friction coefficient (one column ``mu``, or ``mu_left`` and
           ``mu_right`` for a split-μ road; left = wheels fl, rl)         [1], (0, 1.5]
    s_g(s) grade, the slope tan α (rise/run, 0.1 = 10 %), positive uphill  [1]
    κ(s)   path curvature, signed, left turns positive                      [1/m]

Files (relative paths are taken from the diagram that names them):

- CSV: header ``distance_m,mu,grade,curvature_1pm`` (``grade`` and ``curvature_1pm``
  optional, zero when absent; ``mu_left,mu_right`` instead of ``mu``), one row per
  breakpoint. Lines starting with ``#`` are comments; ``# closed: true`` and
  ``# length_m: 2200`` mark a closed lap.
- YAML: the same columns as lists (``distance_m: [0, 30]``, ``mu: [1.0, 0.2]``, ...) and
  the keys ``closed``, ``length_m`` and ``description``.

Validation (errors name the file and line): distance strictly increasing, every value
finite, μ in (0, 1.5], |grade| ≤ 1 (45°). A closed lap starts at s = 0, ends at
s = length_m, and its last row repeats the first (the profile is periodic).

``vehicle.road`` (stateless, direct feedthrough from x):

    s        = x mod L (closed lap) or x (open road)                          [m]
    mu_f*    = μ_left/right(s + l_f),  mu_r* = μ_left/right(s − (L_wb − l_f))  [1]
    alpha    = atan(s_g(s))                                                   [rad]
    kappa    = κ(s)                                                           [1/m]

x is the distance travelled by the centre of gravity; each wheel sees the friction at
its own contact point, front axle l_f ahead of the COG, rear axle L_wb − l_f behind (so
a μ edge reaches the front wheels before the rear ones). μ is interpolated ``previous``
(default: a surface changes at an edge, the row's μ holds from its distance on) or
``linear``; grade and curvature linearly. Before the first and after the last row of an
open road the end values hold. The maximum traction force per wheel is μ·F_N (eq 3.11)
with the wheel load F_N from the autobody (eq 3.12 is its static, no-load-transfer case).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np
from pydantic import PrivateAttr, model_validator

from blocksim import Block, BlockParams, Param, Port, SampleTime, register
from blocksim.blocks.core.sources import parse_csv
from blocksim.blocks.electrical.grid import axis_index, cell
from blocksim.kernels import interp1_cell, previous_cell

MU_MAX = 1.5  # highest accepted peak friction coefficient (racing slicks reach ~1.5)
GRADE_MAX = 1.0  # |tan α| ≤ 1: 45°, far beyond any road
COLUMNS = ("distance_m", "mu", "mu_left", "mu_right", "grade", "curvature_1pm")
META = re.compile(r"^#\s*(closed|length_m)\s*:\s*(\S+)\s*$")


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """A validated road table (arrays of one length, distance strictly increasing)."""

    distance: np.ndarray  # m
    mu_left: np.ndarray  # 1, wheels fl, rl
    mu_right: np.ndarray  # 1, wheels fr, rr
    grade: np.ndarray  # 1, tan α
    curvature: np.ndarray  # 1/m, left positive
    closed: bool
    length: float  # m: lap length (closed) or last distance (open)
    source: str

    def at(self, s: np.ndarray | float, column: str = "curvature") -> np.ndarray:
        """Linear interpolation of one column at distance s (wrapped on a closed lap)."""
        s = np.asarray(s, dtype=float)
        if self.closed:
            s = np.mod(s, self.length)
        return np.interp(s, self.distance, getattr(self, column))


def _bad(source: str, line: int | None, text: str) -> ValueError:
    where = f"{source}, line {line}" if line else source
    return ValueError(f"{where}: {text}")


def _as_bool(value: object, source: str, line: int | None) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("true", "yes", "1"):
        return True
    if text in ("false", "no", "0"):
        return False
    raise _bad(source, line, f"closed must be true or false, got {value!r}")


def _as_length(value: object, source: str, line: int | None) -> float:
    try:
        length = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise _bad(source, line, f"length_m must be a number, got {value!r}") from None
    if not (math.isfinite(length) and length > 0):
        raise _bad(source, line, f"length_m must be positive and finite, got {value!r}")
    return length


def build_profile(columns: dict[str, np.ndarray], lines: dict[str, list[int]], closed: bool,
                  length: float | None, source: str) -> RoadProfile:
    """Validate columns (name → array, one entry per row) into a :class:`RoadProfile`.

    ``lines[name][k]`` is the file line of entry k of a column (a column without lines:
    none named), used in the messages.
    """

    def line(name: str, k: int) -> int | None:
        at = lines.get(name, [])
        return at[k] if 0 <= k < len(at) else None

    unknown = sorted(set(columns) - set(COLUMNS))
    if unknown:
        raise ValueError(f"{source}: unknown column(s) {', '.join(unknown)}; a road table "
                         f"has {', '.join(COLUMNS)}")
    if "distance_m" not in columns:
        raise ValueError(f"{source}: no distance_m column (the distance along the road, m)")
    has_mu = "mu" in columns
    has_split = "mu_left" in columns or "mu_right" in columns
    if has_mu == has_split or (has_split and not {"mu_left", "mu_right"} <= set(columns)):
        raise ValueError(f"{source}: give the friction as one column mu, or as both mu_left "
                         "and mu_right (split-mu road)")
    d = columns["distance_m"]
    n = d.shape[0]
    if n < 2:
        raise ValueError(f"{source} has {n} row(s): a road table needs at least 2")
    for name, col in columns.items():
        if col.shape[0] != n:
            raise ValueError(f"{source}: {name} has {col.shape[0]} entries but distance_m "
                             f"has {n}; give one value per row")
        bad = np.nonzero(~np.isfinite(col))[0]
        if bad.size:
            k = int(bad[0])
            raise _bad(source, line(name, k), f"{name} is {col[k]} (NaN or infinite); every "
                       "value must be a finite number")
    step = np.nonzero(~(np.diff(d) > 0))[0]
    if step.size:
        k = int(step[0]) + 1
        raise _bad(source, line("distance_m", k), f"distance_m must be strictly increasing, but "
                   f"{d[k]:g} m follows {d[k - 1]:g} m; sort the rows or remove the duplicate")
    mu_l = columns["mu"] if has_mu else columns["mu_left"]
    mu_r = columns["mu"] if has_mu else columns["mu_right"]
    mu_names = ("mu", "mu") if has_mu else ("mu_left", "mu_right")
    for name, col in ((mu_names[0], mu_l), (mu_names[1], mu_r)):
        bad = np.nonzero(~((col > 0) & (col <= MU_MAX)))[0]
        if bad.size:
            k = int(bad[0])
            raise _bad(source, line(name, k), f"{name} = {col[k]:g} is outside (0, {MU_MAX:g}]: "
                       "a peak friction coefficient is positive (ice ~0.1, dry asphalt ~1)")
    zeros = np.zeros(n)
    grade = columns.get("grade", zeros)
    bad = np.nonzero(np.abs(grade) > GRADE_MAX)[0]
    if bad.size:
        k = int(bad[0])
        raise _bad(source, line("grade", k), f"grade = {grade[k]:g} is the slope tan(alpha) "
                   f"(0.1 = 10 %); |grade| > {GRADE_MAX:g} is no road. Percent? divide by 100")
    kappa = columns.get("curvature_1pm", zeros)
    if closed:
        if length is None:
            raise ValueError(f"{source}: a closed lap needs its length (length_m)")
        if d[0] != 0.0 or abs(d[-1] - length) > 1e-9 * length:
            raise ValueError(f"{source}: a closed lap runs from distance 0 to length_m = "
                             f"{length:g} m, but the table spans {d[0]:g} to {d[-1]:g} m")
        for name, col in ((mu_names[0], mu_l), (mu_names[1], mu_r), ("grade", grade),
                          ("curvature_1pm", kappa)):
            if col[-1] != col[0]:
                raise _bad(source, line(name, n - 1), f"the last row of a closed lap is its start "
                           f"again: {name} = {col[-1]:g} must equal the first row's "
                           f"{col[0]:g}")
    elif length is not None:
        raise ValueError(f"{source}: length_m is for a closed lap; an open road ends at its "
                         "last distance (add closed: true, or drop length_m)")
    return RoadProfile(
        distance=d.copy(), mu_left=mu_l.copy(), mu_right=mu_r.copy(), grade=grade.copy(),
        curvature=kappa.copy(), closed=closed, length=float(d[-1]), source=source,
    )


def _load_csv(path: Path, source: str) -> RoadProfile:
    raw = path.read_text(encoding="utf-8-sig").splitlines()
    meta: dict[str, tuple[str, int]] = {}
    text = []
    for no, line in enumerate(raw, start=1):
        if line.lstrip().startswith("#"):
            m = META.match(line.strip())
            if m:
                meta[m.group(1)] = (m.group(2), no)
            text.append("")  # keep the line numbers of the data rows
        else:
            text.append(line)
    header, data, lines = parse_csv("\n".join(text), source)
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise ValueError(f"{source}: column(s) {', '.join(dup)} appear twice in the header")
    closed = False
    length = None
    if "closed" in meta:
        closed = _as_bool(meta["closed"][0], source, meta["closed"][1])
    if "length_m" in meta:
        length = _as_length(meta["length_m"][0], source, meta["length_m"][1])
    columns = {h: data[:, j].copy() for j, h in enumerate(header)}
    return build_profile(columns, dict.fromkeys(header, list(lines)), closed, length, source)


def _load_yaml(path: Path, source: str) -> RoadProfile:
    from blocksim.errors import DiagramError
    from blocksim.yamlio import load_yaml

    try:
        raw = load_yaml(path)
    except DiagramError as exc:
        raise ValueError(f"{source}: {exc}") from None
    if not isinstance(raw, dict):
        raise ValueError(f"{source} must be a mapping of columns (distance_m, mu, ...)")
    lines_of = getattr(raw, "lines", {})
    closed = _as_bool(raw.get("closed", False), source, lines_of.get("closed"))
    length = (_as_length(raw["length_m"], source, lines_of.get("length_m"))
              if "length_m" in raw else None)
    columns: dict[str, np.ndarray] = {}
    lines: dict[str, list[int]] = {}
    for key, value in raw.items():
        if key in ("closed", "length_m", "description"):
            continue
        if not isinstance(value, list):
            raise _bad(source, lines_of.get(key), f"{key} must be a list of numbers")
        lines[key] = list(getattr(value, "lines", []))
        col = np.empty(len(value))
        for k, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int | float):
                where = lines[key][k] if lines[key] else None
                raise _bad(source, where, f"{key}[{k}] = {v!r} is not a number")
            col[k] = float(v)
        columns[key] = col
    return build_profile(columns, lines, closed, length, source)


def load_road(path: str | Path) -> RoadProfile:
    """Read and validate a road file (CSV or YAML, see the module docstring)."""
    path = Path(path)
    source = f"road file {str(path)!r}"
    if not path.is_file():
        raise ValueError(f"{source} does not exist (relative paths are taken from the diagram "
                         "file that sets them)")
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _load_csv(path, source)
    if suffix in (".yaml", ".yml"):
        return _load_yaml(path, source)
    raise ValueError(f"{source} must be a .csv or .yaml file, got {suffix!r}")


def plan_view(profile: RoadProfile, ds: float = 0.05) -> tuple[np.ndarray, ...]:
    """(s, X, Y, ψ): heading ψ = ∫κ ds and position X = ∫cos ψ, Y = ∫sin ψ from (0, 0, 0).

    κ is linear between rows, so ψ is integrated exactly (trapezoid per row interval) and
    the position with Simpson's rule on a grid of at most ``ds`` (error ~ds⁴·κ'²).
    """
    d = profile.distance
    n_sub = np.maximum(2, 2 * np.ceil(np.diff(d) / (2 * ds)).astype(int))
    s = np.concatenate([np.linspace(d[i], d[i + 1], n + 1)[:-1]
                        for i, n in enumerate(n_sub)] + [d[-1:]])
    k = np.interp(s, d, profile.curvature)
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * np.diff(s))])
    X = np.zeros_like(s)
    Y = np.zeros_like(s)
    # Simpson on each pair of sub-intervals (grid points 2j, 2j+1, 2j+2 share one row interval)
    h = np.diff(s)
    c, sn = np.cos(psi), np.sin(psi)
    i0 = np.arange(0, s.shape[0] - 2, 2)
    dX = (h[i0] + h[i0 + 1]) / 6 * (c[i0] + 4 * c[i0 + 1] + c[i0 + 2])
    dY = (h[i0] + h[i0 + 1]) / 6 * (sn[i0] + 4 * sn[i0 + 1] + sn[i0 + 2])
    X[i0 + 2] = np.cumsum(dX)
    Y[i0 + 2] = np.cumsum(dY)
    X[i0 + 1] = X[i0] + h[i0] / 2 * (c[i0] + c[i0 + 1])  # midpoints: trapezoid (plots only)
    Y[i0 + 1] = Y[i0] + h[i0] / 2 * (sn[i0] + sn[i0 + 1])
    return s, X, Y, psi


# --------------------------------------------------------------------------------------
# kernel
# --------------------------------------------------------------------------------------


class RoadRecord(NamedTuple):
    d: np.ndarray  # m, breakpoints
    d_index: np.ndarray  # bucket → cell of ``d`` (grid.axis_index)
    d_scale: float  # buckets per m
    mu_left: np.ndarray  # 1
    mu_right: np.ndarray  # 1
    grade: np.ndarray  # 1, tan α
    kappa: np.ndarray  # 1/m
    closed: int  # 1: closed lap
    length: float  # m
    l_f: float  # m, COG to front axle
    l_r: float  # m, COG to rear axle
    mu_previous: int  # 1: μ holds from its row on; 0: linear
    mu_const: int  # 1: μ held (previous) and both columns constant (constant_column)
    lines_const: int  # 1: grade and curvature columns constant (a straight, even road)


def constant_column(values: np.ndarray) -> bool:
    """True when every lookup of ``values`` (held or linear, at any position but nan)
    gives values[0]: every entry has the bits of the first, and it is not −0 (the linear
    value is v_i + w·(v_i+1 − v_i) = v_0 + w·0, and −0 + 0 is +0). Build time."""
    bits = np.ascontiguousarray(values, dtype=np.float64).view(np.int64)
    return bool(np.all(bits == bits[0])) and not (values[0] == 0.0
                                                  and np.signbit(values[0]))


def road_position(x: float, closed: int, length: float) -> float:
    """Position along the road of distance x: x mod length on a closed lap, else x."""
    if closed == 1:
        return x - length * math.floor(x / length)
    return x


def road_mu(p, table: np.ndarray, i: int, s: float) -> float:
    """μ of ``table`` at s in cell i of the road's breakpoints (previous or linear)."""
    if p.mu_previous == 1:
        return previous_cell(p.d, table, i, s)
    return interp1_cell(p.d, table, i, s)


def road_output(t, x, z, u, p, y):
    # constant columns (mu_const, lines_const) give their first value, as the lookups do
    s = road_position(u[0], p.closed, p.length)
    if p.mu_const == 1:
        mu_fl = p.mu_left[0]
        mu_fr = p.mu_right[0]
        mu_rl = mu_fl
        mu_rr = mu_fr
    else:
        s_f = road_position(u[0] + p.l_f, p.closed, p.length)
        s_r = road_position(u[0] - p.l_r, p.closed, p.length)
        i_f = cell(p.d, p.d_index, p.d_scale, s_f)  # one search per point (bucket index)
        i_r = cell(p.d, p.d_index, p.d_scale, s_r)
        mu_fl = road_mu(p, p.mu_left, i_f, s_f)
        mu_fr = road_mu(p, p.mu_right, i_f, s_f)
        mu_rl = road_mu(p, p.mu_left, i_r, s_r)
        mu_rr = road_mu(p, p.mu_right, i_r, s_r)
    if p.lines_const == 1 and s == s:
        grade = p.grade[0]
        kappa = p.kappa[0]
    else:
        i = cell(p.d, p.d_index, p.d_scale, s)
        grade = interp1_cell(p.d, p.grade, i, s)
        kappa = interp1_cell(p.d, p.kappa, i, s)  # before the stores: one weight for both
    y[0] = mu_fl
    y[1] = mu_fr
    y[2] = mu_rl
    y[3] = mu_rr
    y[4] = grade if grade == 0.0 else math.atan(grade)  # atan(±0) = ±0: a flat road
    y[5] = kappa
    y[6] = s


@register("vehicle.road")
class Road(Block):
    """Road by distance (thesis §3.4): μ at each wheel's contact point, grade angle and
    curvature at the COG, position s along the road (x mod L on a closed lap).

    mu_f* = μ(s + l_f), mu_r* = μ(s − (L_wb − l_f)) [1]; alpha = atan(grade(s)) [rad];
    kappa = κ(s) [1/m, left positive]. Table format and interpolation: module docstring.
    """

    class Params(BlockParams):
        file: Path = Param(description="road table, CSV or YAML (diagrams/params/roads/)")
        l_f: float = Param(unit="m", ge=0, description="COG to front axle (vehicle_ref: l_f)")
        L_wb: float = Param(unit="m", gt=0, description="wheelbase (vehicle_ref: L_wb)")
        mu_interpolation: Literal["previous", "linear"] = Param(
            "previous", description="'previous': μ holds from its row on (surface edges); "
            "'linear': μ ramps between rows")
        Ts: float | None = Param(None, unit="s", gt=0, description="sample the road every Ts "
                                 "(held between samples, e.g. the vehicle's 1 ms step); none: "
                                 "at every evaluation")

        _profile: RoadProfile | None = PrivateAttr(None)

        @model_validator(mode="after")
        def _load(self):
            if not self.l_f <= self.L_wb:
                raise ValueError(f"the COG must lie within the wheelbase: l_f = {self.l_f:g} m "
                                 f"> L_wb = {self.L_wb:g} m")
            self._profile = load_road(self.file)
            return self

        def profile(self) -> RoadProfile:
            return self._profile  # type: ignore[return-value]

    inputs = (Port("x", 1, "m", "distance travelled by the COG"),)
    outputs = (
        Port("mu_fl", 1, "1", "peak friction at the front-left contact point"),
        Port("mu_fr", 1, "1", "peak friction at the front-right contact point"),
        Port("mu_rl", 1, "1", "peak friction at the rear-left contact point"),
        Port("mu_rr", 1, "1", "peak friction at the rear-right contact point"),
        Port("alpha", 1, "rad", "grade angle at the COG (positive uphill)"),
        Port("kappa", 1, "1/m", "path curvature at the COG (left positive)"),
        Port("s", 1, "m", "position along the road (x mod lap length on a closed lap)"),
    )
    feedthrough = {name: ("x",) for name in
                   ("mu_fl", "mu_fr", "mu_rl", "mu_rr", "alpha", "kappa", "s")}

    output = staticmethod(road_output)

    def sample_time(self) -> SampleTime:
        if self.params.Ts is not None:
            return SampleTime.discrete(self.params.Ts)
        return SampleTime.inherited()

    def record(self) -> RoadRecord:
        q = self.params
        r = q.profile()
        index, scale = axis_index(r.distance)
        return RoadRecord(
            d=r.distance.copy(), d_index=index, d_scale=scale, mu_left=r.mu_left.copy(),
            mu_right=r.mu_right.copy(),
            grade=r.grade.copy(), kappa=r.curvature.copy(), closed=int(r.closed),
            length=float(r.length), l_f=float(q.l_f), l_r=float(q.L_wb - q.l_f),
            mu_previous=int(q.mu_interpolation == "previous"),
            mu_const=int(q.mu_interpolation == "previous" and constant_column(r.mu_left)
                         and constant_column(r.mu_right)),
            lines_const=int(constant_column(r.grade) and constant_column(r.curvature)),
        )
