"""Engine-backed CLI commands: enumerate, count, encode."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from pathlib import Path

from . import interrupts
from .constraints import load_custom
from .covers import LISTED_Y
from .encoding import Constraints, Encoding
from .errors import InputError
from .tasks import NoSensor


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


def _fmt_sets(sets) -> str:
    return " ".join("{" + ",".join(s) + "}" for s in sets)


def cmd_enumerate(args: argparse.Namespace) -> int:
    from .engine import Enumeration
    from .report import JsonlReporter, JsonReporter, TextReporter
    from .world import load_world

    args.t0 = time.monotonic()
    out = _DeferredInterrupt()
    try:
        signal.signal(signal.SIGINT, out)
    except ValueError:  # not the main thread (embedded use): plain Ctrl-C
        pass
    world = load_world(args.world)
    cons = constraints_of(args)
    custom = load_custom(args.constraint)
    mode = "all" if args.all else "upper"
    constraints = cons.as_dict()
    if args.constraint:
        constraints["custom"] = list(args.constraint)
    if args.format in ("json", "jsonl"):
        rep = (JsonlReporter if args.format == "jsonl" else JsonReporter)(
            out.write,
            sets=True if args.sets else None,
            plans=args.plans,
            sensor_maps=args.sensor_maps,
        )
    else:
        rep = TextReporter(out.write, plans=args.plans, readings=args.readings)
    interrupted = False
    from .progress import Progress

    progress = Progress("covers", enabled=not args.quiet)
    if args.coarsest and not args.partition:
        raise InputError("", "--coarsest", "needs --partition (it orders partitions by refinement)")
    semantics = getattr(args, "semantics", "strong")
    if semantics != "strong" and not args.coarsest:
        raise InputError(
            "",
            "--semantics",
            "almost-sure has no upper covers (dropping a noisy reading is not monotone there, "
            "SPEC section 11): use enumerate --partition --coarsest, optimize or check",
        )
    if semantics != "strong":
        from .world import require_plain

        require_plain(world, "--semantics almost-sure")
        if args.engine == "local":
            raise InputError("", "--engine", "--semantics almost-sure runs on the oracle engine")
    try:
        finest = None if world.stipulations else _finest(world, args.time_limit, semantics)
        if args.coarsest and (args.all or args.constraint or cons != Constraints(partition=True)):
            raise InputError("", "--coarsest", "takes no other constraint and no --all")
        if args.coarsest:
            constraints["coarsest"] = True
        if semantics != "strong":
            constraints["semantics"] = semantics  # JSON says it; the text says "probability 1"
        if finest is not None and not finest.sufficient:
            run = NoSensor(finest)  # nothing can suffice: said in well under a second
        elif args.coarsest:
            run = _coarsest_run(world, args, finest, progress)
        else:
            if args.engine == "oracle":
                raise InputError(
                    "",
                    "--engine",
                    "the oracle engine lists partitions: add --partition --coarsest, "
                    "or use jpsd optimize",
                )
            _refuse_wide(world, finest)
            run = Enumeration(
                world,
                cons,
                mode=mode,
                backend=args.backend,
                solver=args.solver,
                limit=args.limit,
                time_limit=_left(args),
                custom=custom,
                engine=args.engine,
                progress=progress,
            )
    except KeyboardInterrupt:  # during the belief graph or the encoding
        run = _EmptyRun(interrupts.stop_reason())
        interrupted = True
    n = 0
    clash = cons.conflicts_in(len(world.observations))
    many = None if args.coarsest or clash else cons.many_note()
    notes = [x for x in (cons.redundant(), many) if x]
    cheap = _cheap_partition_count(world, run, cons, custom, args)
    if cheap:
        notes.append(cheap)
    try:
        rep.head(world, run, mode, constraints)
        rep.notes(notes)
        if not interrupted:
            it = iter(run)
            try:
                for item in it:
                    n += 1
                    rep.cover(n, item)
            except KeyboardInterrupt:  # Ctrl-C (or the memory bound) outside a solver call
                interrupted = True
                it.close()  # finishes the run's bookkeeping (stats, solver cleanup)
                run.complete = False
                run.stop_reason = interrupts.stop_reason()
    except KeyboardInterrupt:
        interrupted = True
    if run.stop_reason == "interrupted" or (
        run.stop_reason == "memory" and interrupts.memory_hit()
    ):
        interrupted = True  # a size bound (MemoryLimit) that is no Ctrl-C stays exit 3
    progress.close()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the closing bytes always get out
    out.pending = False
    why = _why_empty(world, run, cons, bool(custom)) if n == 0 and run.complete else ""
    rep.tail(run, n, mode, why)
    if interrupted:
        return interrupts.exit_code()
    return 0 if run.complete else 3


#: up to this many observations the sufficient partitions are counted up front (Bell(7) = 877)
CHEAP_PARTITIONS_Y = 7


def _cheap_partition_count(world, run, cons: Constraints, custom, args) -> str:
    """Under plain --partition every sufficient partition is an answer: say how many, if cheap."""
    from .checker import suffices
    from .covers import set_partitions

    plain = cons == Constraints(partition=True) and not custom and not args.all
    n_obs = len(world.observations)
    if not plain or run.graph is None or n_obs > CHEAP_PARTITIONS_Y or args.coarsest:
        return ""
    k = sum(1 for p in set_partitions(n_obs) if suffices(run.graph, p))
    return f"{k} sufficient {'partition' if k == 1 else 'partitions'} in all"


def _why_empty(world, run, cons: Constraints, custom: bool) -> str:
    """Say why no cover came out: a hopeless world, or constraints too strict."""
    clash = cons.conflicts_in(len(world.observations))
    if clash:
        return f"these constraints admit no cover: {clash}"
    from .beliefs import GraphTooLarge
    from .errors import TimeLimit
    from .oracle import certified_check

    if isinstance(run, NoSensor):
        res = run.finest
    else:
        finest = tuple(1 << i for i in range(len(world.observations))) or (1,)
        try:  # after the run: a few seconds at most
            res = certified_check(world, finest, time.monotonic() + 3)[0]
        except (TimeLimit, GraphTooLarge):
            return "no cover was found"
    if not res.sufficient and not world.stipulations:
        from .tasks import nothing_suffices

        return nothing_suffices(res)
    if cons == Constraints() and not custom:
        return "no cover suffices (with stipulations a finer sensor may reveal too much)"
    how = "the finest sensor suffices" if res.sufficient else "some sensor may suffice"
    return f"{how}, but no cover meets the constraints: they are too strict"


class _EmptyRun:
    """Stands in for an Enumeration that never got built (Ctrl-C while building)."""

    def __init__(self, reason: str) -> None:
        self.complete = False
        self.stop_reason = reason
        self.graph = None
        self.engine = "none"
        self.stats: dict = {"solver_calls": 0, "seconds": 0}


def _left(args: argparse.Namespace) -> float | None:
    """What is left of ``--time-limit`` since the command started (``args.t0``)."""
    if args.time_limit is None:
        return None
    return max(0.01, args.time_limit - (time.monotonic() - getattr(args, "t0", time.monotonic())))


def _finest(world, time_limit: float | None = None, semantics: str = "strong"):
    from .tasks import finest

    return finest(world, time_limit, semantics)


def _coarsest_run(world, args, finest, progress):
    """The coarsest partitions on the engine ``--engine`` names, or the one that fits."""
    from .tasks import coarsest_run

    return coarsest_run(
        world,
        engine=args.engine,
        backend=args.backend,
        limit=args.limit,
        time_limit=_left(args),
        progress=progress,
        finest=finest,
        semantics=getattr(args, "semantics", "strong"),
        refuse_wide=_refuse_wide,
    )


#: bytes one belief of the all-sensors graph takes, at least (measured: 1.7-1.8 KiB with
#: its readings; docs/benchmarks.md)
BYTES_PER_BELIEF = 1024


def _refuse_wide(world, finest) -> None:
    """Refuse the all-sensors graph up front where one belief alone would have 2^k readings,
    or where the finest sensor's estimate of it is far past the memory bound."""
    from .beliefs import MAX_VISIBLE, GraphTooLarge

    bound = interrupts.memory_bound()
    if finest is not None and bound and finest.estimate * BYTES_PER_BELIEF > 2 * bound:
        raise GraphTooLarge(
            f"the all-sensors belief graph would hold at least {finest.estimate} beliefs, "
            f"about {finest.estimate * BYTES_PER_BELIEF >> 20} MiB, far past the memory bound "
            f"of {bound >> 20} MiB (--max-memory); the oracle engine runs at this size "
            "(jpsd check, jpsd enumerate --partition --coarsest, jpsd optimize)"
        )

    if finest is not None and finest.widest > MAX_VISIBLE:
        raise GraphTooLarge(
            f"a belief can see {finest.widest} observations at once: 2^{finest.widest} readings "
            "in the all-sensors belief graph, past the bound of "
            f"2^{MAX_VISIBLE}; the oracle engine runs at this size (jpsd check, "
            "jpsd enumerate --partition --coarsest, jpsd optimize)"
        )


