"""Fixtures of the mechanical-block tests: numba compilation of kernels with their helpers."""

from __future__ import annotations

import types

import numba
import pytest

_DONE: dict = {}


def _njit_tree(fn):
    """numba.njit of ``fn`` with every plain module-level blocksim function it calls compiled."""
    if fn in _DONE:
        return _DONE[fn]
    g = dict(fn.__globals__)
    for name in fn.__code__.co_names:
        obj = g.get(name)
        if isinstance(obj, types.FunctionType) and obj.__module__.startswith("blocksim"):
            g[name] = _njit_tree(obj)
    clone = types.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)
    _DONE[fn] = numba.njit(clone)
    return _DONE[fn]


@pytest.fixture(scope="session")
def njit_tree():
    """njit_tree(kernel) → compiled kernel (helpers compiled too, cached per session)."""
    return _njit_tree
