"""What the CLI's commands share: constraint flags, the output writer that Ctrl-C
cannot cut mid-value, the time left of ``--time-limit`` and the finest sensor first."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from collections.abc import Iterator

from ..encode.encoding import Constraints
from ..errors import InputError
from ..runtime import interrupts


def constraints_of(args: argparse.Namespace) -> Constraints:
    for flag in ("overlap", "width", "outputs"):
        v = getattr(args, flag, None)
        if v is not None and v < 0 or (flag != "overlap" and v == 0):
            raise InputError("", f"--{flag}", f"must be a positive integer, got {v}")
    return Constraints(
        partition=args.partition,
        contiguous=args.contiguous,
        overlap=args.overlap,
        width=args.width,
        outputs=args.outputs,
    )


#: set once any command output reached stdout (an interrupt then must not add more)
OUTPUT_STARTED = False


class _DeferredInterrupt:
    """Ctrl-C raises KeyboardInterrupt, except while output is being written:
    then it waits until the write is done, so streamed JSON is never cut mid-value."""

    def __init__(self) -> None:
        self.depth = 0
        self.pending = False

    def __call__(self, signum, frame) -> None:
        if self.depth:
            self.pending = True
        else:
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def held(self) -> Iterator[None]:
        """Ctrl-C waits until the block is done, as during a write (handing covers to
        the worker: a KeyboardInterrupt inside would lose or repeat one)."""
        self.depth += 1
        try:
            yield
        finally:
            self.depth -= 1
        if self.pending and not self.depth:
            self.pending = False
            raise KeyboardInterrupt

    def write(self, text: str) -> None:
        global OUTPUT_STARTED
        OUTPUT_STARTED = True
        self.depth += 1
        try:
            # os.write, not sys.stdout: a buffered text stream interrupted by a signal
            # mid-write (a full pipe) silently drops the rest; os.write reports progress
            sys.stdout.flush()
            try:
                fd = sys.stdout.fileno()
            except (AttributeError, OSError, ValueError):  # captured stdout (in-process use)
                sys.stdout.write(text)
                sys.stdout.flush()
                return
            view = memoryview(text.encode("utf-8", "backslashreplace"))
            while view:
                view = view[os.write(fd, view) :]
        finally:
            self.depth -= 1
        if self.pending and not self.depth:
            self.pending = False
            raise KeyboardInterrupt


#: the covers ``--cover`` takes by name instead of a file
NAMED_COVERS = ("finest", "blind")


def read_cover(value: str, world):
    """``--cover``: a cover or sensor-map file, or ``finest`` (every observation its own
    reading) or ``blind`` (one reading for all)."""
    from ..sensing.covers import parse_cover
    from ..world.model import read_document

    ys = world.observations
    if value == "finest" and not os.path.exists(value):
        return parse_cover([[y] for y in ys], ys, source="finest")
    if value == "blind" and not os.path.exists(value):
        return parse_cover([list(ys)], ys, source="blind")
    return parse_cover(read_document(value), ys, source=value)


def _fmt_sets(sets) -> str:
    return " ".join("{" + ",".join(s) + "}" for s in sets)


def _left(args: argparse.Namespace) -> float | None:
    """What is left of ``--time-limit`` since the command started (``args.t0``)."""
    if args.time_limit is None:
        return None
    return max(0.01, args.time_limit - (time.monotonic() - getattr(args, "t0", time.monotonic())))


def _finest(world, time_limit: float | None = None, semantics: str = "strong"):
    from ..tasks import finest

    return finest(world, time_limit, semantics)


def _memory_words() -> str:
    """Which size bound stopped a run: the process's memory, or one sensor's beliefs."""
    if interrupts.memory_hit():
        return "the memory bound (--max-memory)"
    return "the belief bound (one sensor's own graph passed --max-beliefs)"


def load(args: argparse.Namespace):
    """``args.world`` loaded, and ``args.semantics`` settled: the flag, else the world's
    own ``semantics`` field, else strong (:func:`~jpsd.world.model.semantics_for`)."""
    from ..world.model import load_world, semantics_for

    world = load_world(args.world)
    if hasattr(args, "semantics"):
        args.semantics = semantics_for(world, args.semantics)
    return world
