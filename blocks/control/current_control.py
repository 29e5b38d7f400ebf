"""Control: current_control."""
