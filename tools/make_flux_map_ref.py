"""Write the shipped reference flux map and its figures.

    python tools/make_flux_map_ref.py            # diagrams/params/flux_map_ref.npz
    python tools/make_flux_map_ref.py --figures  # and docs/figures/flux_map_*.png

The map is :func:`blocksim.blocks.electrical.flux_map.reference_flux_map` (the saturation
model and its coefficients are documented in docs/flux_maps.md); a unit test checks that
the shipped file equals what this script writes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from blocksim.blocks.electrical.flux_map import FluxMap, reference_flux_map

ROOT = Path(__file__).resolve().parents[1]
NPZ = ROOT / "diagrams" / "params" / "flux_map_ref.npz"
FIG = ROOT / "docs" / "figures"
I_RATED = 303.0  # A, MTPA current for 190 N*m on this map (docs/flux_maps.md)


def figures(m: FluxMap, folder: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    out = []
    # 1. maps psi_d(i_d, i_q), psi_q(i_d, i_q) as contour plots with the rated-current circle
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    I_d, I_q = np.meshgrid(m.i_d, m.i_q, indexing="ij")
    th = np.linspace(0, 2 * np.pi, 200)
    for ax, tab, name in ((axs[0], m.psi_d, r"$\psi_d$"), (axs[1], m.psi_q, r"$\psi_q$")):
        cs = ax.contourf(I_d, I_q, tab, levels=21, cmap="viridis")
        ax.contour(I_d, I_q, tab, levels=21, colors="k", linewidths=0.3)
        ax.plot(I_RATED * np.cos(th), I_RATED * np.sin(th), "w--", lw=1)
        fig.colorbar(cs, ax=ax, label=f"{name} (Wb)")
        ax.set_xlabel(r"$i_d$ (A)")
        ax.set_ylabel(r"$i_q$ (A)")
        ax.set_title(f"{name}($i_d$, $i_q$)")
        ax.set_aspect("equal")
    p = folder / "flux_map_psi.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    out.append(p)
    # 2. flux-linkage curves along each axis, with the secant (apparent) and tangent
    #    (incremental) inductance at one operating point (thesis Fig 2.3)
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    ax = axs[0]
    iq = np.linspace(0, m.i_q[-1], 301)
    for i_d0 in (-300.0, 0.0):
        ax.plot(iq, m.psi(i_d0, iq)[1], label=rf"$\psi_q$ at $i_d$ = {i_d0:.0f} A")
    op = 300.0
    psi_op = float(m.psi(0.0, op)[1])
    L_qi = float(m.incremental_inductances(0.0, op)[3])
    L_qa = float(m.apparent_inductances(0.0, op)[1])
    ax.plot([0, op * 1.6], [0, L_qa * op * 1.6], "k--", lw=1,
            label=f"secant: $L_{{qa}}$ = {L_qa * 1e3:.3f} mH")
    xs = np.array([op - 150, op + 200])
    ax.plot(xs, psi_op + L_qi * (xs - op), "r-.", lw=1,
            label=f"tangent: $L_{{qi}}$ = {L_qi * 1e3:.3f} mH")
    ax.plot([op], [psi_op], "ko")
    ax.set_xlabel(r"$i_q$ (A)")
    ax.set_ylabel(r"$\psi_q$ (Wb)")
    ax.set_title(r"q axis: apparent vs incremental inductance at $i_q$ = 300 A")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = axs[1]
    id_ = np.linspace(m.i_d[0], m.i_d[-1], 301)
    for i_q0 in (0.0, 300.0, 600.0):
        ax.plot(id_, m.psi(id_, i_q0)[0], label=rf"$\psi_d$ at $i_q$ = {i_q0:.0f} A")
    ax.axhline(m.psi_f, color="k", lw=0.5)
    ax.set_xlabel(r"$i_d$ (A)")
    ax.set_ylabel(r"$\psi_d$ (Wb)")
    ax.set_title("d axis: magnet flux and cross-saturation")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    p = folder / "flux_map_curves.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    out.append(p)
    # 3. apparent vs incremental inductance surfaces over the map (thesis Fig 2.4)
    L_dd, L_dq, L_qd, L_qq = m.inductance_tables()
    L_da, L_qa = m.apparent_tables()
    fig = plt.figure(figsize=(11, 8.5), constrained_layout=True)
    for k, (tab, title) in enumerate((
        (L_dd, r"incremental $L_{di} = \partial\psi_d/\partial i_d$"),
        (L_da, r"apparent $L_{da} = (\psi_d - \psi_d(0, i_q))/i_d$"),
        (L_qq, r"incremental $L_{qi} = \partial\psi_q/\partial i_q$"),
        (L_qa, r"apparent $L_{qa} = (\psi_q - \psi_q(i_d, 0))/i_q$"),
    )):
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        ax.plot_surface(I_d, I_q, tab * 1e3, cmap="viridis", linewidth=0, antialiased=True)
        ax.set_xlabel(r"$i_d$ (A)")
        ax.set_ylabel(r"$i_q$ (A)")
        ax.set_zlabel("mH")
        ax.set_title(title, fontsize=10)
        ax.view_init(elev=25, azim=-130)
    p = folder / "flux_map_inductances.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    out.append(p)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", action="store_true", help="also write docs/figures/*.png")
    args = ap.parse_args()
    m = reference_flux_map()
    m.save_npz(NPZ)
    print(f"wrote {NPZ.relative_to(ROOT)} ({m.i_d.size} x {m.i_q.size} points)")
    if args.figures:
        for p in figures(m, FIG):
            print(f"wrote {p.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
