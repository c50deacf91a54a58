"""What every stage shares at run time: data files, the memory bound, Ctrl-C, progress, the
clock, a second core.

:mod:`.resources` (the files that ship), :mod:`.interrupts` (the memory bound, Ctrl-C and
its words), :mod:`.progress` (progress lines), :mod:`.run` (how a run stops, and its one
clock) and :mod:`.offload` (a forked worker for the work on each answer that steers no
search). Nothing here knows about worlds or sensors."""
