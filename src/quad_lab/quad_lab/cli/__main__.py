"""``python -m quad_lab.cli``: what the ``quad`` wrapper runs."""

import sys

from quad_lab.cli import main

sys.exit(main())
