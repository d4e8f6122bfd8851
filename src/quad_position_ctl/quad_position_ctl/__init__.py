"""Outer-loop (position) controllers and references (pure numpy core) and the position_controller node."""
