"""Loss-minimising torque split between N drives, tabulated at build time.

For a total wheel-torque demand D [N·m] at wheel speed ω_w [rad/s] (motor i turns at
k_i·ω_w and gives the wheel torque x_i = k_i·T_i) the split solves, for every
*configuration* S (the set of engaged motors; a motor outside S is at zero torque, or
disconnected when its parameter set allows)::

    min Σ_{i∈S} L_i(k_i·ω_w, x_i/k_i) + Σ_{i∉S} L_off,i   s.t.  Σ_{i∈S} x_i = D,
    T_min,i(k_i·ω_w) ≤ x_i/k_i ≤ T_max,i(k_i·ω_w),  x_i·D ≥ 0,
    lo ≤ (Σ_{i on axle 0} x_i)/D ≤ hi                      (axle split limits, two axles)

with L_i = P_loss + P_gear of motor i's efficiency map [W] and L_off,i = L_i(k_i·ω_w, 0)
(a motor at zero torque still has its iron and drag losses), or 0 if it can be
disconnected. Optionally (``slip``) L_i also holds the tyre slip loss of motor i's wheel,
c_i·|ω_w|·x_i² (c_i = 1/(r·C_κ): P_slip = v·F²/C_κ with F = x_i/r, v = r·ω_w, C_κ the
tyre's slip stiffness in N per unit slip): convex in x_i, so it favours even splits.
Method: on a grid of the wheel torque (step Δ = D_max/M, M = ``refine`` times the table's
half-width) each motor's loss is a vector; the optimum over a set of
motors is the min-plus convolution of their vectors (dynamic programming, exact on the
grid), combined over the two axles under the split limits; the even split x_i = D/N is a
further candidate of the configuration with every motor engaged (taken where it is lower).
The table holds, per configuration, the minimum loss and the split (x_i) on a grid of
ω_w × d, d = D/D_max(ω_w) ∈ [−1, 1] (D_max: the largest feasible demand of each sign).
Where the grid has no split, the split in proportion to the engaged motors' capabilities is
taken if it is feasible (at d = ±1: every motor at its capability); infeasible entries
have the loss :data:`INFEASIBLE` and that split.

Bilinear interpolation of a split keeps Σ x_i = d·D_max(ω_w) = D and the axle limits
(both are linear in x), so the kernel only looks up (:mod:`torque_allocation`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from blocksim.blocks.control.efficiency_map import load_efficiency_map

#: loss of an infeasible configuration [W] (finite, so interpolation stays finite)
INFEASIBLE = 1.0e9


@dataclass(frozen=True)
class MotorLoss:
    """Loss P_loss + P_gear [W] of one drive over motor speed [rad/s] × torque [N·m], and
    its capability envelope, from an efficiency-map file."""

    w: np.ndarray
    T: np.ndarray
    P: np.ndarray
    T_max: np.ndarray
    T_min: np.ndarray
    k_g: float
    source: str

    @classmethod
    def from_file(cls, path: str | Path) -> MotorLoss:
        m = load_efficiency_map(path)
        return cls(m.w, m.T, m.tables["P_loss"] + m.tables["P_gear"], m.T_max, m.T_min,
                   m.k_g, str(path))

    @cached_property
    def _interpolator(self) -> Any:
        from scipy.interpolate import RegularGridInterpolator

        return RegularGridInterpolator((self.w, self.T), self.P)

    def loss(self, w: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Bilinear interpolation of the loss, clamped to the grid (as kernels.interp2)."""
        f = self._interpolator
        w = np.clip(np.asarray(w, float), self.w[0], self.w[-1])
        T = np.clip(np.asarray(T, float), self.T[0], self.T[-1])
        w, T = np.broadcast_arrays(w, T)
        return f(np.stack([w.ravel(), T.ravel()], axis=-1)).reshape(w.shape)

    def limits(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(T_min, T_max) at motor speed |w| (linear, clamped beyond the map's speeds)."""
        a = np.abs(np.asarray(w, float))
        return np.interp(a, self.w, self.T_min), np.interp(a, self.w, self.T_max)


class AllocationTable(NamedTuple):
    """Build-time result (see the module docstring); arrays as the kernel reads them."""

    w_axis: np.ndarray  # (n_w,) wheel speed [rad/s], from 0
    d_axis: np.ndarray  # (n_d,) normalised demand in [−1, 1]
    D_pos: np.ndarray  # (n_w,) largest feasible positive demand [N·m, wheel]
    D_neg: np.ndarray  # (n_w,) largest feasible negative demand, magnitude
    configs: np.ndarray  # (n_c,) bit masks of the engaged motors (bit i: motor i)
    loss: np.ndarray  # (n_c, n_w, n_d) [W]
    x: np.ndarray  # (n_c, n_w, n_d, N) wheel torques [N·m]


def _minplus(A: np.ndarray, B: np.ndarray, mask: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """C[m] = min_{a ≤ m} A[a] + B[m − a] (optionally only where mask[m, a]); argmin a."""
    M = A.size
    m = np.arange(M)[:, None]
    a = np.arange(M)[None, :]
    ok = a <= m
    if mask is not None:
        ok = ok & mask
    S = np.where(ok, A[None, :] + B[np.clip(m - a, 0, M - 1)], np.inf)
    arg = np.argmin(S, axis=1)
    return S[np.arange(M), arg], arg


def _subset_dp(L: dict[int, np.ndarray], motors: tuple[int, ...]
               ) -> dict[tuple[int, ...], tuple[np.ndarray, np.ndarray | None]]:
    """Minimum loss of every non-empty subset of ``motors`` vs the grid index of their total
    (and the argmin of the last motor's index)."""
    out: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray | None]] = {}
    for r in range(1, len(motors) + 1):
        for sub in itertools.combinations(motors, r):
            if r == 1:
                out[sub] = (L[sub[0]], None)
            else:
                out[sub] = _minplus(L[sub[-1]], out[sub[:-1]][0])
    return out


def _backtrack(dp: dict, sub: tuple[int, ...], m: np.ndarray, out: dict[int, np.ndarray]
               ) -> None:
    """Grid indices of each motor of ``sub`` at totals ``m`` (into ``out``)."""
    while len(sub) > 1:
        a = dp[sub][1][m]
        out[sub[-1]] = a
        m = m - a
        sub = sub[:-1]
    out[sub[0]] = m


def build_allocation_table(motors: list[MotorLoss], k_g: list[float], disconnect: list[bool],
                           axle: list[int], share: tuple[float, float], n_speed: int = 33,
                           n_half: int = 40, refine: int = 5, slip: list[float] | None = None
                           ) -> AllocationTable:
    """The table over ``n_speed`` wheel speeds (0 to the lowest top speed of the maps) and
    2·``n_half`` + 1 normalised demands; ``refine`` grid steps per table step; ``slip``:
    per motor the coefficient c_i of its wheel's tyre slip loss c_i·|ω_w|·x_i² [W] (none:
    drive losses only)."""
    N = len(motors)
    k = np.asarray(k_g, float)
    c_slip = np.zeros(N) if slip is None else np.asarray(slip, float)
    lo, hi = share
    two = len(set(axle)) > 1
    groups = ([tuple(i for i in range(N) if axle[i] == a) for a in (0, 1)] if two
              else [tuple(range(N)), ()])
    w_top = min(float(m.w[-1]) / ki for m, ki in zip(motors, k, strict=True))
    w_axis = np.linspace(0.0, w_top, n_speed)
    d_axis = np.linspace(-1.0, 1.0, 2 * n_half + 1)
    M = n_half * refine
    idx_tab = np.arange(n_half + 1) * refine  # DP indices of the table's d >= 0 nodes
    configs = np.arange(1, 2**N)
    n_c = configs.size
    loss = np.full((n_c, n_speed, d_axis.size), INFEASIBLE)
    x = np.zeros((n_c, n_speed, d_axis.size, N))
    D_pos = np.zeros(n_speed)
    D_neg = np.zeros(n_speed)
    for j, ww in enumerate(w_axis):
        w_m = k * ww
        lims = [m.limits(wi) for m, wi in zip(motors, w_m, strict=True)]

        def cost(i: int, xw: np.ndarray, w_m=w_m, ww=ww) -> np.ndarray:
            """Loss of motor i [W] at wheel torque xw: its map and its tyre's slip."""
            return motors[i].loss(w_m[i], xw / k[i]) + c_slip[i] * abs(ww) * xw * xw

        L_off = np.array([0.0 if disconnect[i] else float(motors[i].loss(w_m[i], 0.0))
                          for i in range(N)])
        for sign in (1.0, -1.0):
            cap = np.array([max(sign * lims[i][1 if sign > 0 else 0], 0.0) * k[i]
                            for i in range(N)])  # wheel-torque capability magnitude
            cap_g = [cap[list(g)].sum() for g in groups]
            D_max = cap.sum()
            if two:
                if lo > 0:
                    D_max = min(D_max, cap_g[0] / lo)
                if hi < 1:
                    D_max = min(D_max, cap_g[1] / (1.0 - hi))
            (D_pos if sign > 0 else D_neg)[j] = D_max
            step = D_max / M if D_max > 0 else 0.0
            grid = np.arange(M + 1) * step
            L = {}
            for i in range(N):
                Li = cost(i, sign * grid)
                L[i] = np.where(grid <= cap[i] * (1 + 1e-12), Li, np.inf)
            dps = [_subset_dp(L, g) for g in groups]
            cols = n_half + np.arange(n_half + 1) if sign > 0 else n_half - np.arange(n_half + 1)
            d_abs = idx_tab / M  # |d| of the table nodes of this sign
            for c, mask_bits in enumerate(configs):
                S = tuple(i for i in range(N) if mask_bits >> i & 1)
                parts = [tuple(i for i in g if i in S) for g in groups]
                off = float(sum(L_off[i] for i in range(N) if i not in S))
                best, mi = _combine(dps, parts, two, lo, hi, M)
                tot = best[idx_tab] + off
                idx: dict[int, np.ndarray] = {}
                for g, part in enumerate(parts):
                    if part:
                        _backtrack(dps[g], part, mi[g][idx_tab], idx)
                xs = np.zeros((n_half + 1, N))
                for i, a in idx.items():
                    xs[:, i] = sign * a * step
                if len(S) == N:  # the even split is a candidate of the full configuration
                    x_even = sign * d_abs * D_max / N
                    ok = np.all(np.abs(x_even[:, None]) <= cap[None, :] * (1 + 1e-12), axis=1)
                    if two:
                        f = len(groups[0]) / N
                        ok &= (f >= lo - 1e-12) & (f <= hi + 1e-12)
                    P_even = sum(cost(i, x_even) for i in range(N))
                    take = ok & (P_even <= tot * (1.0 + 1e-3))  # even unless 0.1 % worse
                    tot = np.where(take, P_even, tot)
                    xs[take] = x_even[take, None]
                # where the grid has no split (e.g. every motor at its capability): the
                # split in proportion to the engaged motors' capabilities, if it is feasible
                share_cap = cap * np.array([i in S for i in range(N)])
                if share_cap.sum() > 0:
                    prop = share_cap / share_cap.sum()
                    miss = ~np.isfinite(tot)
                    xs[miss] = sign * d_abs[miss, None] * D_max * prop[None, :]
                    f = prop[list(groups[0])].sum()
                    ok = miss & (d_abs * D_max <= share_cap.sum() * (1 + 1e-12))
                    if two:
                        ok &= (f >= lo - 1e-12) & (f <= hi + 1e-12)
                    P_prop = off + sum(cost(i, xs[:, i]) for i in S)
                    tot = np.where(ok, P_prop, tot)
                feas = np.isfinite(tot)
                loss[c, j, cols] = np.where(feas, tot, INFEASIBLE)
                x[c, j, cols] = xs
    return AllocationTable(w_axis, d_axis, D_pos, D_neg, configs.astype(float), loss, x)


def _combine(dps: list[dict], parts: list[tuple[int, ...]], two: bool, lo: float, hi: float,
             M: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Best loss vs the total's grid index over the two axles' engaged motors, within the
    split limits; the grid index of each axle's total."""
    m = np.arange(M + 1)
    front, rear = parts
    if not two or not rear:
        if not front:
            return np.full(M + 1, np.inf), [m, m]
        best = dps[0][front][0].copy()
        if two and hi < 1.0:  # the whole demand on axle 0
            best[1:] = np.inf
        return best, [m, np.zeros_like(m)]
    if not front:
        best = dps[1][rear][0].copy()
        if lo > 0.0:
            best[1:] = np.inf
        return best, [np.zeros_like(m), m]
    a = m[None, :]
    tot = np.maximum(m[:, None], 1)
    mask = (a >= lo * tot - 1e-9) & (a <= hi * tot + 1e-9)
    mask[0, 1:] = False
    best, arg = _minplus(dps[0][front][0], dps[1][rear][0], mask)
    return best, [arg, m - arg]
