"""Stage 3, encodings: sensors as clauses over meaningful keys, independent of any solver.

:mod:`.encoding` (the all-sensors encodings, SPEC sections 4 and 9) and
:mod:`.partitions` (the pair-merge model of partitions: ``("same", a, b)``, transitivity,
blocks) and :mod:`.bound` (a bound on a sum of literals). The only solver library used
here is python-sat's encoding half (``IDPool`` for the variables, ``ITotalizer`` for the
bound): clauses and ids, never a solver; solvers live in :mod:`jpsd.backends`."""
