"""What every sufficient sensor tells apart (jpsd.search.distinguish), over partitions:
against the local engine and brute force."""

from helpers import coarsest_by_brute_force, random_worlds
from hypothesis import given, settings

from jpsd.encode.partitions import blocks_of_pairs


@settings(max_examples=40)
@given(random_worlds(labels=(2, 5)))
def test_partition_distinctions_match_the_local_engine_and_brute_force(world):
    """Essential pairs are the local engine's essential sets of two; free merges are the
    blocks of what every coarsest partition (by brute force) merges."""
    from jpsd.search.distinguish import distinctions

    n = len(world.observations)
    local = distinctions(world, engine="local", why_limit=0)
    mine = distinctions(world, engine="oracle", why_limit=2)
    assert mine.complete
    if local.hopeless:
        assert mine.hopeless
        return
    assert mine.essential == [k for k in local.essential if k.bit_count() == 2]
    coarsest = coarsest_by_brute_force(world)
    together = {
        (a, b)
        for a in range(n)
        for b in range(a + 1, n)
        if all(any(m >> a & 1 and m >> b & 1 for m in p) for p in coarsest)
    }
    expect = [m for m in blocks_of_pairs(n, sorted(together)) if m.bit_count() > 1]
    assert sorted(mine.free) == sorted(expect)
    for pair in list(mine.why):
        assert mine.why[pair][-1]  # the trail ends where the goal cannot be forced
