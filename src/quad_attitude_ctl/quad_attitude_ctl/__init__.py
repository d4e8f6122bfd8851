"""Inner-loop (attitude) controllers and event triggers (pure numpy core) and the attitude_controller node."""
