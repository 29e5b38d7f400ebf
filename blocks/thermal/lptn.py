"""Thermal: lptn."""