def cmd_count(args: argparse.Namespace) -> int:
    from .engine import count_covers
    from .report import emit, human_count
    from .world import load_world

    world = load_world(args.world)
    cons = constraints_of(args)
    custom = load_custom(args.constraint)
    from .progress import Progress

    progress = Progress("upper covers", enabled=not args.quiet)
    try:
        res = count_covers(
            world,
            cons,
            custom=custom,
            backend=args.backend,
            solver=args.solver,
            time_limit=args.time_limit,
            progress=progress,
        )
    finally:
        progress.close()
    out = {
        "instance": world.name,
        "count": res.count if res.complete else None,
        "method": res.method,
        "complete": res.complete,
        "constraints": cons.as_dict(),
        "upper_covers": res.upper_covers,
        "stats": res.stats,
    }
    if not res.complete:
        out["lower_bound"] = res.count

    def text() -> list[str]:
        if res.complete:
            word = "sufficient cover" if res.count == 1 else "sufficient covers"
            return [f"{world.name}: {human_count(res.count)} {word} ({res.method})"]
        return [
            f"{world.name}: at least {human_count(res.count)} sufficient covers "
            f"(INCOMPLETE: time limit; {res.method})"
        ]

    emit(args.format, out, text)
    return 0 if res.complete else 3


def cmd_encode(args: argparse.Namespace) -> int:
    from .beliefs import BeliefGraph
    from .world import load_world

    world = load_world(args.world)
    enc = Encoding(BeliefGraph(world), constraints_of(args))
    for fn in load_custom(args.constraint):
        fn(enc)
    from .backends.pysat_backend import cnf_of

    cnf = cnf_of(enc)  # the encoding is plain data; CNF is one backend's translation
    with open(args.dimacs, "w") as f:
        f.write(f"c jpsd encoding of {world.name}; Y = {list(world.observations)}\n")
        f.write("c a model's true 'cover set' variables form a sufficient cover\n")
        for v in range(1, enc.pool.top + 1):
            meaning = enc.describe(v)
            if meaning != "auxiliary":
                f.write(f"c var {v} = {meaning}\n")
        f.write(f"p cnf {enc.pool.top} {len(cnf.clauses)}\n")
        for c in cnf.clauses:
            f.write(" ".join(map(str, c)) + " 0\n")
    print(f"wrote {args.dimacs}: {enc.pool.top} variables, {len(cnf.clauses)} clauses")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """Run the paper's explicit search and the engine; do they agree?"""
    from .baseline import explicit_search
    from .beliefs import BeliefGraph
    from .covers import to_labels
    from .engine import Enumeration
    from .world import load_world

    world = load_world(args.world)
    cons = constraints_of(args)
    graph = BeliefGraph(world)
    t0 = time.perf_counter()
    run = Enumeration(world, cons, backend=args.backend, solver=args.solver, graph=graph)
    engine = {r.cover for r in run}
    t_engine = time.perf_counter() - t0
    print(
        f"jpsd: engine done in {t_engine:.2f} s; running the paper's explicit search "
        f"(up to {args.time_limit:g} s)...",
        file=sys.stderr,
        flush=True,
    )
    base = explicit_search(world, cons, time_limit=args.time_limit, graph=graph)
    ys = world.observations
    out = {
        "instance": world.name,
        "constraints": cons.as_dict(),
        "engine": {
            "upper_covers": len(engine),
            "seconds": round(t_engine, 4),
            "backend": run.stats.get("backend"),
        },
        "baseline": {
            "finished": base.complete,
            "seconds": base.seconds,
            "tree_vertices": base.tree_vertices,
            "upper_covers": len(base.covers) if base.complete else None,
        },
    }
    if base.complete:
        b = set(base.covers)
        out["agree"] = b == engine
        only_e = sorted(engine - b)
        only_b = sorted(b - engine)
        if only_e or only_b:
            side, cover = ("engine", only_e[0]) if only_e else ("baseline", only_b[0])
            out["first_difference"] = {"only_in": side, "cover": to_labels(cover, ys)}
        out["ratio_baseline_over_engine"] = round(base.seconds / max(t_engine, 1e-9), 2)
    else:
        out["agree"] = None

    def text() -> list[str]:
        e, bl = out["engine"], out["baseline"]
        word = "upper cover" if e["upper_covers"] == 1 else "upper covers"
        lines = [
            f"{world.name}: engine {e['upper_covers']} {word} in {e['seconds']}s ({e['backend']})"
        ]
        if not base.complete:
            return lines + [
                f"  baseline NOT FINISHED after {bl['seconds']}s "
                f"({bl['tree_vertices']} tree vertices expanded)"
            ]
        lines.append(
            f"  baseline {bl['upper_covers']} {word} in {bl['seconds']}s "
            f"({bl['tree_vertices']} tree vertices); "
            + _speed_words(out["ratio_baseline_over_engine"])
        )
        if out["agree"]:
            return lines + ["  the answers agree"]
        d = out["first_difference"]
        return lines + [
            f"  DISAGREE: first difference, only in {d['only_in']}: {_fmt_sets(d['cover'])}"
        ]

    from .report import emit

    emit(args.format, out, text)
    if out["agree"] is None:
        return 3
    return 0 if out["agree"] else 1


