"""Reporters: one per output format, so commands never branch on ``--format``.

An enumeration report is ``head`` once, ``cover`` per upper cover as it is
found, and ``tail`` once; the JSON reporter streams one valid object (SPEC
section 8) through a writer that an interrupt cannot cut mid-value.

Words for conflicts (SPEC section 9): a conflict ``{a, b}`` reads "tell a
from b"; a larger one ``{a, b, c}`` reads "never show a, b and c in one reading".

Examples
--------
>>> conflict_words([0b011, 0b1100], ("a", "b", "c", "d"))
'tell a from b; tell c from d'
>>> conflict_words([0b111], ("a", "b", "c"))
'never show a, b and c in one reading'
>>> human_count(10**20)
'100000000000000000000 (≈ 1.0e20)'
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Sequence
from typing import Any

from ..sensing.covers import LISTED_Y
from ..sensing.words import conflict_words, human_count, labels, one_conflict, plural, set_words

__all__ = ["conflict_words", "human_count", "labels", "one_conflict", "plural", "set_words"]


def _props_line(p: dict[str, Any], largest: int | None = None) -> str:
    """The properties in one line. For an upper cover (down-closed: every subset of a
    reading is one too) ``largest`` is its number of largest readings, the sensor a
    user would build; ``outputs`` then counts every member, and is called ``sets``."""
    out = []
    if largest is not None:
        out.append(f"largest readings={largest}")
        if p.get("outputs") is not None:
            out.append(f"sets={human_count(p['outputs'])} (with every subset)")
    elif p.get("outputs") is not None:
        out.append(f"readings={human_count(p['outputs'])}")
    if p.get("max_overlap") is not None:
        out.append(f"max_overlap={p['max_overlap']}")
    out.append(f"partition={p['partition']}")
    if p.get("width") is not None:  # None: readings of different sizes
        out.append(f"width={p['width']}")
    if "contiguous" in p:
        out.append(f"contiguous={p['contiguous']}")
    return " ".join(out)


#: a cover listed set by set in text shows at most this many
MAX_TEXT_SETS = 24


class TextReporter:
    """Readable text: conflicts in words first, one block per upper cover."""

    def __init__(self, write: Callable[[str], None], *, plans: bool, readings: bool) -> None:
        self.w = write
        self.plans = plans
        self.readings = readings
        self._word: str | None = None  # what the list's items are called (head says)

    def head(self, world, run, mode: str, constraints: dict[str, Any]) -> None:
        ys = world.observations
        what = "every sufficient cover" if mode == "all" else "upper covers"
        # under the partition constraint alone every sufficient partition is an upper
        # cover (none contains another): the list is called what it is
        self._word = "sufficient partition" if constraints.get("partition") else None
        if constraints.get("coarsest"):
            self._word = None
            what = "the coarsest sufficient partitions"
            if constraints.get("semantics") == "almost-sure":
                what += " (goal reached with probability 1)"
            constraints = {}
        graph = f", {plural(len(run.graph), 'belief')}" if run.graph is not None else ""
        how = run.engine if run.engine.endswith("check") else f"{run.engine} engine"
        if "local_sets" in run.stats:
            how += f", {plural(run.stats['local_sets'], 'local set')}"
        cons = f" under {constraint_words(constraints)}" if constraints else ""
        show = "{" + ",".join(ys) + "}" if len(ys) <= LISTED_Y else f"{len(ys)} observations"
        self.w(f"{world.name}: Y = {show}{graph}; {what}{cons} ({how})\n")

    def notes(self, notes: Sequence[str]) -> None:
        """Said up front, before any cover."""
        if notes:
            self.w("".join(f"note: {x}\n" for x in notes))

    def cover(self, i: int, item) -> None:
        ys = item.observations
        p = item.properties
        lines: list[str] = []
        largest = None
        if item.local is not None or getattr(item, "down_closed", False) or _down_closed(item):
            ks = item.conflicts
            if ks:
                lines.append(f"[{i}] must {conflict_words(ks, ys, most=12)}")
                lines.append("    every other merge is fine")
            else:
                lines.append(f"[{i}] no distinction needed: one reading for everything suffices")
            mx = item.maximal(8)
            if mx is not None and len(mx) > 1:
                text = " ".join(set_words(m, ys) for m in mx)
                if len(text) <= 160:
                    lines.append("    largest readings: " + text)
            every = item.maximal(10**6)
            largest = None if every is None else len(every)
        else:
            shown = item.cover[:MAX_TEXT_SETS]
            sets = " ".join(set_words(m, ys) for m in shown)
            more = len(item.cover) - len(shown)
            tail = f" ... and {more} more (--format json lists them)" if more else ""
            lines.append(f"[{i}] {plural(len(item.cover), 'set')}: {sets}{tail}")
            if len(item.cover) <= 12:
                from ..sensing.covers import sensor_map

                sm = sensor_map(item.cover, ys)
                lines.append(
                    "    sensor map: "
                    + "  ".join(f"{y}->{','.join(map(str, r))}" for y, r in sm.items())
                )
        lines.append("    " + _props_line(p, largest))
        if getattr(item, "note", ""):
            lines.append("    note: " + item.note)
        if self.plans:
            if item.plan is None:  # almost-sure, and only a randomised plan wins
                lines.append("    plan: choose at random among the actions that keep the goal sure")
            else:
                lines += ["    " + ln for ln in item.plan.lines(readings=self.readings)]
        self.w("\n".join(lines) + "\n")

    def tail(self, run, n: int, mode: str, note: str = "") -> None:
        word = "cover" if mode == "all" else getattr(self, "_word", None) or "upper cover"
        if run.stats.get("engine", "").endswith("(coarsest partitions)"):
            word = "coarsest partition"
        state = "complete" if run.complete else f"stopped: {run.stop_reason}"
        if run.stats.get("stopped_in"):
            state += f" (during {run.stats['stopped_in']})"
        calls = run.stats.get("solver_calls", 0)
        count = f"no {word}" if n == 0 else plural(n, word)
        self.w(
            f"{count}, {state}, {run.stats.get('seconds', 0)} s, {plural(calls, 'solver call')}\n"
        )
        never = run.stats.get("never_merge") or []
        if never:
            shown = "; ".join(
                " and ".join("{" + ",".join(block) + "}" for block in core) for core in never[:5]
            )
            more = f" (and {len(never) - 5} more in --format json)" if len(never) > 5 else ""
            self.w(f"never merged (no sufficient sensor makes each of these): {shown}{more}\n")
        if note:
            self.w(note + "\n")


class JsonReporter:
    """One JSON object (SPEC section 8), streamed: covers are written as found."""

    def __init__(
        self,
        write: Callable[[str], None],
        *,
        sets: bool | None,
        plans: bool = False,
        sensor_maps: bool = False,
    ) -> None:
        self.w = write
        self.sets = sets
        # SPEC section 8: plans and sensor maps only when asked for (they were 3/4 of
        # the bytes: docs/history.md)
        self.plans = plans
        self.sensor_maps = sensor_maps
        self.n = 0
        self._notes: list[str] = []

    def notes(self, notes: Sequence[str]) -> None:
        """Kept for the tail: the head is already on its way out."""
        self._notes += list(notes)

    def head(self, world, run, mode: str, constraints: dict[str, Any]) -> None:
        head = {
            "instance": world.name,
            "observations": list(world.observations),
            "mode": mode,
            "constraints": constraints,
        }
        self.w(json.dumps(head)[:-1] + ', "covers": [')

    def cover(self, i: int, item) -> None:
        ys = item.observations
        big = self.sets and len(ys) > LISTED_Y
        # a local cover's sets are written straight from its conflicts, in one walk
        walk = not big and item.local is not None and (self.sets or len(ys) <= LISTED_Y)
        d = item.to_json(
            ys,
            plans=self.plans,
            sets=False if big or walk else self.sets,
            sensor_maps=self.sensor_maps and not big,
        )
        sep = "\n" if i == 1 else ",\n"
        if walk:
            self.w(sep + '{"sets": ' + item.local.sets_json(ys) + ", " + json.dumps(d)[1:])
            return
        if not big:
            self.w(sep + json.dumps(d))
            return
        # explicit sets above |Y| = 16: streamed in chunks, never held whole
        self.w(sep + '{"sets": [')
        chunk: list[str] = []
        first = True
        for g in item.local.members() if item.local is not None else item.cover:
            chunk.append(json.dumps(labels(g, ys)))
            if len(chunk) >= 4096:
                self.w(("" if first else ", ") + ", ".join(chunk))
                first, chunk = False, []
        if chunk:
            self.w(("" if first else ", ") + ", ".join(chunk))
        self.w("], " + json.dumps(d)[1:])

    def _closing(self, run, note: str) -> dict[str, Any]:
        """What the summary says beside the counts, in either JSON form: why it stopped,
        the sufficient sensor a stopped growth had reached, the notes."""
        out: dict[str, Any] = {}
        if not run.complete:
            out["stopped_by"] = run.stop_reason
            if getattr(run, "unfinished", None):
                out["unfinished"] = run.unfinished
        notes = self._notes + ([note] if note else [])
        if notes:
            out["note"] = "; ".join(notes)
        return out

    def tail(self, run, n: int, mode: str, note: str = "") -> None:
        tail: dict[str, Any] = {"complete": run.complete, "stats": run.stats}
        tail.update(self._closing(run, note))
        self.w("], " + json.dumps(tail)[1:] + "\n")


class JsonlReporter(JsonReporter):
    """JSON Lines: the head, each cover as it is found, the summary; one object a line.

    Every line is valid JSON on its own, so a reader may stop after any cover,
    and Ctrl-C (answered between writes) leaves only whole lines. Lines carry
    ``"type"``: ``"head"``, ``"cover"`` (with its 1-based ``"index"``) or
    ``"summary"``; together they hold what ``--format json`` holds.
    """

    def head(self, world, run, mode: str, constraints: dict[str, Any]) -> None:
        head = {
            "type": "head",
            "instance": world.name,
            "observations": list(world.observations),
            "mode": mode,
            "constraints": constraints,
        }
        self.w(json.dumps(head) + "\n")

    def cover(self, i: int, item) -> None:
        ys = item.observations
        walk = item.local is not None and (self.sets or len(ys) <= LISTED_Y)
        d = item.to_json(
            ys,
            plans=self.plans,
            sets=False if walk else self.sets,
            sensor_maps=self.sensor_maps,
        )
        pre = '{"type": "cover", "index": ' + str(i)
        if walk:
            pre += ', "sets": ' + item.local.sets_json(ys)
        rest = json.dumps(d)[1:]
        self.w(pre + (", " + rest if rest != "}" else "}") + "\n")

    def tail(self, run, n: int, mode: str, note: str = "") -> None:
        tail: dict[str, Any] = {"type": "summary", "covers": n, "complete": run.complete}
        tail["stats"] = run.stats
        tail.update(self._closing(run, note))
        self.w(json.dumps(tail) + "\n")


def emit(fmt: str, doc: dict[str, Any], text: Callable[[], Sequence[str]]) -> None:
    """The one place a one-shot command's answer is written: JSON, or the text lines.

    Every command builds its JSON document either way (so the two formats
    never drift apart) and a function that says it in words.
    """
    if fmt == "json":
        sys.stdout.write(json.dumps(doc) + "\n")
    else:
        sys.stdout.write("".join(line + "\n" for line in text()))
    sys.stdout.flush()


def constraint_words(c: dict[str, Any]) -> str:
    words = []
    for k, v in c.items():
        if k == "partition":
            words.append("partition (disjoint readings)")
        elif k == "contiguous":
            words.append("contiguous readings")
        elif k == "overlap":
            words.append(f"any two readings share at most {v}")
        elif k == "width":
            words.append(f"every reading shows exactly {v}")
        elif k == "outputs":
            words.append(f"exactly {plural(v, 'reading')}")
        elif k == "coarsest":
            words.append("coarsest only")
        elif k == "custom":
            words.append("custom " + ", ".join(v))
    return "; ".join(words)


def _down_closed(item) -> bool:
    from ..sensing.covers import down_closed_generators

    return len(item.cover) > 8 and down_closed_generators(item.cover) is not None
