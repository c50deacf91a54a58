"""The grower's mended certificates (``Grower._repair``) against the attractor from scratch.

Every trial of every growth is decided twice: the mend must agree with a fresh
whole-region attractor on whether the initial belief wins, and rank exactly the
beliefs that attractor ranks (the mend's completeness rests on that).
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.search import grow as grow_mod
from jpsd.search.engine import Enumeration
from jpsd.world.generators import global_localisation, grid_localisation, random_world
from jpsd.world.model import world_from_dict


def _checked(monkeypatch) -> list[int]:
    calls: list[int] = []
    repair = grow_mod.Grower._repair

    def both(self, rank, extra, req, obs_preds):
        got = repair(self, rank, extra, req, obs_preds)
        fresh = self._wins([len(r) for r in req], obs_preds, whole=True)
        assert (got is None) == (fresh is None)
        if got is not None:
            assert [r >= 0 for r in got] == [r >= 0 for r in fresh]
        calls.append(got is not None)
        return got

    monkeypatch.setattr(grow_mod.Grower, "_repair", both)
    return calls


@settings(max_examples=40, deadline=None)
@given(st.integers(8, 14), st.integers(3, 6), st.integers(0, 10_000), st.booleans())
def test_mended_ranks_equal_the_attractor_on_random_worlds(n, k, seed, grid):
    if grid:
        doc = grid_localisation(k, seed=seed, width=4, height=n // 3, n_starts=3)
    else:
        doc = random_world(n, k, seed=seed, p_trap=0.1, n_initial=4)
    world = world_from_dict(doc)
    with pytest.MonkeyPatch.context() as mp:
        _checked(mp)
        list(Enumeration(world, engine="local"))


def test_mended_ranks_equal_the_attractor_on_a_localisation_map(monkeypatch):
    calls = _checked(monkeypatch)
    world = world_from_dict(global_localisation(6, seed=1, width=4, height=4))
    assert list(Enumeration(world, engine="local"))
    assert True in calls and False in calls  # both outcomes were mended
