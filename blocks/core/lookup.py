"""Core lookup blocks."""
