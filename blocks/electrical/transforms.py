"""Electrical: transforms."""
