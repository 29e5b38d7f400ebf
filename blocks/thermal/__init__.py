"""Thermal blocks: lumped-parameter thermal networks and loss models."""

from . import inverter_lptn, loss_blocks, losses, lptn, pmsm_lptn  # noqa: F401
