"""Thermal: inverter_lptn."""
