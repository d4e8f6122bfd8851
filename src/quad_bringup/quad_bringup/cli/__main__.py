"""``python -m quad_bringup.cli``: what the ``quad`` wrapper runs."""

import sys

from . import main

sys.exit(main())
