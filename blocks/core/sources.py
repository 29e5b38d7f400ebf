"""Core sources blocks."""
