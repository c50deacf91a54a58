"""A PRISM POMDP's observation function as its program text declares it, evaluated here.

Storm builds the observation ids right, but Storm 2.0's observation valuations print
wrong words for named observables (``observable "seenx" = near ? ax : -1``): every named
observable shows the first one's value, so different ids print alike. The program text
says what each observable is; this module reads those declarations and evaluates them in
each state with Storm's own expression parser, so a reading can be named by what it is.

Invariant: :meth:`Observables.values` depends only on a state's valuation; whether it
tells Storm's ids apart one to one is checked by the caller (:mod:`.storm`), which keeps
Storm's ids as the identity of readings either way.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

_COMMENT = re.compile(r"//[^\n]*")
_PLAIN = re.compile(r"\bobservables\b(.*?)\bendobservables\b", re.S)
_NAMED = re.compile(r'\bobservable\s+"([^"]+)"\s*=\s*(.*?);', re.S)
_FORMULA = re.compile(r"\bformula\s+(\w+)\s*=\s*(.*?);", re.S)


@dataclass
class Observables:
    """The observables of a program: ``plain`` state variables and ``named`` expressions
    (Storm expressions over the state variables, constants already substituted)."""

    plain: list[str]
    named: dict[str, Any]
    _memo: dict[tuple[str, tuple[Any, ...]], Any] = field(default_factory=dict, repr=False)

    @property
    def names(self) -> list[str]:
        return self.plain + [n for n in self.named if n not in self.plain]

    def value(self, name: str, valuation: dict[str, Any]) -> Any:
        """The value of observable (or state variable) ``name`` in a state."""
        expr = self.named.get(name)
        if expr is None:
            return valuation[name]
        reads = tuple(sorted(v.name for v in expr.get_variables()))
        key = (name, tuple(valuation[v] for v in reads))
        if key not in self._memo:
            self._memo[key] = _evaluate(expr, {v: valuation[v] for v in reads})
        return self._memo[key]

    def values(self, valuation: dict[str, Any], order: list[str] | None = None) -> dict:
        return {n: self.value(n, valuation) for n in (order or self.names)}


def declared(text: str) -> tuple[list[str], list[tuple[str, str]], list[tuple[str, str]]]:
    """The plain observables, the named ones and the formulas of a PRISM text, in order."""
    text = _COMMENT.sub("", text)
    plain: list[str] = []
    for block in _PLAIN.findall(text):
        plain += [w for w in re.split(r"[\s,]+", block) if w]
    return plain, _NAMED.findall(text), _FORMULA.findall(text)


def read_observables(text: str, prog: Any) -> Observables | None:
    """The program's observables, compiled by Storm's parser; None where the text names
    none or one does not parse (the caller then names readings by Storm's words)."""
    from stormpy.developer.storage import ExpressionParser

    plain, named, formulas = declared(text)
    if not named and not plain:
        return None
    manager = prog.expression_manager
    mapping = {v.name: v.get_expression() for v in prog.get_all_expression_variables()}
    constants = {}
    for c in prog.constants:
        if c.defined:
            mapping[c.name] = c.definition
            constants[c.expression_variable] = c.definition
    parser = ExpressionParser(manager)

    def parse(src: str) -> Any:
        parser.set_identifier_mapping(mapping)
        expr = parser.parse_from_string(src, False)
        for _ in range(len(constants) + 1):  # constants defined by constants
            if not any(v in constants for v in expr.get_variables()):
                break
            expr = expr.substitute(constants)
        return expr

    todo = list(formulas)
    while todo:  # a formula may use one declared after it
        left = []
        for name, src in todo:
            try:
                mapping[name] = parse(src)
            except RuntimeError:
                left.append((name, src))
        if len(left) == len(todo):
            return None
        todo = left
    exprs = {}
    for name, src in named:
        try:
            exprs[name] = parse(src)
        except RuntimeError:
            return None
    state_vars = set(mapping) - {c.name for c in prog.constants} - {n for n, _ in formulas}
    if any(p not in state_vars for p in plain):
        return None
    return Observables(plain, exprs)


def _evaluate(expr: Any, values: dict[str, Any]) -> Any:
    manager = expr.manager
    subst = {}
    for v in expr.get_variables():
        x = values[v.name]
        if isinstance(x, bool):
            subst[v] = manager.boolean(x)
        elif isinstance(x, int):
            subst[v] = manager.integer(x)
        else:
            subst[v] = manager.rational(x)
    e = expr.substitute(subst) if subst else expr
    if e.has_boolean_type():
        return e.evaluate_as_bool()
    if e.has_integer_type():
        return e.evaluate_as_int()
    return e.evaluate_as_double()
