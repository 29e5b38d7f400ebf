"""Electrical: inverter."""
