"""Thermal: pmsm_lptn."""
