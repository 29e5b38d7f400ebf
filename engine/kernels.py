"""Numeric helpers for block kernels: pure, allocation-free and numba-compatible.

Block kernels call these like any function; the numba backend compiles them with the
kernel. Axes are strictly increasing float64 arrays; lookups clamp outside the grid.
"""

from __future__ import annotations

import math

import numpy as np


def clamp(v: float, lower: float, upper: float) -> float:
    """min(max(v, lower), upper) for lower ≤ upper, as branches (cheap when not limiting)."""
    if v > upper:
        return upper
    if v < lower:
        return lower
    return v


def find_interval(axis: np.ndarray, v: float) -> int:
    """Index i with axis[i] <= v < axis[i+1], clamped to [0, len(axis) - 2]."""
    n = axis.shape[0]
    if v <= axis[0]:
        return 0
    if v >= axis[n - 1]:
        return n - 2
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if axis[mid] <= v:
            lo = mid
        else:
            hi = mid
    return lo


def interp1(axis: np.ndarray, values: np.ndarray, v: float) -> float:
    """Linear interpolation of ``values`` over ``axis`` at ``v``, clamped at the ends."""
    if axis.shape[0] == 1 or v <= axis[0] or v >= axis[axis.shape[0] - 1]:
        return interp1_cell(axis, values, 0, v)  # an end value: no search
    return interp1_cell(axis, values, find_interval(axis, v), v)


def interp1_cell(axis: np.ndarray, values: np.ndarray, i: int, v: float) -> float:
    """:func:`interp1` of ``values`` at v, given the cell i = find_interval(axis, v).

    The same comparisons and arithmetic as interp1, so the same bits. The cell may come
    from a faster search than the bisection (a bucket index:
    :func:`blocksim.blocks.electrical.grid.cell` returns find_interval's cell in O(1)),
    and several tables on one axis share one search.
    """
    if axis.shape[0] == 1:
        return values[0]
    if v <= axis[0]:
        return values[0]
    if v >= axis[axis.shape[0] - 1]:
        return values[axis.shape[0] - 1]
    w = (v - axis[i]) / (axis[i + 1] - axis[i])
    return values[i] + w * (values[i + 1] - values[i])


def previous_cell(axis: np.ndarray, values: np.ndarray, i: int, v: float) -> float:
    """values[i] for axis[i] <= v < axis[i+1], the end values held outside the axis,
    given the cell i = find_interval(axis, v) (a zero-order hold table, as interp1_cell)."""
    if v >= axis[axis.shape[0] - 1]:
        return values[axis.shape[0] - 1]
    return values[i]


def sat_ratio(v: float, eps: float) -> float:
    """min(max(v/eps, −1), 1) for eps > 0, without the division where it saturates.

    Bitwise the clamped quotient: v ≥ eps gives v/eps ≥ 1 (rounding is monotonic and
    eps/eps = 1), so 1 either way; likewise −1 for v ≤ −eps; nan takes the division."""
    if v >= eps:
        return 1.0
    if v <= -eps:
        return -1.0
    return min(max(v / eps, -1.0), 1.0)


def sin0(a: float) -> float:
    """math.sin(a), without the call at a = ±0 (sin ±0 = ±0 exactly): a flat road's grade."""
    return a if a == 0.0 else math.sin(a)


def cos0(a: float) -> float:
    """math.cos(a), without the call at a = ±0 (cos ±0 = 1 exactly)."""
    return 1.0 if a == 0.0 else math.cos(a)


def interp2(ax0: np.ndarray, ax1: np.ndarray, table: np.ndarray, v0: float, v1: float) -> float:
    """Bilinear interpolation of ``table[i0, i1]`` at (v0, v1), clamped to the grid."""
    c0 = min(max(v0, ax0[0]), ax0[ax0.shape[0] - 1])
    c1 = min(max(v1, ax1[0]), ax1[ax1.shape[0] - 1])
    return interp2_extrap(ax0, ax1, table, c0, c1)


def interp2_extrap(ax0: np.ndarray, ax1: np.ndarray, table: np.ndarray, v0: float,
                   v1: float) -> float:
    """Bilinear interpolation of ``table[i, j]``; the edge cells extend linearly outside."""
    i = find_interval(ax0, v0)
    j = find_interval(ax1, v1)
    w0 = (v0 - ax0[i]) / (ax0[i + 1] - ax0[i])
    w1 = (v1 - ax1[j]) / (ax1[j + 1] - ax1[j])
    a = table[i, j] + w1 * (table[i, j + 1] - table[i, j])
    b = table[i + 1, j] + w1 * (table[i + 1, j + 1] - table[i + 1, j])
    return a + w0 * (b - a)


def check_axis(name: str, axis: np.ndarray) -> None:
    """Build-time check of a breakpoint vector; raises ValueError saying what is wrong."""
    axis = np.asarray(axis, dtype=float)
    if axis.ndim != 1 or axis.shape[0] < 2:
        raise ValueError(
            f"{name} must be a vector of at least 2 breakpoints, got shape {axis.shape}"
        )
    if not np.all(np.isfinite(axis)):
        raise ValueError(f"{name} has non-finite breakpoints")
    bad = np.nonzero(np.diff(axis) <= 0)[0]
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"{name} must be strictly increasing, but element {k + 1} ({axis[k + 1]:g}) "
            f"follows {axis[k]:g}"
        )
