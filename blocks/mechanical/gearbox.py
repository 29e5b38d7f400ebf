"""Mechanical: gearbox."""
