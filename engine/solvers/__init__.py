"""Solvers: fixed-step explicit Runge–Kutta (as Butcher tableaux) and scipy's variable-step.

``TABLEAUX`` is the one list of fixed-step methods; tests parametrise over it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tableau:
    """Explicit RK method: stages c, coefficients a (strictly lower), weights b."""

    name: str
    order: int
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray

    @property
    def stages(self) -> int:
        return len(self.b)


TABLEAUX: dict[str, Tableau] = {
    "euler": Tableau("euler", 1, np.zeros((1, 1)), np.array([1.0]), np.array([0.0])),
    "heun": Tableau(
        "heun", 2, np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([0.5, 0.5]), np.array([0.0, 1.0])
    ),
    "rk4": Tableau(
        "rk4",
        4,
        np.array([[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1.0, 0]], dtype=float),
        np.array([1, 2, 2, 1], dtype=float) / 6.0,
        np.array([0.0, 0.5, 0.5, 1.0]),
    ),
}
