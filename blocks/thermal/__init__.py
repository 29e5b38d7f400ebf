"""thermal blocks."""
