"""``python -m jpsd.batch --serve PARENT_PID``: a warm world process (see :mod:`.child`)."""

import sys

from .child import serve

if len(sys.argv) != 3 or sys.argv[1] != "--serve":
    sys.exit("usage: python -m jpsd.batch --serve PARENT_PID (started by jpsd batch)")
sys.exit(serve(int(sys.argv[2])))
