"""One module per inner-loop controller; each registers itself in INNER_CONTROLLERS."""
