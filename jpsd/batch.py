"""``jpsd batch``: run every world under some folders, one result file each.

Each world runs in its own worker process (``python -m jpsd.batch WORLD
SETTINGS OUT``), at most ``--workers`` at a time, so a crash, a hang or a bad
file in one world is recorded and never stops or loses the others. A worker
that outlives its time limit by a grace period is killed and recorded as a
time-out. Results are written atomically (write, then rename); a rerun skips
every world whose result is complete and whose world file and settings are
unchanged (``--force`` reruns). Ctrl-C stops the workers and still writes the
summary of everything finished.
"""

from __future__ import annotations

import csv
import fnmatch
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

WORLD_SUFFIXES = (".json", ".yaml", ".yml")
DEFAULT_EXCLUDE = ("expected.json", "*/sensors/*", "MANIFEST.json")
GRACE = 30.0
#: per-world time limit when none is given, so one huge world cannot stall a batch
DEFAULT_TIME_LIMIT = 600.0
LOCK_NAME = ".jpsd-batch.lock"


def looks_like_world(path: Path) -> bool:
    """A cheap sniff: cover files, sensor maps and other JSON are not worlds.

    A file that looks like a world but is broken still counts as one (and is
    recorded as bad input); only documents without any world field are skipped.
    """
    if path.suffix.lower() != ".json":
        return True
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 20)
        doc = json.loads(head)
    except (OSError, ValueError):
        return True  # unreadable or cut off: let the worker say what is wrong
    if not isinstance(doc, dict):
        return False
    return bool({"edges", "observation_vertices", "action_vertices", "initial"} & set(doc))


