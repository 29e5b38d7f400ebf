"""``blocksim capability``: maximum torque and power versus speed (thesis Fig 3.3).

For a machine parameter file (``parameters:`` with p, R_s, psi_f, L_d, L_q, T_rated —
e.g. diagrams/params/machine_ref.yaml), a DC voltage and a current limit, it prints
the curve computed by :func:`blocksim.blocks.control.mtpa.capability_curve` (steady
state with R_s, |i| ≤ i_max, |v| ≤ margin·v_dc/√3), and writes it as CSV and/or a figure.
Registered as a subcommand through the ``blocksim.commands`` entry point.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("capability", help="max torque/power vs speed of a machine")
    p.add_argument("params", help="machine parameter file (YAML with `parameters:`)")
    p.add_argument("--v-dc", type=float, default=360.0, help="DC voltage (V), default 360")
    p.add_argument(
        "--i-max", type=float, help="current limit (A); default: MTPA current of the file's T_rated"
    )
    p.add_argument("--margin", type=float, default=1.0, help="fraction of v_dc/√3 usable")
    p.add_argument("--flux-map", help="flux-map file, or 'reference' for the shipped map")
    p.add_argument("--rpm-max", type=float, default=12000.0)
    p.add_argument("--points", type=int, default=49)
    p.add_argument("--csv", help="write rpm, torque, power to this CSV file")
    p.add_argument("-o", "--output", help="figure file (e.g. capability.png)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from blocksim.model import load_parameters

    from .mtpa import capability_from_params

    params = load_parameters(args.params)
    rpm = np.linspace(0.0, args.rpm_max, args.points)
    flux_map = args.flux_map
    if flux_map and flux_map != "reference":
        flux_map = str(Path(flux_map).resolve())
    curve = capability_from_params(params, args.v_dc, rpm, args.i_max, args.margin, flux_map)
    print(f"i_max = {curve['i_max']:.2f} A, v_dc = {args.v_dc:g} V, margin {args.margin:g}")
    print(f"{'rpm':>8} {'T_max (N·m)':>12} {'P_max (kW)':>11}")
    for n, t, pw in zip(curve["rpm"], curve["T_max"], curve["P_max"], strict=True):
        print(f"{n:8.0f} {t:12.2f} {pw / 1e3:11.2f}")
    if args.csv:
        table = np.column_stack([curve["rpm"], curve["T_max"], curve["P_max"]])
        np.savetxt(args.csv, table, delimiter=",", header="rpm,T_max_Nm,P_max_W", comments="")
        print(f"wrote {args.csv}")
    if args.output:
        _figure(curve, args, Path(args.output))
        print(f"wrote {args.output}")
    return 0


def _figure(curve: dict, args: argparse.Namespace, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(curve["rpm"], curve["T_max"], label="max torque")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("torque (N·m)")
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(curve["rpm"], np.asarray(curve["P_max"]) / 1e3, color="C1", label="max power")
    ax2.set_ylabel("power (kW)")
    ax.set_title(
        f"Capability: {Path(args.params).name}, {args.v_dc:g} V, i_max {curve['i_max']:.0f} A",
        fontsize=10,
    )
    fig.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
