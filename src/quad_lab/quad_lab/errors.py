"""The one kind of error a ``quad`` command reports as one line and exit code 1."""


class CommandError(RuntimeError):
    """Something a command could not run (a backend, a graph, a bag): said in one line, no traceback."""
