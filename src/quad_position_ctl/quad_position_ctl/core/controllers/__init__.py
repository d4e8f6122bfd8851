"""One module per outer-loop controller; each registers itself in OUTER_CONTROLLERS."""
