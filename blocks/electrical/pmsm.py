"""Electrical: pmsm."""
