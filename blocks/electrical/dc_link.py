"""Electrical: dc_link."""
