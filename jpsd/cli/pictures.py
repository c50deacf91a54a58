"""The commands that draw: ``render`` (one picture) and ``report`` (one HTML page)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError
from ..world.constraints import load_custom
from .common import constraints_of, load, read_cover


def cmd_render(args: argparse.Namespace) -> int:
    from ..sensing.beliefs import GraphTooLarge

    try:
        return _render(args)
    except GraphTooLarge as err:  # too large to draw is not bad input: exit 3, one line
        what = "a sensor's conflicts need" if args.what == "conflicts" else "it needs"
        print(
            f"jpsd render: nothing drawn: {what} the all-sensors belief graph, and {err}; "
            "--what plan or --what sensor draw the cheapest sensor instead",
            file=sys.stderr,
        )
        return 3


def _render(args: argparse.Namespace) -> int:
    from ..report.render import render_to_file
    from ..tasks.pictures import drawn, what_to_draw

    world = load(args)
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError("", "--time-limit", f"must be positive, got {args.time_limit}")
    if args.cover and args.upper:
        raise InputError("", "--cover", "give --cover or --upper, not both")
    d = what_to_draw(
        world,
        args.what,
        cover=read_cover(args.cover, world) if args.cover else None,
        upper=args.upper,
        constraints=constraints_of(args),
        custom=load_custom(args.constraint),
        time_limit=args.time_limit,
        semantics=args.semantics,
        source=args.world,
    )
    if d.stopped:
        print(f"jpsd render: stopped: {d.stopped}; nothing written", file=sys.stderr)
        return 3
    got = drawn(world, args.what, cover=d.cover, graph=d.graph, semantics=args.semantics,
                time_limit=args.time_limit)  # fmt: skip
    print(render_to_file(world, args.what, args.output, cover=d.cover, semantics=args.semantics,
                         **got))  # fmt: skip
    if d.note:
        print(f"  {d.note}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from ..batch import write_atomic
    from ..tasks.page import build_report

    world = load(args)
    if args.pictures < 0:
        raise InputError("", "--pictures", f"must be 0 or more, got {args.pictures}")
    if args.plan < 1:
        raise InputError("", "--plan", f"must be at least 1, got {args.plan}")
    catalogue = None
    if args.catalogue:
        from ..search.design import read_catalogue
        from ..world.model import read_document

        catalogue = read_catalogue(read_document(args.catalogue), world, args.catalogue)
    page, data = build_report(
        world,
        catalogue=catalogue,
        limit=args.limit,
        pictures=args.pictures,
        time_limit=args.time_limit,
        constraints=constraints_of(args),
        custom=load_custom(args.constraint),
        plan=args.plan,
        semantics=args.semantics,
    )
    out = Path(args.output)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(out, page)
    except OSError as err:
        raise InputError(str(out), "--output", f"cannot write: {err.strerror or err}") from None
    n = len(data["covers"])
    budget = data.get("budget") or {}
    split = "; time used: " + ", ".join(
        f"{k} {v['used']:g} of {v['allowed']:g} s" for k, v in budget.items()
    )
    what = f"{n} upper {'cover' if n == 1 else 'covers'}"
    if data.get("semantics") == "almost-sure":
        k = len(data["partitions"])
        what = f"with probability 1: {k} coarsest {'partition' if k == 1 else 'partitions'}"
    if data.get("hopeless"):
        what = "no sensor suffices: even the finest sensor fails"
    elif data.get("all_sensors"):
        what += " (oracle engine: the all-sensors belief graph is too large)"
    print(f"wrote {out} ({what}, {len(page) // 1024} KiB" + (split if budget else "") + ")")
    proved = data.get("cheapest", {}).get("optimal", True)
    done = data["complete"] and (proved or not data.get("all_sensors"))
    if not done:  # exit 3 says why: what is open, and how to go on
        from ..report.html import stop_words

        stopped = data.get("stopped")
        if not data["complete"] and stopped not in (None, "time limit"):
            also = "; the cheapest sensor's proof is open too" if not proved else ""
            listed = ("the coarsest partitions" if data.get("semantics") == "almost-sure"
                      else "the list of upper covers")  # fmt: skip
            print(f"INCOMPLETE: {listed}: {stop_words(stopped, args.limit)}{also}")
        else:
            open_ = [w for w, o in (("the list of upper covers", not data["complete"]),
                                    ("the cheapest sensor's proof", not proved)) if o]  # fmt: skip
            print(
                f"INCOMPLETE: {' and '.join(open_)} still open when the time ran out; the "
                "page says what was found (a longer --time-limit goes on)"
            )
    return 0 if done else 3
