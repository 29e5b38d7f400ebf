"""Core logic blocks."""
