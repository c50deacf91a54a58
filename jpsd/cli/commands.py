"""The other commands: ``batch``, ``distinctions``, ``optimize``, ``design``, ``import``,
``examples`` and ``schema`` (``render`` and ``report`` in :mod:`jpsd.cli.pictures`);
:data:`HANDLERS` maps every command but ``check`` to its function."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..encode.encoding import Constraints
from ..errors import InputError
from ..sensing.words import plural
from ..world.constraints import load_custom
from .common import _memory_words, constraints_of, load
from .enumerate import cmd_compare, cmd_count, cmd_encode, cmd_enumerate
from .pictures import cmd_render, cmd_report


def cmd_batch(args: argparse.Namespace) -> int:
    from ..batch import run_batch

    cons = constraints_of(args)
    load_custom(args.constraint)  # a bad constraint file fails here, once, not per world
    if args.workers is not None and args.workers < 1:
        raise InputError("", "--workers", f"must be at least 1, got {args.workers}")
    if args.retries is not None and args.retries < 0:
        raise InputError("", "--retries", f"must be 0 or more, got {args.retries}")
    for p in args.paths:
        if not Path(p).exists():
            raise InputError(p, "PATH", "no such file or folder")
    from ..batch import DEFAULT_TIME_LIMIT, BatchStopped, make_settings
    from ..report.reporters import emit
    from ..runtime.interrupts import parse_size

    settings = make_settings(
        cons,
        backend=args.backend,
        time_limit=args.time_limit if args.time_limit is not None else DEFAULT_TIME_LIMIT,
        compare=args.compare,
        render=args.render,
        report=args.report,
        custom=args.constraint,
        max_memory=parse_size(args.max_memory),
        run=args.run,
        semantics=args.semantics,
    )
    if args.semantics == "almost-sure" and args.run == "enumerate":
        raise InputError(
            "",
            "--semantics",
            "almost-sure has no upper covers (SPEC section 11): use it with --run optimize, "
            "coarsest or distinctions",
        )
    plain = not args.constraint and cons in (Constraints(), Constraints(partition=True))
    if args.run == "coarsest" and not plain:
        raise InputError("", "--run", "coarsest takes no other constraint (it is --partition)")
    if args.run == "distinctions" and not plain:
        raise InputError("", "--run", "distinctions takes no constraint, as jpsd distinctions")
    shaped = cons.contiguous or cons.width or cons.outputs
    if args.run == "optimize" and (args.constraint or shaped):
        raise InputError("", "--run", "optimize takes --partition or --overlap K only")
    if args.run != "enumerate" and (args.compare or args.render):
        raise InputError("", "--run", "--compare and --render go with --run enumerate")
    out = Path(args.out)
    stopped = None
    try:
        results, finished = run_batch(
            args.paths,
            out,
            settings,
            workers=args.workers,
            scheduler=args.scheduler,
            retries=args.retries,
            force=args.force,
            progress=not args.quiet,
        )
    except BatchStopped as err:
        results, finished, stopped = err.results, False, err
    done = sum(1 for r in results if r.get("complete"))
    bad = [r for r in results if not r.get("complete")]
    why = f"STOPPED: {stopped}; rerun to resume" if stopped else "INTERRUPTED"
    doc = {
        "worlds": len(results),
        "complete": done,
        "incomplete": [
            {"world": r.get("world"), "status": r.get("status"), "error": r.get("error")}
            for r in bad
        ],
        "finished": finished,
        "stopped": None if stopped is None else str(stopped),
        "time_limit": settings["time_limit"],
        "out": str(out),
        "summary": [str(out / "summary.md"), str(out / "summary.csv")],
    }

    def text() -> list[str]:
        lines = [
            f"{len(results)} {'world' if len(results) == 1 else 'worlds'}: {done} complete, "
            f"{len(bad)} not" + ("" if finished else f" ({why}: unfinished worlds not recorded)")
        ]
        for r in bad:
            err = f": {r['error']}" if r.get("error") else ""
            lines.append(f"  {r.get('world')}: {r.get('status')}{err}")
        lines.append(f"per-world time limit: {settings['time_limit']} s")
        lines.append(f"summary: {out / 'summary.md'}, {out / 'summary.csv'}")
        return lines

    emit(args.format, doc, text)
    if stopped is not None:
        return 3
    if not finished:
        return 130
    return 0 if not bad else 3


def cmd_distinctions(args: argparse.Namespace) -> int:
    from ..report.reporters import conflict_words, emit, one_conflict, set_words
    from ..search.distinguish import distinctions
    from ..world.model import require_plain

    world = load(args)
    require_plain(world, "jpsd distinctions")
    if args.why < 0:
        raise InputError("", "--why", f"must be 0 or more, got {args.why}")
    try:
        d = distinctions(
            world,
            backend=args.backend,
            time_limit=args.time_limit,
            why_limit=args.why,
            engine=args.engine,
            semantics=args.semantics,
        )
    except ValueError as err:
        raise InputError("", "--engine", str(err)) from None
    surely = " (with probability 1)" if d.semantics == "almost-sure" else ""
    on_partitions = d.stats.get("engine", "").startswith("oracle")
    ys = world.observations

    def text() -> list[str]:
        size = (
            f"oracle engine, {plural(d.stats.get('oracle_calls', 0), 'sensor')} checked"
            if on_partitions
            else f"{d.stats['beliefs']} beliefs, {d.stats['local_sets']} local sets"
        )
        out = [f"{world.name}: {len(ys)} observations, {size}"]
        if d.hopeless:
            out.append(
                "No sensor suffices: even the finest sensor (every observation its own "
                "reading) fails:"
            )
            return out + ["  " + line for line in d.hopeless.splitlines()]
        if d.one_reading:
            return out + ["No distinction needed: one reading for everything suffices."]
        if d.stats.get("stopped_in"):
            return out + [
                f"INCOMPLETE: the time limit ended during {d.stats['stopped_in']}; nothing is "
                "proved yet (--engine oracle needs no such graph)"
            ]
        which = "Essential distinctions (pairs)" if on_partitions else "Essential distinctions"
        who = "partition" if d.semantics == "almost-sure" else "sensor"
        out.append(f"{which}: every sufficient {who}{surely} must make each of these.")
        out += [f"  {one_conflict(k, ys)}" for k in d.essential] or [
            "  none: no single merge is fatal on its own"
        ]
        free_words = (
            "every coarsest sufficient partition merges these."
            if on_partitions
            else "every weakest sufficient sensor merges these; adding them never hurts."
        )
        out.append("Free merges: " + free_words)
        big = [m for m in d.free if m.bit_count() > 1]
        none = ("  none beyond single observations" if d.complete
                else "  none found before the stop (not proved: see INCOMPLETE below)")  # fmt: skip
        out += [f"  {set_words(m, ys)}" for m in big] or [none]
        if d.why:
            out.append(
                "Why (the first essential pairs):"
                if on_partitions
                else "Why (the conflicts of the first upper covers):"
            )
            out += [f"  {conflict_words([k], ys)}: " + "; ".join(t) for k, t in d.why.items()]
        if not d.complete:
            by = d.stats.get("stopped_by", "time limit")
            what = "the time limit" if by != "memory" else _memory_words()
            out.append(
                f"INCOMPLETE: {what} stopped the search; distinctions and free merges not "
                "yet proved are missing"
            )
        return out

    emit(args.format, d.to_json(world), text)
    return 0 if d.complete else 3


def cmd_optimize(args: argparse.Namespace) -> int:
    from ..report.reporters import emit, plural, set_words
    from ..search.optimizer import optimize, pareto, read_weights
    from ..world.model import read_document

    world = load(args)
    if args.overlap is not None and args.overlap < 0:
        raise InputError("", "--overlap", f"must be 0 or more, got {args.overlap}")
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError("", "--time-limit", f"must be positive, got {args.time_limit}")
    if args.partition and args.overlap is not None:
        raise InputError("", "--overlap", "--partition is 0-overlap already; give one of them")
    weights = None
    if args.weights:
        if args.minimize != "distinctions":
            raise InputError(
                "", "--weights", "weights price distinctions: add --minimize distinctions"
            )
        weights = read_weights(read_document(args.weights), world.observations, args.weights)
    try:
        if args.pareto:
            if args.minimize != "readings" or args.partition:
                raise InputError(
                    "",
                    "--pareto",
                    "the front is readings against overlap: "
                    "no --minimize distinctions, no --partition",
                )
            front = pareto(world, time_limit=args.time_limit, method=args.method)

            def front_text() -> list[str]:
                out = [f"{world.name}: fewest readings against the largest overlap allowed"]
                for pt in front["front"]:
                    out.append(
                        f"  overlap {pt['overlap']}: {plural(pt['cost'] or 0, 'reading')}"
                        + ("" if pt["optimal"] else " (not proved optimal)")
                    )
                if front.get("note"):
                    out.append(f"  ({front['note']})")
                return out

            emit(args.format, front, front_text)
            return 0 if all(p["optimal"] for p in front["front"]) else 3
        r = optimize(
            world,
            minimize=args.minimize,
            partition=args.partition,
            overlap=args.overlap,
            weights=weights,
            method=args.method,
            time_limit=args.time_limit,
            engine=args.engine,
            semantics=args.semantics,
        )
    except ValueError as err:
        raise InputError(args.world, "--method", str(err)) from None
    ys = world.observations
    what = "readings" if args.minimize == "readings" else "cost of the pairs told apart"

    def text() -> list[str]:
        if r.cover is None:
            if "\n" in r.proof:  # the finest sensor's folded trail
                return [f"{world.name}: {r.proof}"]
            return [f"{world.name}: no sufficient sensor found ({r.proof})"]
        state = "optimal" if r.optimal else f"not proved optimal; lower bound {r.lower_bound}"
        if r.semantics == "almost-sure":
            state += "; the goal is reached with probability 1"
        out = [
            f"{world.name}: {what} = {r.cost} ({state})",
            "  sensor: " + "  ".join(set_words(m, ys) for m in r.cover),
            f"  proof: {r.proof}",
            f"  method: {r.method}, {r.seconds} s",
        ]
        return out + ([f"  note: {r.note}"] if r.note else [])

    emit(args.format, r.to_json(), text)
    return 0 if r.optimal else 3


def cmd_design(args: argparse.Namespace) -> int:
    from ..report.reporters import emit, plural
    from ..search.design import design, product, read_catalogue
    from ..world.model import read_document

    world = load(args)
    parts = read_catalogue(read_document(args.catalogue), world, args.catalogue)
    if args.max_cost is not None and args.max_cost < 0:
        raise InputError("", "--max-cost", f"must be 0 or more, got {args.max_cost}")
    d = design(
        world,
        parts,
        time_limit=args.time_limit,
        max_cost=args.max_cost,
        semantics=args.semantics,
    )
    doc = d.to_json()
    plans = {}
    if args.plans:
        from ..sensing.certify import certified_check

        n = len(world.observations)
        by_name = {p.name: p for p in parts}
        for c in d.minimal:
            cover = product([by_name[x] for x in c.components], n)
            plans[c.components] = certified_check(
                world, cover, expect=True, semantics=args.semantics
            )[0].plan
        for entry, c in zip(doc["minimal"], d.minimal, strict=True):
            entry["plan"] = plans[c.components].to_json()

    def names(c) -> str:
        return ", ".join(c.components) if c.components else "no parts at all"

    def text() -> list[str]:
        costs = ", ".join(f"{p.name} {p.cost:g}" for p in parts)
        out = [f"{world.name}: {plural(len(parts), 'part')} ({costs})"]
        if d.hopeless:
            out.append("No combination suffices: even every part together fails:")
            return out + ["  " + line for line in d.hopeless.splitlines()]
        if not d.minimal and d.complete:
            return out + [f"No set of parts costs at most {args.max_cost:g} and suffices."]
        if len(d.minimal) == 1 and not d.minimal[0].components:
            out.append("No parts needed: the robot reaches its goal with no sensor at all.")
            return out
        out.append("Minimal sets of parts that suffice (drop any part and the rest does not):")
        for c in d.minimal:
            out.append(f"  {names(c)} (cost {c.cost:g})")
            if c.components in plans:
                out += ["    " + line for line in plans[c.components].lines()]
        if d.cheapest is not None:
            how = "proved optimal" if d.cheapest.optimal else "not proved optimal"
            out.append(f"Cheapest: {names(d.cheapest)}, cost {d.cheapest.cost:g} ({how})")
        if d.complete:
            must = ", ".join(d.essential) or "nothing (no part is in every minimal set)"
            out.append(f"Must buy: {must}")
            out.append("Never needed: " + (", ".join(d.never_needed) or "none"))
        else:
            why = d.stats.get("stopped_by", "time limit")
            why = {"memory": "memory bound"}.get(why, why)
            out.append(f"INCOMPLETE: stopped by the {why}; more minimal sets may exist")
        return out

    emit(args.format, doc, text)
    return 0 if d.complete else 3


def cmd_import(args: argparse.Namespace) -> int:
    from ..world.importers import importer
    from ..world.model import world_from_dict

    if args.format_name == "pomdp":
        opts: dict = dict(
            goal=args.goal,
            goal_reward=args.goal_reward,
            goal_action=args.goal_action,
            dead=args.dead,
            threshold=args.threshold,
            act_first=args.act_first,
        )
    elif args.format_name in ("prism", "drn"):
        opts = dict(
            goal_label=args.goal_label,
            dead_label=args.dead_label,
            observe=args.observe,
            threshold=args.threshold,
        )
        if args.format_name == "prism":
            opts.update(const=args.const, max_states=args.max_states)
    else:
        starts = args.starts[0] if args.starts in (["auto"], ["all"]) else args.starts
        opts = dict(
            starts=starts,
            goal=args.goal,
            sensor=args.sensor,
            slip=args.slip,
            harmful_walls=args.harmful_walls,
            seed=args.seed,
        )
        if args.catalogue_out:
            opts["parts_range"] = args.range
        if args.format_name == "rosmap":
            opts["cell"] = args.cell
    doc = importer(args.format_name).read(args.file, name=args.name, **opts)
    world = world_from_dict(doc, source=args.file)  # what it wrote is a valid world
    catalogue = None
    if getattr(args, "catalogue_out", None):
        import yaml

        from ..world.importers.storm import catalogue as parts_of

        if args.format_name in ("grid", "rosmap"):
            from ..world.importers.parts import catalogue as map_parts

            catalogue = map_parts(world.observations, args.cost)
        else:
            catalogue = parts_of(doc, args.cost)
        if not catalogue["components"]:
            raise InputError(
                "", "--catalogue-out", "the observations name no variables: use --observe VAR,..."
            )
    text = _world_text(doc)
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    if catalogue is not None:
        Path(args.catalogue_out).write_text(yaml.safe_dump(catalogue, sort_keys=False))
    n_obs = len(world.observation_vertices)
    print(
        f"jpsd import {args.format_name}: {args.output or 'stdout'}: {n_obs} observation "
        f"vertices, {len(world.action_vertices)} action vertices, |Y| = "
        f"{len(world.observations)}, {len(world.initial)} initial. {doc['description']}",
        file=sys.stderr,
    )
    doomed = _doomed_starts(world)
    if doomed:
        print(doomed, file=sys.stderr)
    return 0


def _world_text(doc: dict) -> str:
    """A world document as JSON, one list item a line (an edge, a vertex): readable and
    diffable, and written by the C encoder item by item (``indent=`` is pure Python: half
    the import time of a 2,500-state model)."""
    out = ["{"]
    for i, (key, value) in enumerate(doc.items()):
        comma = "," if i < len(doc) - 1 else ""
        if isinstance(value, list) and value:
            items = ",\n  ".join(json.dumps(v) for v in value)
            out.append(f" {json.dumps(key)}: [\n  {items}\n ]{comma}")
        else:
            out.append(f" {json.dumps(key)}: {json.dumps(value)}{comma}")
    return "\n".join(out) + "\n}\n"


def _doomed_starts(world) -> str:
    """A line for an import whose starts include doomed vertices ("" if none, or if the
    world asks for probability one): in the worst case no sensor will suffice."""
    from ..sensing.beliefs import Dynamics

    if world.semantics == "almost-sure" or world.stipulations:
        return ""
    dyn = Dynamics(world)
    cut = dyn.initial & dyn.doomed
    if not cut:
        return ""
    names = dyn.names_of_mask(cut)
    return (
        f"  note: {len(names)} of {dyn.initial.bit_count()} starts are doomed in the worst case "
        f"(e.g. {names[0]!r}: even knowing where it is, a robot cannot force the goal from "
        "there), so no sensor suffices while they are starts; --semantics almost-sure reads "
        "the branching as chance"
    )


def cmd_examples(args: argparse.Namespace) -> int:
    from ..runtime import resources

    if args.action == "copy":
        if not args.dest:
            raise InputError("", "DIR", "jpsd examples copy DIR: name the folder to write to")
        written = resources.copy_to(args.dest)
        print(f"wrote {len(written)} files under {args.dest}", file=sys.stderr)
        return 0
    if args.dest:
        raise InputError("", "DIR", "only `jpsd examples copy DIR` takes a folder")
    for name in resources.names():
        print(f"example:{name}")
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    from ..runtime import resources

    sys.stdout.write(resources.schema_path(args.which).read_text())
    return 0


HANDLERS = {
    "examples": cmd_examples,
    "schema": cmd_schema,
    "import": cmd_import,
    "design": cmd_design,
    "report": cmd_report,
    "optimize": cmd_optimize,
    "distinctions": cmd_distinctions,
    "render": cmd_render,
    "batch": cmd_batch,
    "enumerate": cmd_enumerate,
    "count": cmd_count,
    "encode": cmd_encode,
    "compare": cmd_compare,
}