def _speed_words(ratio: float) -> str:
    """baseline seconds / engine seconds, said the way round a reader expects."""
    if ratio >= 1:
        return f"engine {ratio:g}x faster"
    return f"baseline {1 / ratio:.3g}x faster"


def cmd_batch(args: argparse.Namespace) -> int:
    from .batch import run_batch

    cons = constraints_of(args)
    load_custom(args.constraint)  # a bad constraint file fails here, once, not per world
    if args.workers is not None and args.workers < 1:
        raise InputError("", "--workers", f"must be at least 1, got {args.workers}")
    if args.retries is not None and args.retries < 0:
        raise InputError("", "--retries", f"must be 0 or more, got {args.retries}")
    for p in args.paths:
        if not Path(p).exists():
            raise InputError(p, "PATH", "no such file or folder")
    from .batch import DEFAULT_TIME_LIMIT, BatchStopped, make_settings
    from .interrupts import parse_size
    from .report import emit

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
    if args.semantics != "strong" and args.run == "enumerate":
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


def cmd_render(args: argparse.Namespace) -> int:
    from .beliefs import BeliefGraph
    from .covers import parse_cover
    from .engine import Enumeration
    from .render import render_to_file
    from .report import set_words
    from .world import load_world, read_document

    world = load_world(args.world)
    graph = None  # the all-sensors graph, built only for what needs it
    cover = None
    note = ""
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError("", "--time-limit", f"must be positive, got {args.time_limit}")
    if args.cover and args.upper:
        raise InputError("", "--cover", "give --cover or --upper, not both")
    plain = not world.stipulations and constraints_of(args) == Constraints() and not args.constraint
    if args.cover:
        cover = parse_cover(read_document(args.cover), world.observations, source=args.cover)
    elif args.what in ("plan", "sensor") and not args.upper and plain:
        # the plan a person can read: the cheapest sufficient sensor's (oracle engine),
        # and at once "nothing suffices" when even the finest sensor fails
        from .optimizer import optimize

        r = optimize(world, time_limit=args.time_limit or RENDER_SECONDS)
        if r.cover is None:
            cover = tuple(1 << i for i in range(len(world.observations)))
            note = "no sensor suffices: this is why even the finest sensor fails"
        else:
            cover = r.cover
            how = "" if r.optimal else ", not proved the cheapest"
            words = "  ".join(set_words(m, world.observations) for m in cover)
            note = (
                f"the cheapest sufficient sensor ({r.cost} readings{how}): {words}; "
                "--upper N draws an upper cover instead"
            )
    elif args.what in ("plan", "sensor", "conflicts"):
        n = args.upper or 1
        if n < 1:
            raise InputError("", "--upper", f"must be at least 1, got {n}")
        graph = BeliefGraph(world)
        run = Enumeration(
            world,
            constraints_of(args),
            graph=graph,
            limit=n,
            custom=load_custom(args.constraint),
            time_limit=args.time_limit,
        )
        # past LISTED_Y the local part stands for the cover (same plan, same verdict)
        big = len(world.observations) > LISTED_Y
        found = [r.local.local if big and r.local is not None else r.cover for r in run]
        if len(found) >= n:
            cover = found[n - 1]
        elif args.upper and run.complete:
            raise InputError(args.world, "--upper", f"there are only {len(found)} upper covers")
        elif args.upper:
            print(
                f"jpsd render: stopped: {run.stop_reason} before upper cover {n}; nothing written",
                file=sys.stderr,
            )
            return 3
        else:  # no sufficient sensor at all: draw why the finest one fails
            cover = tuple(1 << i for i in range(len(world.observations)))
    if graph is None and args.what in ("plan", "conflicts"):
        # a plan lives on its own sensor's beliefs: no all-sensors graph needed
        graph = BeliefGraph(world, cover=cover) if args.what == "plan" else BeliefGraph(world)
    print(render_to_file(world, args.what, args.output, cover=cover, graph=graph))
    if note:
        print(f"  {note}")
    return 0


