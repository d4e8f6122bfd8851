"""Fault injectors and soak drivers the tests and benches use; not part of the installed product."""
