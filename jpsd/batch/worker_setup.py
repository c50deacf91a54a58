"""Dask preload for the workers of a LocalCluster that ``jpsd batch`` starts.

A Ctrl-C at the terminal reaches the whole process group: the workers would
each print a KeyboardInterrupt traceback. The batch process alone decides
what a Ctrl-C stops (it sets the stop event, then closes the cluster).
"""

import signal


def dask_setup(worker) -> None:  # noqa: ARG001 - Dask's preload hook signature
    signal.signal(signal.SIGINT, signal.SIG_IGN)
