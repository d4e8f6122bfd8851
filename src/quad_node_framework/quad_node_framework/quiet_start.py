"""Start a node so that a signal during its start-up ends it quietly (docs/reliability.md).

A node module imports rclpy, numpy and its compiled kernels before ``run_node`` can take the
signals over; a Ctrl-C in that window would print a KeyboardInterrupt traceback and exit
non-zero. The nodes' scripts (src/*/scripts/) enter here first: this module imports only the
standard library, makes SIGINT and SIGTERM end the process with exit 0 and no output until
``run_node`` installs its own handlers (which then stop the node cleanly), and imports the node.
"""

from __future__ import annotations

import importlib
import os
import signal
from typing import Any


def _leave_quietly(signum: int, frame: Any) -> None:
    # Nothing exists yet that could need closing: no node, no context, no file written.
    os._exit(0)


def start(module: str) -> None:
    """Import module (a node module with ``main()``) and run its main, quiet on a signal meanwhile."""
    signal.signal(signal.SIGINT, _leave_quietly)
    signal.signal(signal.SIGTERM, _leave_quietly)
    importlib.import_module(module).main()
