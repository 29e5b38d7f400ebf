"""Electrical: device_losses."""
