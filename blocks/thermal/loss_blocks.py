"""Thermal: loss_blocks."""
