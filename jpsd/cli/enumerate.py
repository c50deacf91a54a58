"""The all-sensors commands: ``enumerate``, ``count``, ``encode`` and ``compare``."""

from __future__ import annotations

import argparse
import os
import pickle
import signal
import sys
import time

from ..encode.encoding import Constraints, Encoding
from ..errors import InputError
from ..runtime import interrupts
from ..runtime.run import Deadline, EmptyRun, Stop
from ..sensing.covers import finest_cover
from ..tasks import NoSensor, upper_run
from ..world.constraints import load_custom
from .common import _DeferredInterrupt, _finest, _fmt_sets, _left, constraints_of, load


def cmd_enumerate(args: argparse.Namespace) -> int:
    from ..report.reporters import JsonlReporter, JsonReporter, TextReporter

    args.t0 = time.monotonic()
    out = _DeferredInterrupt()
    try:
        signal.signal(signal.SIGINT, out)
    except ValueError:  # not the main thread (embedded use): plain Ctrl-C
        pass
    world = load(args)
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
    from ..runtime.progress import Progress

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
        from ..world.model import require_plain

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
        if args.coarsest and not (finest is not None and not finest.sufficient):
            run = _coarsest_run(world, args, finest, progress)
        else:
            run = upper_run(
                world, constraints=cons, custom=custom, mode=mode, engine=args.engine,
                backend=args.backend, solver=args.solver, limit=args.limit,
                time_limit=_left(args), progress=progress, finest=finest,
                refuse_wide=_refuse_wide,
            )  # fmt: skip
            _refuse_lazy_sets(world, args, run)
    except KeyboardInterrupt:  # during the belief graph or the encoding
        run = EmptyRun(Stop(interrupts.stop_reason()))
        interrupted = True
    n = 0
    off = None  # the worker re-checking and reporting covers (jpsd.runtime.offload)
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
            offload_at = _offload_at(run, args)
            try:
                for item in it:
                    n += 1
                    if off is not None:
                        with out.held():  # (the next Ctrl-C waits until both are done)
                            off.submit(pickle.dumps((n, item)))
                            off.flush(out.write)
                        continue
                    rep.cover(n, item)
                    if n == offload_at:
                        with out.held():  # (a Ctrl-C mid-fork would leave a worker unseen)
                            off = _offload(run, rep)
            except KeyboardInterrupt:  # Ctrl-C (or the memory bound) outside a solver call
                interrupted = True
                it.close()  # finishes the run's bookkeeping (stats, solver cleanup)
                run.stop = Stop(interrupts.stop_reason())
    except KeyboardInterrupt:
        interrupted = True
    except BaseException:
        if off is not None:
            off.close()
        raise
    if run.stop_reason == "interrupted" or (
        run.stop_reason == "memory" and interrupts.memory_hit()
    ):
        interrupted = True  # a size bound (MemoryLimit) that is no Ctrl-C stays exit 3
    progress.close()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the closing bytes always get out
    out.pending = False
    if off is not None:  # the covers found are all written, whatever stopped the run
        off.finish(out.write)
    why = _why_empty(world, run, cons, bool(custom)) if n == 0 and run.complete else ""
    from ..search.lazycovers import LazyEnumeration

    if not run.complete and isinstance(run, LazyEnumeration):
        # the oracle engine's list is open: name the questions that answer at this size,
        # and the sufficient sensor it was coarsening when it stopped, if any
        said = []
        ks = run.setting.unfinished
        if ks is not None:
            from ..sensing.words import conflict_words

            said.append(
                "stopped while coarsening a sufficient sensor toward an upper cover: it "
                f"must {conflict_words(ks, world.observations, most=4)} (a coarser one may "
                'suffice too; --format json gives it as "unfinished")'
            )
        if not interrupted:
            said.append(
                "the list is not complete: jpsd optimize gives the cheapest sufficient sensor "
                "with its proof, and enumerate --partition --coarsest the deterministic ones"
            )
        why = "\n".join(said)
    rep.tail(run, n, mode, why)
    if interrupted:
        return interrupts.exit_code()
    return 0 if run.complete else 3


#: up to this many observations the sufficient partitions are counted up front (Bell(7) = 877)
CHEAP_PARTITIONS_Y = 7


def _cheap_partition_count(world, run, cons: Constraints, custom, args) -> str:
    """Under plain --partition every sufficient partition is an answer: say how many, if cheap."""
    from ..sensing.checker import suffices
    from ..sensing.covers import set_partitions

    plain = cons == Constraints(partition=True) and not custom and not args.all
    n_obs = len(world.observations)
    if not plain or run.graph is None or n_obs > CHEAP_PARTITIONS_Y or args.coarsest:
        return ""
    k = sum(1 for p in set_partitions(n_obs) if suffices(run.graph, p))
    return f"{k} sufficient {'partition' if k == 1 else 'partitions'} in all"


#: past this many covers a long list's re-checks and reports go to a second core (a fork
#: costs milliseconds; short lists stay in one process)
OFFLOAD_AFTER = 32


def _offload_at(run, args: argparse.Namespace) -> int | None:
    """After which cover the worker takes over (None: never): only where the run can
    defer its re-checks (the local and general engines), the platform forks and there are
    two cores (``--jobs 2`` asks for it from the first cover on, ``--jobs 1`` never)."""
    from ..runtime.offload import CAN_FORK

    if args.jobs == 1 or not hasattr(run, "deferred") or not CAN_FORK:
        return None
    if args.jobs == 2:
        return 1  # (the first cover in this process: every module the work needs loads)
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return OFFLOAD_AFTER if cores >= 2 else None