#: seconds ``render --what plan`` gives the search for the cheapest sensor without --time-limit
RENDER_SECONDS = 30.0


def _memory_words() -> str:
    """Which size bound stopped a run: the process's memory, or one sensor's beliefs."""
    if interrupts.memory_hit():
        return "the memory bound (--max-memory)"
    return "the belief bound (one sensor's own graph passed --max-beliefs)"


def cmd_distinctions(args: argparse.Namespace) -> int:
    from .distinguish import distinctions
    from .report import conflict_words, emit, one_conflict, set_words
    from .world import load_world, require_plain

    world = load_world(args.world)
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
            f"oracle engine, {d.stats.get('oracle_calls', 0)} sensors checked"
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
        out += [f"  {set_words(m, ys)}" for m in big] or ["  none beyond single observations"]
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
    from .optimizer import optimize, pareto, read_weights
    from .report import emit, plural, set_words
    from .world import load_world, read_document

    world = load_world(args.world)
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


def cmd_report(args: argparse.Namespace) -> int:
    from .batch import write_atomic
    from .htmlreport import build_report
    from .world import load_world

    world = load_world(args.world)
    if args.pictures < 0:
        raise InputError("", "--pictures", f"must be 0 or more, got {args.pictures}")
    if args.plan < 1:
        raise InputError("", "--plan", f"must be at least 1, got {args.plan}")
    catalogue = None
    if args.catalogue:
        from .design import read_catalogue
        from .world import read_document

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
    if data.get("hopeless"):
        what = "no sensor suffices: even the finest sensor fails"
    elif data.get("all_sensors"):
        what = "the cheapest sensor only: the all-sensors belief graph is too large"
    print(f"wrote {out} ({what}, {len(page) // 1024} KiB" + (split if budget else "") + ")")
    if data.get("all_sensors"):
        return 0 if data.get("cheapest", {}).get("optimal") else 3
    return 0 if data["complete"] else 3


