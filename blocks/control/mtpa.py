"""Control: mtpa."""