def _offload(run, rep):
    """A forked worker that re-checks (:meth:`~jpsd.search.engine.Enumeration.finish`)
    and reports each cover the run now yields unchecked, in the reporter's words."""
    from ..runtime.offload import Offload

    def work(payload: bytes) -> str:  # (in the child: its own copy of run and rep)
        i, found = pickle.loads(payload)
        texts: list[str] = []
        rep.w = texts.append
        rep.cover(i, run.finish(found))
        return "".join(texts)

    off = Offload(work)
    run.deferred = True
    return off


def _why_empty(world, run, cons: Constraints, custom: bool) -> str:
    """Say why no cover came out: a hopeless world, or constraints too strict."""
    clash = cons.conflicts_in(len(world.observations))
    if clash:
        return f"these constraints admit no cover: {clash}"
    from ..errors import TimeLimit
    from ..sensing.beliefs import GraphTooLarge
    from ..sensing.certify import certified_check

    if isinstance(run, NoSensor):
        res = run.finest
    else:
        finest = finest_cover(len(world.observations))
        try:  # after the run: a few seconds at most
            res = certified_check(world, finest, Deadline.within(3).at)[0]
        except (TimeLimit, GraphTooLarge):
            return "no cover was found"
    if not res.sufficient and not world.stipulations:
        from ..sensing.checker import nothing_suffices

        return nothing_suffices(res)
    if cons == Constraints() and not custom:
        return "no cover suffices (with stipulations a finer sensor may reveal too much)"
    how = "the finest sensor suffices" if res.sufficient else "some sensor may suffice"
    return f"{how}, but no cover meets the constraints: they are too strict"


def _coarsest_run(world, args, finest, progress):
    """The coarsest partitions on the engine ``--engine`` names, or the one that fits."""
    from ..tasks import coarsest_run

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


def _refuse_lazy_sets(world, args, run) -> None:
    """``--sets`` past |Y| = LISTED_Y has no list on the oracle engine: said before it runs."""
    from ..search.lazycovers import LazyEnumeration
    from ..sensing.covers import LISTED_Y

    if isinstance(run, LazyEnumeration) and args.sets and len(world.observations) > LISTED_Y:
        raise InputError(
            "",
            "--sets",
            f"upper covers on the oracle engine list their sets up to |Y| = {LISTED_Y}; "
            "their conflicts and largest readings ('maximal') say the whole answer",
        )


#: bytes one belief of the all-sensors graph takes, at least (measured: 1.7-1.8 KiB with
#: its readings; docs/history.md)
BYTES_PER_BELIEF = 1024


def _refuse_wide(world, finest) -> None:
    """Refuse the all-sensors graph up front where one belief alone would have 2^k readings,
    or where the finest sensor's estimate of it is far past the memory bound."""
    from ..sensing.beliefs import MAX_VISIBLE, GraphTooLarge

    bound = interrupts.memory_bound()
    if finest is not None and bound and finest.estimate * BYTES_PER_BELIEF > 2 * bound:
        raise GraphTooLarge(
            f"the all-sensors belief graph would hold at least {finest.estimate} beliefs, "
            f"about {finest.estimate * BYTES_PER_BELIEF >> 20} MiB, far past the memory bound "
            f"of {bound >> 20} MiB (--max-memory); the oracle engine runs at this size "
            "(--engine oracle or auto; jpsd check, jpsd optimize)"
        )

    if finest is not None and finest.widest > MAX_VISIBLE:
        raise GraphTooLarge(
            f"a belief can see {finest.widest} observations at once: 2^{finest.widest} readings "
            "in the all-sensors belief graph, past the bound of "
            f"2^{MAX_VISIBLE}; the oracle engine runs at this size (--engine oracle or auto; "
            "jpsd check, jpsd optimize)"
        )


def cmd_count(args: argparse.Namespace) -> int:
    from ..report.reporters import emit, human_count
    from ..search.engine import count_covers

    world = load(args)
    cons = constraints_of(args)
    custom = load_custom(args.constraint)
    from ..runtime.progress import Progress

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
    from ..sensing.beliefs import BeliefGraph

    world = load(args)
    enc = Encoding(BeliefGraph(world), constraints_of(args))
    for fn in load_custom(args.constraint):
        fn(enc)
    from ..backends.pysat_backend import cnf_of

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
    from ..search.baseline import explicit_search
    from ..search.engine import Enumeration
    from ..sensing.beliefs import BeliefGraph
    from ..sensing.covers import to_labels

    world = load(args)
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
        bword = "upper cover" if bl["upper_covers"] == 1 else "upper covers"
        lines.append(
            f"  baseline {bl['upper_covers']} {bword} in {bl['seconds']}s "
            f"({bl['tree_vertices']} tree vertices); " + _speed_words(base.seconds, t_engine)
        )
        if out["agree"]:
            return lines + ["  the answers agree"]
        d = out["first_difference"]
        return lines + [
            f"  DISAGREE: first difference, only in {d['only_in']}: {_fmt_sets(d['cover'])}"
        ]

    from ..report.reporters import emit

    emit(args.format, out, text)
    if out["agree"] is None:
        return 3
    return 0 if out["agree"] else 1


def _speed_words(baseline: float, engine: float) -> str:
    """Which was faster and by how much, said the way round a reader expects (a run under
    a millisecond has no ratio worth printing: a tiny world can take 0 s)."""
    if min(baseline, engine) < 1e-3:
        faster = "engine" if engine <= baseline else "baseline"
        return f"{faster} faster (under a millisecond)" if baseline != engine else "level"
    ratio = baseline / engine
    if ratio >= 1:
        return f"engine {round(ratio, 2):g}x faster"
    return f"baseline {1 / ratio:.3g}x faster"
