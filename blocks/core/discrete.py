"""Core discrete blocks."""
