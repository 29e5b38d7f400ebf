"""electrical blocks."""
