"""Shared pieces of the benchmark scripts: the workloads as diagrams, timing helpers.

Not a test module (pytest collects only ``test_*.py``); run the ``bench_*.py`` scripts.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

# W1 "PI current loop" (issue 3): L·di/dt = u − R·i, discrete PI at 62.5 µs with ZOH
W1 = {"L": 1.3e-3, "R": 0.0267, "kp": 1.95, "ki": 2925.0, "Ts": 62.5e-6, "h": 62.5e-6,
      "t_step": 1e-3, "i_ref": 100.0}


def w1_diagram(t_end: float = 1.0, log_interval: float | None = None) -> dict[str, Any]:
    """Step reference → error sum → discrete PI (Euler, held) → plant as a first-order lag.

    The plant L·di/dt = u − R·i is linear.first_order with τ = L/R and K = 1/R.
    """
    p = W1
    return {
        "blocksim": 1,
        "description": "W1 PI current loop",
        "blocks": {
            "ref": {"type": "sources.step",
                    "params": {"t_step": p["t_step"], "initial": 0.0, "final": p["i_ref"]}},
            "err": {"type": "math.sum", "params": {"signs": "+-"}},
            "pi": {"type": "discrete.pi",
                   "params": {"Ts": p["Ts"], "kp": p["kp"], "ki": p["ki"],
                              "anti_windup": "none"}},
            "plant": {"type": "linear.first_order",
                      "params": {"tau": p["L"] / p["R"], "K": 1.0 / p["R"]}},
        },
        "connections": ["ref.y -> err.u1", "plant.y -> err.u2", "err.y -> pi.e",
                        "pi.y -> plant.u"],
        "solver": {"method": "rk4", "step": p["h"], "t_end": t_end},
        "log": {"interval": log_interval or p["h"], "signals": ["plant.y", "pi.y"]},
    }


def w2_diagram(n: int, t_end: float = 1.0) -> dict[str, Any]:
    """N unit gains in series, then an integrator, fed back through a gain of −1."""
    blocks: dict[str, Any] = {
        "int": {"type": "linear.integrator", "params": {"x0": 1.0}},
        "fb": {"type": "math.gain", "params": {"k": -1.0}},
    }
    conns = ["int.y -> fb.u"]
    prev = "fb"
    for i in range(n):
        blocks[f"g{i}"] = {"type": "math.gain", "params": {"k": 1.0}}
        conns.append(f"{prev}.y -> g{i}.u")
        prev = f"g{i}"
    conns.append(f"{prev}.y -> int.u")
    return {"blocksim": 1, "description": f"W2 chain N={n}", "blocks": blocks,
            "connections": conns,
            "solver": {"method": "euler", "step": 1e-4, "t_end": t_end},
            "log": {"interval": 1e-3, "signals": ["int.y"]}}


def timed(fn: Callable[[], Any], runs: int = 5, warmup: int = 1,
          min_time: float = 0.5) -> dict[str, float]:
    """Median, min and max wall time of at least ``runs`` calls after ``warmup`` calls.

    Sub-millisecond calls are repeated until ``min_time`` seconds have passed, so that
    their median does not hang on a handful of samples of a noisy machine.
    """
    for _ in range(warmup):
        fn()
    ts: list[float] = []
    start = time.perf_counter()
    while len(ts) < runs or time.perf_counter() - start < min_time:
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return {"median": statistics.median(ts), "min": min(ts), "max": max(ts), "runs": len(ts)}


def spread(t: dict[str, float]) -> str:
    m = t["median"]
    return f"{100 * (t['min'] / m - 1):+.0f}/{100 * (t['max'] / m - 1):+.0f} %"


def table(rows: list[list[str]], header: list[str]) -> str:
    cols = [header, *rows]
    w = [max(len(r[i]) for r in cols) for i in range(len(header))]
    line = "  ".join(h.ljust(w[i]) for i, h in enumerate(header))
    out = [line, "-" * len(line)]
    out += ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    return "\n".join(out)


# --- workloads of bench_compile.py (first-compile time) ------------------------------------
_DIAGRAMS = __import__("pathlib").Path(__file__).parents[2] / "diagrams"


def _absolute_subsystems(d: dict[str, Any], base: Any) -> dict[str, Any]:
    """A diagram dict whose subsystem paths are absolute (a dict has no folder of its own)."""
    for spec in d["blocks"].values():
        if "subsystem" in spec:
            spec["subsystem"] = str((base / spec["subsystem"]).resolve())
    d.pop("plot", None)
    return d


def case1_plus_gain() -> dict[str, Any]:
    """Thesis case 1 with one more gain: a new diagram of block types compiled once."""
    from blocksim.yamlio import load_yaml

    path = _DIAGRAMS / "thesis" / "case1_pmsm_models.yaml"
    d = _absolute_subsystems(dict(load_yaml(path)), path.parent)
    d["blocks"]["extra_gain"] = {"type": "math.gain", "params": {"k": 2.0}}
    d["connections"] = [*d["connections"], "error1.y -> extra_gain.u"]
    return d


def vehicle_diagram() -> dict[str, Any]:
    """A vehicle-size diagram: the shipped chassis (autobody, four wheels and tyres) driven
    at the rear wheels by two detailed drives (drive.yaml) in torque mode."""
    sub = _DIAGRAMS / "subsystems"
    blocks: dict[str, Any] = {
        "T_ref": {"type": "sources.step", "params": {"t_step": 0.01, "final": 60.0}},
        "zero": {"type": "sources.constant", "params": {"value": 0.0}},
        "mu": {"type": "sources.constant", "params": {"value": 1.0}},
        "rho": {"type": "sources.constant", "params": {"value": 1.2}},
        "drive_rl": {"subsystem": str(sub / "drive.yaml"),
                     "params": {"dc_link.ideal": True}},
        "drive_rr": {"subsystem": str(sub / "drive.yaml"),
                     "params": {"dc_link.ideal": True}},
        "k_rl": {"type": "math.gain", "params": {"k": 10.0}},
        "k_rr": {"type": "math.gain", "params": {"k": 10.0}},
        "car": {"subsystem": str(sub / "chassis.yaml"),
                "params": {"wheel_rl.speed": "external", "wheel_rr.speed": "external"}},
    }
    conns = [
        "T_ref.y -> drive_rl.T_ref, drive_rr.T_ref",
        "zero.y -> drive_rl.w_ref, drive_rr.w_ref, car.T_drive_fl, car.T_drive_fr, "
        "car.T_brake_fl, car.T_brake_fr, car.T_brake_rl, car.T_brake_rr, car.alpha, "
        "car.v_wind",
        "mu.y -> car.mu_fl, car.mu_fr, car.mu_rl, car.mu_rr",
        "rho.y -> car.rho",
        "drive_rl.T_e -> k_rl.u", "drive_rr.T_e -> k_rr.u",
        "k_rl.y -> car.T_drive_rl", "k_rr.y -> car.T_drive_rr",
        "drive_rl.w_w -> car.w_ext_rl", "drive_rr.w_w -> car.w_ext_rr",
        "car.T_load_rl -> drive_rl.T_w", "car.T_load_rr -> drive_rr.T_w",
    ]
    return {"blocksim": 1, "description": "vehicle-size: chassis + two detailed drives",
            "blocks": blocks, "connections": conns,
            "solver": {"method": "rk4", "step": 31.25e-6, "t_end": 1.0},
            "log": {"interval": 1e-3, "signals": ["car.v", "drive_rl.T_e", "drive_rr.w_M"]}}


#: block types of the mixed diagrams: (type, params, inputs); each has one output y
_MIXED = [
    ("math.gain", {"k": 0.5}, ["u"]),
    ("math.sum", {"signs": "+-"}, ["u1", "u2"]),
    ("linear.first_order", {"tau": 0.01}, ["u"]),
    ("math.saturation", {"lower": -1.0, "upper": 1.0}, ["u"]),
    ("discrete.pi", {"Ts": 1e-3, "kp": 0.1, "ki": 1.0}, ["e"]),
    ("math.product", {"ops": "**"}, ["u1", "u2"]),
    ("discrete.unit_delay", {"Ts": 1e-3}, ["u"]),
    ("math.abs", {}, ["u"]),
    # (not linear.integrator: its output is in u's unit times s, and the random wiring
    # would add it to dimensionless signals, which the unit check rejects)
    ("linear.transfer_function", {"num": [1.0], "den": [1e-4, 0.01, 1.0]}, ["u"]),
    ("math.minmax", {"op": "max"}, ["u1", "u2"]),
    ("lookup.table_1d", {"breakpoints": [-1.0, 0.0, 1.0], "values": [0.0, 0.5, 2.0]}, ["u"]),
    ("math.sign", {}, ["u"]),
]


def mixed_diagram(n: int, seed: int = 1) -> dict[str, Any]:
    """n blocks of the types above, each input fed by an earlier block (a random DAG)."""
    import random

    rnd = random.Random(seed)
    blocks: dict[str, Any] = {"src": {"type": "sources.sine",
                                      "params": {"amplitude": 1.0, "frequency": 5.0}}}
    conns = []
    names = ["src"]
    for i in range(n - 1):
        typ, params, inputs = _MIXED[i % len(_MIXED)]
        name = f"b{i}"
        blocks[name] = {"type": typ, "params": dict(params)}
        for port in inputs:
            conns.append(f"{rnd.choice(names[-50:])}.y -> {name}.{port}")
        names.append(name)
    return {"blocksim": 1, "description": f"mixed N={n}", "blocks": blocks,
            "connections": conns, "solver": {"method": "rk4", "step": 1e-4, "t_end": 1.0},
            "log": {"interval": 1e-3, "signals": [f"{names[-1]}.y"]}}


def workload(name: str) -> Any:
    """A benchmark workload by name: W1, W2:<N>, case1, case1+gain, vehicle, mixed:<N>, or
    the path of a diagram file."""
    if name == "W1":
        return w1_diagram()
    if name.startswith("W2:"):
        return w2_diagram(int(name[3:]))
    if name == "case1":
        return str(_DIAGRAMS / "thesis" / "case1_pmsm_models.yaml")
    if name == "case1+gain":
        return case1_plus_gain()
    if name == "vehicle":
        return vehicle_diagram()
    if name.startswith("mixed:"):
        return mixed_diagram(int(name[6:]))
    if name.endswith(".yaml"):
        return name
    raise ValueError(f"unknown workload {name!r}")
