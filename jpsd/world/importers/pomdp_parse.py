"""Cassandra's ``.POMDP`` text format, tokenised and parsed into a :class:`Pomdp` (the
header, then ``T:``, ``O:`` and ``R:`` lines in every form); :mod:`.pomdp` turns one into
a p-graph. Errors name the file, the line and the token (``InputError``)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

from ...errors import InputError, quote

#: rows and the start vector must sum to 1 within this
TOLERANCE = 1e-4

_TOKEN = re.compile(
    r"""(?P<comment>\#[^\n]*)
      | (?P<nl>\n)
      | (?P<ws>[ \t\r\f\v]+)
      | (?P<colon>:)
      | (?P<star>\*)
      | (?P<number>[+-]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)(?![A-Za-z_])
      | (?P<name>[A-Za-z_][A-Za-z0-9_\-.]*)
      | (?P<bad>.)""",
    re.X,
)
_HEADER = ("discount", "values", "states", "actions", "observations", "start")
_BODY = ("T", "O", "R", "E")
_SLOTS = {
    "T": (3, "action", "start-state", "end-state"),
    "O": (3, "action", "end-state", "observation"),
    "R": (4, "action", "start-state", "end-state", "observation"),
}


@dataclass(frozen=True)
class Token:
    kind: str  # colon, star, number, name
    text: str
    line: int


@dataclass
class Pomdp:
    """A parsed ``.POMDP`` file: dense ``T[a][s][s2]`` and ``O[a][s2][o]``, sparse rewards."""

    source: str
    states: list[str] = field(default_factory=list)
    actions: list[str] = field(default_factory=list)
    observations: list[str] = field(default_factory=list)
    discount: float | None = None
    values: str = "reward"
    start: list[float] = field(default_factory=list)
    T: list[list[list[float]]] = field(default_factory=list)
    O: list[list[list[float]]] = field(default_factory=list)  # noqa: E741 - the format's name
    #: (action, start-state, end-state, observation, value); None is ``*``
    rewards: list[tuple[int | None, int | None, int | None, int | None, float]] = field(
        default_factory=list
    )
    #: the last line that wrote each row, for messages
    t_line: dict[tuple[int, int], int] = field(default_factory=dict)
    o_line: dict[tuple[int, int], int] = field(default_factory=dict)
    start_line: int = 0


def tokens(text: str, source: str) -> list[Token]:
    """The file's tokens; an unknown character is an error naming its line."""
    out: list[Token] = []
    line = 1
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind == "nl":
            line += 1
        elif kind == "bad":
            raise InputError(source, f"line {line}", f"unexpected character {quote(m.group())}")
        elif kind not in ("ws", "comment"):
            out.append(Token(kind, m.group(), line))  # type: ignore[arg-type]
    return out


class _Parser:
    def __init__(self, text: str, source: str) -> None:
        self.source = source
        self.toks = tokens(text, source)
        self.i = 0
        self.p = Pomdp(source)

    # -- tokens -------------------------------------------------------------------------
    def peek(self, k: int = 0) -> Token | None:
        j = self.i + k
        return self.toks[j] if j < len(self.toks) else None

    def fail(self, tok: Token | None, message: str) -> InputError:
        if tok is None:
            last = self.toks[-1].line if self.toks else 1
            return InputError(self.source, f"line {last}", f"{message}, found the end of file")
        return InputError(self.source, f"line {tok.line}", f"{message}, found {quote(tok.text)}")

    def take(self, kind: str, what: str) -> Token:
        tok = self.peek()
        if tok is None or tok.kind != kind:
            raise self.fail(tok, f"expected {what}")
        self.i += 1
        return tok

    def at_statement(self) -> bool:
        tok, nxt = self.peek(), self.peek(1)
        if tok is None:
            return True
        if tok.kind != "name" or tok.text not in _HEADER + _BODY:
            return False
        if tok.text == "start" and nxt is not None and nxt.text in ("include", "exclude"):
            return True
        return nxt is not None and nxt.kind == "colon"

    def rest(self) -> list[Token]:
        """Every token up to the next statement."""
        j = self.i
        while not self.at_statement():
            self.i += 1
        return self.toks[j : self.i]

    # -- statements ---------------------------------------------------------------------
    def parse(self) -> Pomdp:
        while self.peek() is not None:
            tok = self.peek()
            if not self.at_statement():
                raise self.fail(tok, "expected a statement (states:, actions:, T:, O:, R:, ...)")
            assert tok is not None
            self.i += 1
            if tok.text == "start" and self.peek() is not None and self.peek().kind == "name":
                sub = self.take("name", "include or exclude").text
                self.take("colon", "':'")
                self.start_subset(sub, tok)
                continue
            self.take("colon", "':'")
            getattr(self, f"st_{tok.text}")(tok)
        return self.finish()

    def st_discount(self, kw: Token) -> None:
        self.p.discount = self.number(self.take("number", "the discount"))

    def st_values(self, kw: Token) -> None:
        tok = self.take("name", "reward or cost")
        if tok.text not in ("reward", "cost"):
            raise self.fail(tok, "expected reward or cost")
        self.p.values = tok.text

    def names(self, kw: Token) -> list[str]:
        if self.p.T:
            raise self.fail(kw, f"'{kw.text}:' must come before the first T:, O: or R:")
        items = self.rest()
        if len(items) == 1 and items[0].kind == "number":
            n = self.integer(items[0])
            if n <= 0:
                raise self.fail(items[0], f"expected a positive number of {kw.text}")
            # numbered elements get a letter, so "tell o5 from o7" reads in words
            return [f"{kw.text[0]}{i}" for i in range(n)]
        if not items:
            raise self.fail(self.peek(), f"expected a count or a list of {kw.text}")
        for t in items:
            if t.kind != "name":
                raise self.fail(t, f"expected a name in the list of {kw.text}")
        out = [t.text for t in items]
        if len(set(out)) != len(out):
            dup = next(n for n in out if out.count(n) > 1)
            raise self.fail(next(t for t in items if t.text == dup), f"{kw.text} named twice")
        return out

    def st_states(self, kw: Token) -> None:
        self.p.states = self.names(kw)

    def st_actions(self, kw: Token) -> None:
        self.p.actions = self.names(kw)

    def st_observations(self, kw: Token) -> None:
        self.p.observations = self.names(kw)

    def st_start(self, kw: Token) -> None:
        n = self.need("states", kw)
        items = self.rest()
        self.p.start_line = kw.line
        if len(items) == 1 and items[0].text == "uniform":
            self.p.start = [1.0 / n] * n
        elif len(items) == 1 and items[0].kind != "number":
            self.p.start = [0.0] * n
            self.p.start[self.element(items[0], self.p.states, "state")] = 1.0
        elif len(items) == 1 and n > 1 and re.fullmatch(r"\d+", items[0].text):
            self.p.start = [0.0] * n
            self.p.start[self.element(items[0], self.p.states, "state")] = 1.0
        else:
            self.p.start = self.numbers(items, n, kw, "start:")
            bad = next((x for x in self.p.start if not -TOLERANCE <= x <= 1 + TOLERANCE), None)
            if bad is not None:
                raise InputError(
                    self.source,
                    f"line {kw.line}",
                    f"start: has the probability {bad:g}; each must lie in [0, 1]",
                )
            total = sum(self.p.start)
            if abs(total - 1.0) > TOLERANCE:
                raise InputError(
                    self.source, f"line {kw.line}", f"start: sums to {total:.6g}, not 1"
                )

    def start_subset(self, sub: str, kw: Token) -> None:
        n = self.need("states", kw)
        items = self.rest()
        if not items:
            raise self.fail(self.peek(), f"expected states after 'start {sub}:'")
        chosen = {self.element(t, self.p.states, "state") for t in items}
        keep = chosen if sub == "include" else set(range(n)) - chosen
        if not keep:
            raise self.fail(kw, f"'start {sub}:' leaves no start state")
        self.p.start = [1.0 / len(keep) if i in keep else 0.0 for i in range(n)]
        self.p.start_line = kw.line

    def st_E(self, kw: Token) -> None:
        raise self.fail(kw, "E: (the no-reset form) is not supported")

    def st_T(self, kw: Token) -> None:
        self.matrix_statement(kw)

    def st_O(self, kw: Token) -> None:
        self.matrix_statement(kw)

    def st_R(self, kw: Token) -> None:
        self.matrix_statement(kw)

    def matrix_statement(self, kw: Token) -> None:
        p = self.p
        ns, na = self.need("states", kw), self.need("actions", kw)
        no = self.need("observations", kw)
        if not p.T:
            p.T = [[[0.0] * ns for _ in range(ns)] for _ in range(na)]
            p.O = [[[0.0] * no for _ in range(ns)] for _ in range(na)]
        most, *kinds = _SLOTS[kw.text]
        slots = [self.slot(kinds[0])]
        while len(slots) < most and self.peek() is not None and self.peek().kind == "colon":
            self.i += 1
            slots.append(self.slot(kinds[len(slots)]))
        space = {"action": p.actions, "start-state": p.states, "end-state": p.states,
                 "observation": p.observations}  # fmt: skip
        ranges = [self.expand(t, space[k], k) for t, k in zip(slots, kinds, strict=False)]
        label = f"{kw.text}: " + " : ".join(t.text for t in slots)
        data = self.rest()
        if kw.text == "R":
            if len(slots) < 2:
                raise self.fail(data[0] if data else self.peek(), f"{label}: expected ':'")
            self.rewards(ranges, slots, data, kw, label)
            return
        table, lines = (p.T, p.t_line) if kw.text == "T" else (p.O, p.o_line)
        width = ns if kw.text == "T" else no
        if len(slots) == 3:
            (v,) = self.numbers(data, 1, kw, label)
            for a in ranges[0]:
                for r in ranges[1]:
                    for c in ranges[2]:
                        table[a][r][c] = v
                    lines[(a, r)] = kw.line
            return
        rows = ranges[1] if len(slots) == 2 else range(ns)
        whole = len(slots) == 1
        vals = self.block(data, len(rows) if whole else 1, width, kw, label, rows, whole)
        for a in ranges[0]:
            for i, r in enumerate(rows):
                table[a][r] = list(
                    vals[i if whole else 0] if not isinstance(vals, dict) else vals[r]
                )
                lines[(a, r)] = kw.line

    def block(self, data, height, width, kw, label, rows, whole):
        """A statement's rows: ``uniform``, ``identity`` (row r is the unit row of r, as a
        dict by row) or ``height * width`` numbers."""
        if len(data) > 1 and data[0].text in ("uniform", "identity"):
            raise self.fail(data[1], f"{label}: expected the next statement after {data[0].text}")
        if len(data) == 1 and data[0].text == "uniform":
            return [[1.0 / width] * width] * height
        if len(data) == 1 and data[0].text == "identity":
            if width != len(self.p.states):
                raise self.fail(data[0], f"{label}: identity needs as many columns as states")
            return {r: [1.0 if c == r else 0.0 for c in range(width)] for r in rows}
        flat = self.numbers(data, height * width, kw, label)
        return [flat[r * width : (r + 1) * width] for r in range(height)]

    def rewards(self, ranges, slots, data, kw, label) -> None:
        p = self.p
        star = [t.kind == "star" for t in slots]
        keys = [None if s else r[0] for s, r in zip(star, ranges, strict=True)]
        if len(slots) == 4:
            (v,) = self.numbers(data, 1, kw, label)
            p.rewards.append((keys[0], keys[1], keys[2], keys[3], v))
            return
        ends = range(len(p.states)) if len(slots) == 2 else [None]
        obs = range(len(p.observations))
        flat = self.numbers(data, len(ends) * len(obs), kw, label)
        for i, e in enumerate(ends):
            for o in obs:
                end = keys[2] if e is None else e
                p.rewards.append((keys[0], keys[1], end, o, flat[i * len(obs) + o]))

    # -- values -------------------------------------------------------------------------
    def need(self, what: str, kw: Token) -> int:
        n = len(getattr(self.p, what))
        if not n:
            raise self.fail(kw, f"'{what}:' must come before '{kw.text}:'")
        return n

    def slot(self, kind: str) -> Token:
        tok = self.peek()
        if tok is None or tok.kind not in ("star", "name", "number"):
            raise self.fail(tok, f"expected {kind} (a name, a number or *)")
        self.i += 1
        return tok

    def expand(self, tok: Token, names: Sequence[str], kind: str) -> Sequence[int]:
        return range(len(names)) if tok.kind == "star" else [self.element(tok, names, kind)]

    def element(self, tok: Token, names: Sequence[str], kind: str) -> int:
        if tok.kind == "number":
            if not re.fullmatch(r"\d+", tok.text) or int(tok.text) >= len(names):
                raise self.fail(tok, f"expected a {kind} number from 0 to {len(names) - 1}")
            return int(tok.text)
        if tok.kind == "name":
            try:
                return names.index(tok.text)
            except ValueError:
                raise self.fail(tok, f"unknown {kind}") from None
        raise self.fail(tok, f"expected a {kind}")

    def numbers(self, data: list[Token], n: int, kw: Token, label: str) -> list[float]:
        for t in data:
            if t.kind != "number":
                raise self.fail(t, f"{label}: expected a number")
        if len(data) < n:
            raise InputError(
                self.source, f"line {kw.line}", f"{label} needs {n} numbers, not {len(data)}"
            )
        if len(data) > n:
            raise self.fail(data[n], f"{label} (line {kw.line}) needs {n} numbers, not {len(data)}")
        return [float(t.text) for t in data]

    def number(self, tok: Token) -> float:
        return float(tok.text)

    def integer(self, tok: Token) -> int:
        if not re.fullmatch(r"\d+", tok.text):
            raise self.fail(tok, "expected a whole number")
        return int(tok.text)

    def finish(self) -> Pomdp:
        p = self.p
        for what in ("states", "actions", "observations"):
            if not getattr(p, what):
                raise InputError(self.source, what, f"the file has no '{what}:' line")
        if not p.T:
            raise InputError(self.source, "T", "the file has no T: or O: lines")
        if not p.start:
            p.start = [1.0 / len(p.states)] * len(p.states)
        for name, table, lines in (("T", p.T, p.t_line), ("O", p.O, p.o_line)):
            for (a, r), line in sorted(lines.items()):
                bad = next((x for x in table[a][r] if not -TOLERANCE <= x <= 1 + TOLERANCE), None)
                if bad is not None:  # a row of such numbers may still sum to 1
                    raise InputError(
                        self.source,
                        f"line {line}",
                        f"{name}: {p.actions[a]} : {p.states[r]} has the probability {bad:g}; "
                        "each must lie in [0, 1]",
                    )
                total = sum(table[a][r])
                if abs(total - 1.0) > TOLERANCE:
                    raise InputError(
                        self.source,
                        f"line {line}",
                        f"{name}: {p.actions[a]} : {p.states[r]} sums to {total:.6g}, not 1 "
                        "(jpsd does not renormalise)",
                    )
        return p


def parse(text: str, source: str = "<pomdp>") -> Pomdp:
    """Read a whole ``.POMDP`` text; :class:`InputError` names the line and token."""
    return _Parser(text, source).parse()
