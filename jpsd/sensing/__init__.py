"""Stage 2, beliefs and sufficiency: what a robot knows under a sensor, decided
without a solver.

:mod:`.beliefs` (the belief graph, SPEC section 3), :mod:`.attractor` (the one backward
attractor every fixpoint uses, over a graph built whole or met lazily), :mod:`.subsume`
(the lazy searches' subsumption tables), :mod:`.checker` (one cover, solver-free),
:mod:`.almostsure` (probability one, SPEC section 11), :mod:`.oracle` (the lazy per-sensor
plan search, SPEC section 10), :mod:`.local` (local sets, SPEC section 9), :mod:`.covers`
(cover results) and :mod:`.words` (answers in words)."""
