"""mechanical blocks."""
