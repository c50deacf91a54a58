"""Probability one's plan search (forgetting into larger beliefs) against the plain
fixpoint on each sensor's whole belief-support graph, on random slippery grid maps.

    python scripts/fuzz_surely.py [--seed 1] [--seconds 420]

Each world: a random map of 3-6 x 2-5 cells (a fifth of them wall), one goal cell, every
free cell a start, moves that slide a cell further (four worlds in five) and walls that
crash (three in ten); up to 40 of its partitions (|Y| at most 7). For each, the search with
no budget (``jpsd.sensing.surely.search``) and the oracle the lattice searches ask (its
small-graph shortcut off, so the search answers there too) must say what the fixpoint on
the whole graph says. Prints every mismatch and the tally; exits 1 on a mismatch.
"""

from __future__ import annotations

import argparse
import random
import sys
import time

from jpsd.errors import Undecided
from jpsd.sensing import surely_oracle
from jpsd.sensing.almostsure import check_almost_sure
from jpsd.sensing.beliefs import BeliefGraph, Dynamics, GraphTooLarge
from jpsd.sensing.covers import set_partitions
from jpsd.sensing.oracle import Oracle
from jpsd.sensing.surely import search
from jpsd.world.importers import grid
from jpsd.world.model import world_from_dict


def random_map(rng: random.Random) -> str:
    """A map with at least three free cells, one of them the goal ``C``."""
    while True:
        w, h = rng.randint(3, 6), rng.randint(2, 5)
        cells = [["#" if rng.random() < 0.2 else "." for _ in range(w)] for _ in range(h)]
        free = [(x, y) for y in range(h) for x in range(w) if cells[y][x] == "."]
        if len(free) >= 3:
            gx, gy = rng.choice(free)
            cells[gy][gx] = "C"
            return "\n".join("".join(r) for r in cells) + "\n"


def one_world(rng: random.Random, most: int = 40) -> tuple[int, list[str]]:
    """(sensors compared, mismatches) on one random world."""
    text = random_map(rng)
    doc = grid.parse_map(text, "<m>", starts="all", slip=rng.random() < 0.8,
                         harmful_walls=rng.random() < 0.3)  # fmt: skip
    world = world_from_dict(doc)
    n = len(world.observations)
    if n > 7:
        return 0, []
    dyn = Dynamics(world)
    covers = list(set_partitions(n))
    rng.shuffle(covers)
    oracle = Oracle(world, dyn, semantics="almost-sure")
    done, bad = 0, []
    for cover in covers[:most]:
        try:
            whole = BeliefGraph(world, cover=cover, max_beliefs=200_000)
        except GraphTooLarge:
            continue
        want = check_almost_sure(whole, cover).sufficient
        got = search(world, cover, dyn, budget=None)
        done += 1
        if got is None or got[0].sufficient != want:
            bad.append(f"search {text!r} {cover}: {want} expected")
        oracle._too_large = surely_oracle.TOO_LARGE  # the search, not the small graph
        try:
            if oracle.decide(cover).sufficient != want:
                bad.append(f"oracle {text!r} {cover}: {want} expected")
        except Undecided:
            pass  # past the lattice budget: undecided is not an answer
    return done, bad


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=420.0)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    end = time.monotonic() + args.seconds
    worlds = sensors = 0
    mismatches: list[str] = []
    while time.monotonic() < end:
        done, bad = one_world(rng)
        worlds += bool(done)
        sensors += done
        for line in bad:
            print("MISMATCH", line, flush=True)
        mismatches += bad
    print(f"{worlds} worlds, {sensors} sensors, {len(mismatches)} mismatches")
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
