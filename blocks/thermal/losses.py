"""Loss models shared by the machine blocks and the thermal library (kernel-callable).

Copper loss (thesis eq 2.22) with a temperature-dependent resistance:
    R_s(T) = R_s20 · (1 + α_Cu·(T − 20 °C))                       [Ω, T in °C]
    P_cu   = 3/2 · (i_d² + i_q²) · R_s(T)                         [W, amplitude-invariant dq]
Iron loss frequency scaling (thesis eq 2.23):
    P_fe(i_d, i_q, f) = f·(k_h + f·k_c) / (f_base·(k_h + f_base·k_c)) · P_fe,base(i_d, i_q)
"""

from __future__ import annotations

ALPHA_CU = 3.93e-3  # 1/K, temperature coefficient of annealed copper near 20 °C (IEC 60028)


def resistance_at(r_20: float, alpha: float, temperature_c: float) -> float:
    """R(T) = R_20·(1 + α·(T − 20 °C))  [Ω]."""
    return r_20 * (1.0 + alpha * (temperature_c - 20.0))


def copper_loss(i_d: float, i_q: float, r_s: float) -> float:
    """P_cu = 1.5·(i_d² + i_q²)·R_s  [W] (eq 2.22, amplitude-invariant currents)."""
    return 1.5 * (i_d * i_d + i_q * i_q) * r_s


def iron_loss_scale(f: float, k_h: float, k_c: float, f_base: float) -> float:
    """Factor f·(k_h + f·k_c) / (f_base·(k_h + f_base·k_c)) of eq 2.23 (uses |f|)."""
    fa = abs(f)
    return fa * (k_h + fa * k_c) / (f_base * (k_h + f_base * k_c))
