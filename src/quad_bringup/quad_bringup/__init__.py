"""Composition root of quad-cascade: scenarios, lockstep simulator, graph runner, monitor, launch files and the quad command."""
