"""Core routing blocks."""
