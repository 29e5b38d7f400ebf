"""control blocks."""
