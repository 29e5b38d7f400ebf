"""Core sinks blocks."""
