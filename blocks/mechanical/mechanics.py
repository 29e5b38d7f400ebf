"""Mechanical: mechanics."""
