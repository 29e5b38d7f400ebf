"""Electrical: flux_map."""
