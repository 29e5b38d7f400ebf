"""Helpers for the thermal-library tests: run block kernels by hand, compiled or not."""

from __future__ import annotations

import numpy as np
import pytest


class KernelRunner:
    """Call a block's kernels with engine-like arrays (x, z slices, u, y)."""

    def __init__(self, block, kernels=None):
        self.block = block
        self.p = block.record()
        self.out = kernels.get("output") if kernels else type(block).output
        self.der = kernels.get("derivative") if kernels else type(block).derivative
        self.upd = kernels.get("update") if kernels else type(block).update
        self.ny = sum(port.width for port in block.output_ports())
        self.x = block.initial_cstates().astype(float)
        self.z = block.initial_dstates().astype(float)

    def output(self, u, t=0.0, x=None, z=None):
        y = np.zeros(self.ny)
        self.out(t, self.x if x is None else x, self.z if z is None else z,
                 np.asarray(u, dtype=float), self.p, y)
        return y

    def derivative(self, x, u, t=0.0):
        dx = np.zeros(len(x))
        self.der(t, np.asarray(x, dtype=float), self.z, np.asarray(u, dtype=float), self.p, dx)
        return dx

    def update(self, u, t=0.0):
        self.upd(t, self.x, self.z, np.asarray(u, dtype=float), self.p)


def compare_runners(py, nb, u, x, updates: int = 3) -> None:
    """Runner ``nb`` (compiled kernels) equals ``py`` (plain): output and derivative at
    (u, x), then z after ``updates`` updates with input u."""
    u = np.asarray(u, dtype=float)
    np.testing.assert_array_equal(nb.output(u, x=x), py.output(u, x=x))
    np.testing.assert_array_equal(nb.derivative(x, u), py.derivative(x, u))
    for _ in range(updates):
        py.update(u)
        nb.update(u)
    np.testing.assert_array_equal(nb.z, py.z)


def rk4(f, x0, h, n):
    """Classical RK4 for dx/dt = f(x); returns the states at 0, h, ..., n·h."""
    xs = [np.asarray(x0, dtype=float)]
    x = xs[0]
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs.append(x)
    return np.array(xs)


@pytest.fixture(scope="session")
def lptn_compiled(njit_tree):
    """The LPTN kernels compiled once with numba (shared by every network block)."""
    from blocksim.blocks.thermal import lptn

    return {name: njit_tree(getattr(lptn, f"lptn_{name}"))
            for name in ("output", "derivative", "update")}


@pytest.fixture(scope="session")
def Runner():
    return KernelRunner


@pytest.fixture(scope="session")
def integrate_rk4():
    return rk4


@pytest.fixture(scope="session")
def compare_compiled():
    """compare_compiled(py_runner, nb_runner, u, x): compiled == plain kernels."""
    return compare_runners
