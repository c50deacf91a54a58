"""Verifiers for the tests and benchmarks, independent of the searches they check: each
re-decides an answer with the solver-free checker on certificates (no map solver, no
growth, no kept proofs)."""

from __future__ import annotations

from collections.abc import Sequence

from ..sensing.beliefs import Dynamics
from ..sensing.families import join, maximal_sets
from ..sensing.results import REPORTED_READINGS
from ..world.model import World


def verify_upper(world: World, conflicts: Sequence[int]) -> bool:
    """The re-check: the family of ``conflicts`` suffices, and adding any one of its
    conflicts breaks it; each verdict re-checked solver-free on its certificate's beliefs
    (the plan's or the trap's: a near-blind sensor's whole graph can explode)."""
    from ..sensing.certify import certified_check

    full = (1 << len(world.observations)) - 1
    dyn = Dynamics(world)

    def ok(ks: Sequence[int]) -> bool:
        sets = maximal_sets(ks, full, cap=REPORTED_READINGS)
        return certified_check(world, sets, dynamics=dyn)[0].sufficient

    return ok(conflicts) and not any(ok(join(conflicts, k, full)) for k in conflicts)
