"""Control: speed_control."""
