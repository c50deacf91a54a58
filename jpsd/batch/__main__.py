"""``python -m jpsd.batch TASK.json RESULT.json PARENT_PID``: one world, in its own process."""

import sys

from .task import child_main

sys.exit(child_main(sys.argv[1:]))