def cmd_design(args: argparse.Namespace) -> int:
    from .design import design, product, read_catalogue
    from .report import emit, plural
    from .world import load_world, read_document

    world = load_world(args.world)
    parts = read_catalogue(read_document(args.catalogue), world, args.catalogue)
    if args.max_cost is not None and args.max_cost < 0:
        raise InputError("", "--max-cost", f"must be 0 or more, got {args.max_cost}")
    d = design(world, parts, time_limit=args.time_limit, max_cost=args.max_cost)
    doc = d.to_json()
    plans = {}
    if args.plans:
        from .oracle import certified_check

        n = len(world.observations)
        by_name = {p.name: p for p in parts}
        for c in d.minimal:
            cover = product([by_name[x] for x in c.components], n)
            plans[c.components] = certified_check(world, cover, expect=True)[0].plan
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
            out.append("INCOMPLETE: the time limit stopped the search; more minimal sets may exist")
        return out

    emit(args.format, doc, text)
    return 0 if d.complete else 3


def cmd_import(args: argparse.Namespace) -> int:
    from .importers import importer
    from .world import world_from_dict

    if args.format_name == "pomdp":
        opts: dict = dict(
            goal=args.goal,
            goal_reward=args.goal_reward,
            goal_action=args.goal_action,
            dead=args.dead,
            threshold=args.threshold,
            act_first=args.act_first,
        )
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
    doc = importer(args.format_name).read(args.file, name=args.name, **opts)
    world = world_from_dict(doc, source=args.file)  # what it wrote is a valid world
    text = json.dumps(doc, indent=1) + "\n"
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    n_obs = len(world.observation_vertices)
    print(
        f"jpsd import {args.format_name}: {args.output or 'stdout'}: {n_obs} observation "
        f"vertices, {len(world.action_vertices)} action vertices, |Y| = "
        f"{len(world.observations)}, {len(world.initial)} initial. {doc['description']}",
        file=sys.stderr,
    )
    return 0


def cmd_examples(args: argparse.Namespace) -> int:
    from . import resources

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
    from . import resources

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