def prepare_out(out: Path) -> None:
    """Refuse an --out that cannot hold results, before any work (one line, exit 2)."""
    from .errors import InputError

    if out.exists() and not out.is_dir():
        raise InputError(str(out), "--out", "exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".jpsd-probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        why = err.strerror or str(err)
        raise InputError(str(out), "--out", f"cannot write results there: {why}") from None


def take_lock(out: Path):
    """An exclusive lock on --out for this run; a second run is refused, naming the first."""
    import fcntl

    from .errors import InputError

    f = open(out / LOCK_NAME, "a+")  # noqa: SIM115 - held for the whole run
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.seek(0)
        other = f.read().strip() or "?"
        f.close()
        raise InputError(
            str(out), "--out", f"another jpsd batch (process {other}) is writing here"
        ) from None
    f.seek(0)
    f.truncate()
    f.write(str(os.getpid()))
    f.flush()
    return f


def _die_with_parent() -> None:
    """In the worker, before exec: the kernel kills it when the batch parent dies."""
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:  # noqa: BLE001 - not Linux: the worker's own parent check remains
        pass


def find_worlds(paths: list[str], exclude: tuple[str, ...] = DEFAULT_EXCLUDE) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        files = [p] if p.is_file() else sorted(f for f in p.rglob("*") if f.is_file())
        for f in files:
            if f.suffix.lower() not in WORLD_SUFFIXES:
                continue
            s = f.as_posix()
            if any(fnmatch.fnmatch(f.name, e) or fnmatch.fnmatch(s, e) for e in exclude):
                continue
            out.append(f)
    return out


def result_name(world: Path) -> str:
    """A flat, unique, readable file name for a world's result."""
    rel = world.resolve()
    try:
        rel = rel.relative_to(Path.cwd())
    except ValueError:
        pass
    stem = "__".join(rel.with_suffix("").parts[-4:])
    digest = hashlib.sha1(str(world.resolve()).encode()).hexdigest()[:6]
    return f"{stem}-{digest}.json"


def settings_key(world: Path, settings: dict[str, Any]) -> str:
    h = hashlib.sha256()
    try:
        h.update(world.read_bytes())
    except OSError:
        h.update(b"<unreadable>")
    h.update(json.dumps(settings, sort_keys=True).encode())
    for c in settings.get("custom", []):  # an edited constraint file reruns the world
        try:
            h.update(Path(c).read_bytes())
        except OSError:
            h.update(b"<unreadable>")
    return h.hexdigest()


def write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


# -- the worker ------------------------------------------------------------------


def run_world(world_path: str, settings: dict[str, Any]) -> dict[str, Any]:
    """Everything batch records about one world (runs inside the worker)."""
    from .beliefs import BeliefGraph
    from .commands import load_custom
    from .constraints import Constraints
    from .covers import count_union
    from .engine import Enumeration, count_covers
    from .errors import InputError
    from .world import load_world

    t0 = time.perf_counter()
    base: dict[str, Any] = {"world": world_path, "settings": settings}
    try:
        world = load_world(world_path)
    except InputError as err:
        return {**base, "status": "bad input", "error": str(err), "complete": False}
    cons = Constraints(**settings["constraints"])
    limit = settings.get("time_limit")
    from .errors import TimeLimit

    try:
        graph = BeliefGraph(world, deadline=None if limit is None else time.monotonic() + limit)
    except TimeLimit:
        return {
            **base,
            "status": "time-out",
            "instance": world.name,
            "complete": False,
            "error": "time limit while building the belief graph",
        }
    custom = load_custom(settings.get("custom", []))
    run = Enumeration(
        world, cons, backend=settings["backend"], time_limit=limit, graph=graph, custom=custom
    )
    items = list(run)
    small = len(world.observations) <= 16
    # the explicit sets only where they are listed anyway; the local part otherwise
    uppers = [r.cover if small else r.local.local for r in items]
    if len(world.observations) > 16:
        count, method = None, "not counted: exact counting needs 2^|Y| work past |Y| = 16"
    elif run.complete and cons.outputs is None and not custom:
        count: int | None = count_union(uppers, graph.full_y)
        method = "inclusion-exclusion over upper covers"
    elif run.complete:
        left = None if limit is None else max(0.0, limit - (time.perf_counter() - t0))
        res = count_covers(world, cons, backend=settings["backend"], time_limit=left, custom=custom)
        count, method = (res.count if res.complete else None), res.method
    else:
        count, method = None, "not counted: enumeration incomplete"
    out = {
        **base,
        "status": "ok" if run.complete else "time-out",
        "instance": world.name,
        "states": len(world.vertices),
        "observations": list(world.observations),
        "beliefs": len(graph),
        "upper_covers": len(items),
        "covers": [r.sets for r in items] if len(world.observations) <= 16 else None,
        "conflicts": [[list(graph.labels_of(k)) for k in r.conflicts] for r in items],
        "first_plan": items[0].plan.to_json() if items else None,
        "count": count,
        "count_method": method,
        "complete": run.complete,
        "stats": run.stats,
    }
    if settings.get("compare"):
        from .baseline import explicit_search

        b = explicit_search(world, cons, time_limit=limit, graph=graph)
        out["baseline"] = {
            "finished": b.complete,
            "seconds": b.seconds,
            "tree_vertices": b.tree_vertices,
            "agree": (set(b.covers) == set(uppers))
            if b.complete and run.complete and small
            else None,
        }
    if settings.get("render"):
        from .render import render_to_file

        pic = {}
        # the world always; the plan of the first upper cover when there is one
        for what in ("world", "plan") if items else ("world",):
            target = Path(settings["out"]) / (Path(settings["name"]).stem + f".{what}.svg")
            cover = uppers[0] if items else None
            pic[what] = render_to_file(world, what, target, cover=cover, graph=graph)
        out["pictures"] = pic
    if settings.get("report"):
        from .htmlreport import build_report

        left = None if limit is None else max(1.0, limit - (time.perf_counter() - t0))
        page, _ = build_report(world, time_limit=left, constraints=cons, custom=custom)
        target = Path(settings["out"]) / (Path(settings["name"]).stem + ".html")
        write_atomic(target, page)
        out["report"] = target.name
    out["seconds"] = round(time.perf_counter() - t0, 4)
    return out


def _watch_parent(parent: int) -> None:
    """Exit when the batch parent is gone (where PR_SET_PDEATHSIG is not available)."""
    import threading

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _worker_main(argv: list[str]) -> int:
    world, settings_json, target = argv
    _watch_parent(os.getppid())
    settings = json.loads(settings_json)
    try:
        res = run_world(world, settings)
    except Exception as err:  # recorded per world; batch goes on
        res = {
            "world": world,
            "settings": settings,
            "status": "crash",
            "error": f"{type(err).__name__}: {err}",
            "complete": False,
        }
    res["key"] = settings_key(Path(world), settings)
    write_atomic(Path(target), json.dumps(res) + "\n")
    return 0


# -- the parent ----------------------------------------------------------------------

COLUMNS = [
    "world",
    "status",
    "states",
    "|Y|",
    "beliefs",
    "upper covers",
    "count",
    "seconds",
    "complete",
]


def _row(res: dict[str, Any]) -> list[Any]:
    return [
        res.get("world"),
        res.get("status"),
        res.get("states", ""),
        len(res["observations"]) if "observations" in res else "",
        res.get("beliefs", ""),
        res.get("upper_covers", ""),
        "" if res.get("count") is None else res["count"],
        res.get("seconds", ""),
        res.get("complete", False),
    ]


def write_summary(out: Path, results: list[dict[str, Any]], note: str = "") -> None:
    rows = [_row(r) for r in sorted(results, key=lambda r: str(r.get("world")))]
    with open(out / ".summary.csv.tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        w.writerows(rows)
    os.replace(out / ".summary.csv.tmp", out / "summary.csv")
    lines = [
        "| " + " | ".join(c.replace("|", "\\|") for c in COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    for r, res in zip(rows, sorted(results, key=lambda r: str(r.get("world"))), strict=True):
        cells = [str(c) for c in r]
        if res.get("error"):
            cells[1] += f": {res['error']}"
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    head = f"{note}\n\n" if note else ""
    write_atomic(out / "summary.md", head + "\n".join(lines) + "\n")
    if any(r.get("report") for r in results):
        write_index(out, results)


def write_index(out: Path, results: list[dict[str, Any]]) -> None:
    """index.html: one row per world, linking its report page."""
    import html

    rows = []
    for r in sorted(results, key=lambda r: str(r.get("world"))):
        name = html.escape(str(r.get("instance") or r.get("world")))
        link = f'<a href="{html.escape(r["report"])}">{name}</a>' if r.get("report") else name
        rows.append(
            f"<tr><td>{link}</td><td>{html.escape(str(r.get('status')))}</td>"
            f"<td>{r.get('upper_covers', '')}</td><td>{r.get('beliefs', '')}</td></tr>"
        )
    page = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>jpsd batch</title></head><body>"
        "<h1>jpsd batch</h1><table><tr><th>world</th><th>status</th><th>upper covers</th>"
        "<th>beliefs</th></tr>" + "".join(rows) + "</table></body></html>\n"
    )
    write_atomic(out / "index.html", page)


def run_batch(
    paths: list[str],
    out: Path,
    settings: dict[str, Any],
    *,
    workers: int | None = None,
    force: bool = False,
    progress: bool = True,
) -> tuple[list[dict[str, Any]], bool]:
    """Run every world; return (all results, finished without interruption)."""
    prepare_out(out)
    lock = take_lock(out)
    try:
        return _run_locked(paths, out, settings, workers=workers, force=force, progress=progress)
    finally:
        lock.close()


def _run_locked(paths, out, settings, *, workers, force, progress):
    found = find_worlds(paths)
    worlds = [w for w in found if looks_like_world(w)]
    skipped = [w for w in found if w not in set(worlds)]
    for w in skipped:
        print(f"jpsd batch: note: skipped {w}: not a world file", file=sys.stderr)
    workers = workers or os.cpu_count() or 1
    results: dict[str, dict[str, Any]] = {}
    todo: list[tuple[Path, Path]] = []
    for w in worlds:
        target = out / result_name(w)
        s = {**settings, "out": str(out), "name": target.name}
        if not force and target.exists():
            try:
                old = json.loads(target.read_text())
                if old.get("complete") and old.get("key") == settings_key(w, s):
                    results[str(w)] = old
                    continue
            except (OSError, json.JSONDecodeError):
                pass
        todo.append((w, target))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=len(worlds),
            initial=len(results),
            unit="world",
            file=sys.stderr,
            desc="jpsd batch",
        )
    running: list[tuple[subprocess.Popen, Path, Path, float]] = []
    limit = settings.get("time_limit")
    hard = None if limit is None else limit * (3 if settings.get("compare") else 2) + GRACE
    finished = True

    def collect(proc, w, target, t0, killed=False):
        res = None
        if not killed and target.exists():
            try:
                res = json.loads(target.read_text())
                if res.get("key") != settings_key(
                    w, {**settings, "out": str(out), "name": target.name}
                ):
                    res = None
            except (OSError, json.JSONDecodeError):
                res = None
        if res is None:
            err = (
                proc.stderr.read().decode(errors="replace").strip().splitlines()
                if proc.stderr
                else []
            )
            status = "time-out (killed)" if killed else "crash"
            res = {
                "world": str(w),
                "status": status,
                "complete": False,
                "error": err[-1] if err else f"exit code {proc.returncode}",
                "seconds": round(time.perf_counter() - t0, 2),
            }
            write_atomic(target, json.dumps(res) + "\n")
        results[str(w)] = res
        if bar:
            bar.update(1)

    try:
        queue = list(todo)
        while queue or running:
            while queue and len(running) < workers:
                w, target = queue.pop(0)
                s = {**settings, "out": str(out), "name": target.name}
                if target.exists():
                    target.unlink()
                proc = subprocess.Popen(
                    [sys.executable, "-m", "jpsd.batch", str(w), json.dumps(s), str(target)],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE,
                    preexec_fn=_die_with_parent,  # noqa: PLW1509 - prctl only, no locks
                )
                running.append((proc, w, target, time.perf_counter()))
            time.sleep(0.05)
            still = []
            for proc, w, target, t0 in running:
                if proc.poll() is not None:
                    collect(proc, w, target, t0)
                elif hard is not None and time.perf_counter() - t0 > hard:
                    proc.kill()
                    proc.wait()
                    collect(proc, w, target, t0, killed=True)
                else:
                    still.append((proc, w, target, t0))
            running = still
    except KeyboardInterrupt:
        finished = False
        for proc, *_ in running:
            proc.kill()
        for proc, *_ in running:
            proc.wait()
    finally:
        if bar:
            bar.close()
        limit_note = f"Per-world time limit: {limit} s." if limit is not None else ""
        write_summary(out, list(results.values()), limit_note)
    return list(results.values()), finished


if __name__ == "__main__":
    sys.exit(_worker_main(sys.argv[1:]))
