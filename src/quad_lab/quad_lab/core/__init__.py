"""Pure numpy composition: scenarios and the lockstep simulator."""
