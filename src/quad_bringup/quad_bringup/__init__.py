"""Composition root of quad-cascade: scenarios, lockstep, Monte Carlo, graph runner, launch, the quad command."""
