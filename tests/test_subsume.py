"""The subsumption tables (jpsd.sensing.subsume) against brute force."""

from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.sensing.subsume import Holders, Inside, Smallest

_masks = st.lists(st.integers(1, 255), max_size=12)


@settings(max_examples=300)
@given(_masks, _masks, st.integers(1, 64))
def test_inside_finds_a_kept_belief_inside_when_the_bound_allows(kept, asked, tries):
    """A belief found lies inside the one asked; with a bound above what is kept, one is
    found whenever one exists; what is taken back is never found."""
    idx = Inside(tries)
    for m in dict.fromkeys(kept):
        idx.add(m)
    gone = set(kept[::2])
    for m in gone:
        idx.remove(m)
    left = [m for m in dict.fromkeys(kept) if m not in gone]
    for m in asked:
        got = idx.find(m)
        if got:
            assert not got & ~m and got in left
        elif tries >= len(kept):
            assert not any(not t & ~m for t in left)
        prefer = {t for t in left if t & 1}
        got = idx.find(m, prefer)
        if got and any(not t & ~m for t in prefer) and tries >= len(kept):
            assert got in prefer


@settings(max_examples=300)
@given(_masks, _masks, st.integers(1, 64))
def test_holders_find_a_kept_belief_holding_when_the_bound_allows(kept, asked, tries):
    idx = Holders(tries)
    for m in kept:
        idx.add(m)
    for m in asked:
        got = idx.find(m)
        if got:
            assert not m & ~got and got in kept
        elif tries >= len(kept):
            assert not any(not m & ~t for t in kept)


@settings(max_examples=300)
@given(_masks, _masks)
def test_smallest_is_the_smallest_strict_holder(kept, asked):
    """Unbounded: the answer is a strict superset of the one asked, none smaller exists,
    and 0 only when no kept belief strictly holds it."""
    idx = Smallest(kept)
    for m in asked:
        holders = [t for t in kept if t != m and not m & ~t]
        got = idx.find(m)
        if not holders:
            assert got == 0
        else:
            assert got in holders and got.bit_count() == min(t.bit_count() for t in holders)
