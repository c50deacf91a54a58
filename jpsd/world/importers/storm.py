"""Models of probabilistic model checkers, through Storm: PRISM programs and DRN files.

Parsing, constants and the state-space builder are Storm's (``stormpy``, the optional
extra ``jpsd[storm]``); this module turns the built model into a p-graph (SPEC section 1):

- an observation vertex per reachable state, named by its valuation (``ax=3/ay=1/...``);
  what it shows is one observation label, chosen by ``observe``:
  ``"observables"`` (the model's own observation function; an MDP's states are all
  observable), ``"state"`` (every state its own observation), or a list of variables
  and named observables (their values, ``ax=3/seenx=-1``);
- under ``"observables"`` a reading *is* Storm's observation id (``model.observations``):
  two states show the same label exactly when Storm gives them the same id. The label
  only names the id: the values of the model's observables, evaluated here from the
  program's own ``observable "x" = ...`` expressions, because Storm 2.0's observation
  valuations print wrong words for them (every named observable shows the first one's
  value, so ids that differ print alike). Where that evaluation does not tell Storm's
  ids apart one to one, Storm's words are kept and ids that print alike get ``#id``
  (``o7`` where Storm has no words, as in most DRN files);
- an action vertex per state: each choice is an action named by its labels (``north``;
  ``choice2`` when the model leaves it unlabelled), whose edges go to the successors
  with probability above ``threshold`` (0 by default: exactly the model's support, so
  ``--semantics almost-sure`` answers the model itself, SPEC section 11);
- the initial vertices are Storm's initial states; states of ``goal_label`` are
  absorbing, states of ``dead_label`` are dead ends (no out-edges).

Observation labels join ``name=value`` by ``/``, so a catalogue with one part per
variable is one ``field`` per variable (:func:`catalogue`).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
from collections import Counter
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from ...errors import InputError
from .observables import Observables, read_observables
from .pomdp import _support

SEPARATOR = "/"
#: a model whose variable ranges allow more states than this is refused before building
MAX_STATES = 10**6


def stormpy_module(command: str) -> Any:
    """``stormpy``, or the one-line refusal that names the extra to install."""
    try:
        import stormpy
    except ImportError:
        raise InputError(
            "",
            command,
            "needs Storm's Python bindings: pip install 'jpsd[storm]' (stormpy)",
        ) from None
    return stormpy


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Storm logs its errors itself, on the process's own stdout or stderr: keep them off
    the terminal (the error comes back as an exception and is said in one line)."""
    import sys

    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):
            stream.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)  # Storm's log goes to stdout or stderr
            os.dup2(null.fileno(), 2)
        yield
    finally:
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


def _storm(source: str, fn: Any, *args: Any, **kw: Any) -> Any:
    """``fn(*args, **kw)`` inside Storm, quiet; Storm's error becomes one line naming the
    file (and the line, for a parse error)."""
    try:
        with _quiet():
            return fn(*args, **kw)
    except RuntimeError as err:
        raise _storm_error(source, err) from None


def _existing(path: str | Path) -> str:
    if not Path(path).is_file():
        raise InputError(str(path), "", "no such file")
    return str(path)


def _storm_error(source: str, err: Exception) -> InputError:
    text = " ".join(str(err).split())
    clash = re.search(r"label \"(\w+)\" = .*? a variable '(\w+)' is already known", text)
    if clash:  # Storm 2.0 cannot build an observable named like a state variable
        name = clash.group(1)
        return InputError(
            source,
            f'observable "{name}"',
            f"is named like the state variable {name!r} but is another expression, which "
            f'Storm 2.0 cannot build (NotSupportedException): rename it, e.g. "{name}_seen"',
        )
    text = re.sub(r"^\w+Exception: ", "", text)
    m = re.search(r"at (\d+):(\d+)", text)
    where = f"line {m.group(1)}" if m else ""
    return InputError(source, where, text[:300])


def _constants(text: Sequence[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in text:
        for part in item.split(","):
            name, sep, value = part.partition("=")
            if not sep or not name.strip() or not value.strip():
                raise InputError("", "--const", f"expected NAME=VALUE, not {part!r}")
            out[name.strip()] = value.strip()
    return out


def _state_bound(prog: Any) -> int:
    """The number of states the variables' ranges allow (an upper bound on the model)."""
    n = 1
    variables = list(prog.global_integer_variables) + list(prog.global_boolean_variables)
    for mod in prog.modules:
        variables += list(mod.integer_variables) + list(mod.boolean_variables)
    for v in variables:
        if hasattr(v, "lower_bound_expression"):
            lo = v.lower_bound_expression.evaluate_as_int()
            hi = v.upper_bound_expression.evaluate_as_int()
            n *= max(1, hi - lo + 1)
        else:
            n *= 2
    return n


def build_prism(
    path: str | Path, const: Sequence[str] = (), max_states: int = MAX_STATES
) -> tuple[Any, str, Observables | None]:
    """The Storm model of a PRISM program, its constants given, a description, and the
    program's observables as its text declares them (None for an MDP or DTMC)."""
    stormpy = stormpy_module("jpsd import prism")
    source = _existing(path)
    prog = _storm(source, stormpy.parse_prism_program, source)
    kind = prog.model_type.name
    if kind not in ("POMDP", "MDP", "DTMC"):
        raise InputError(source, "model type", f"{kind} is not a POMDP, MDP or DTMC")
    given = _constants(const)
    names = {c.name for c in prog.constants}
    unknown = sorted(set(given) - names)
    if unknown:
        raise InputError(source, "--const", f"the model has no constant {unknown[0]!r}")
    fixed = [c for c in prog.constants if c.defined and c.name in given]
    if fixed:
        c = fixed[0]
        raise InputError(
            source,
            "--const",
            f"constant {c.name!r} is defined in the model ({c.name} = {c.definition}); --const "
            "sets only undefined ones: edit the model, or leave its value undefined there",
        )
    missing = [c.name for c in prog.constants if not c.defined and c.name not in given]
    if missing:
        raise InputError(
            source, "--const", f"constant {missing[0]!r} is undefined: --const {missing[0]}=VALUE"
        )
    if given:
        values = ",".join(f"{k}={v}" for k, v in given.items())
        prog = _storm(source, stormpy.instantiate_constants, prog, values)[0]
    bound = _storm(source, _state_bound, prog)
    if bound > max_states:
        raise InputError(
            source,
            "--max-states",
            f"the variables' ranges allow {bound} states, more than {max_states}; "
            "raise --max-states to build it anyway",
        )
    opts = stormpy.BuilderOptions()
    opts.set_build_state_valuations()
    opts.set_build_choice_labels()
    opts.set_build_all_labels()
    if kind == "POMDP":
        opts.set_build_observation_valuations()
    model = _storm(source, stormpy.build_model, prog, options=opts)
    consts = ", ".join(f"{k} = {v}" for k, v in given.items())
    observables = None
    if kind == "POMDP":
        text = Path(source).read_text(errors="replace")
        with _quiet():  # a declaration Storm's parser refuses is logged, then skipped
            observables = read_observables(text, prog)
    return model, f"a PRISM {kind}" + (f" with {consts}" if consts else ""), observables


def build_drn(path: str | Path) -> tuple[Any, str]:
    """The Storm model of an explicit DRN file."""
    stormpy = stormpy_module("jpsd import drn")
    source = _existing(path)
    model = _storm(source, stormpy.build_model_from_drn, source)
    return model, f"a DRN {model.model_type.name}"


def _valuation(model: Any, s: int) -> dict[str, Any]:
    if not model.has_state_valuations():
        return {}
    return json.loads(str(model.state_valuations.to_json(s)))


def _words(values: dict[str, Any], keys: Sequence[str] | None = None) -> str:
    def show(v: Any) -> str:
        return str(v).lower() if isinstance(v, bool) else str(v)

    keys = list(values) if keys is None else keys
    return SEPARATOR.join(f"{k}={show(values[k])}" for k in keys)


def to_world(
    model: Any,
    *,
    source: str,
    what: str,
    goal_label: str,
    dead_label: str | None = None,
    observe: str = "observables",
    threshold: float = 0.0,
    name: str | None = None,
    observables: Observables | None = None,
) -> dict[str, Any]:
    """The p-graph of a built Storm model (see the module docstring for every choice);
    ``observables`` name the readings, and let ``observe`` list named observables."""
    if not 0 <= threshold < 1:
        raise InputError(source, "--threshold", f"must be in [0, 1), not {threshold}")
    labels = set(model.labeling.get_labels())
    for flag, label in (("--goal-label", goal_label), ("--dead-label", dead_label)):
        if label is not None and label not in labels:
            known = ", ".join(sorted(labels - {"init", "deadlock"}))
            if not known:
                raise InputError(
                    source,
                    flag,
                    f'the model declares no labels: add label "{label}" = ...; '
                    "to it, naming the states it means",
                )
            raise InputError(source, flag, f"the model has no label {label!r} (it has: {known})")
    n = model.nr_states
    vals = [_valuation(model, s) for s in range(n)]
    state_names = [_words(v) if v else f"s{s}" for s, v in enumerate(vals)]
    if len(set(state_names)) < n:
        state_names = [f"s{s}" for s in range(n)]
    variables = list(vals[0]) if vals and vals[0] else []
    goals = set(model.labeling.get_states(goal_label))
    deads = set(model.labeling.get_states(dead_label)) - goals if dead_label else set()
    choice_labels = model.choice_labeling if model.has_choice_labeling() else None
    matrix = model.transition_matrix
    starts = list(model.initial_states)
    seen, todo = set(starts), list(starts)
    acts: dict[int, list[tuple[str, list[int]]]] = {}
    fallbacks = 0
    while todo:
        s = todo.pop()
        if s in deads or s in goals:
            continue
        out = []
        first = matrix.get_row_group_start(s)
        for k in range(matrix.get_row_group_end(s) - first):
            row = first + k
            names = sorted(choice_labels.get_labels_of_choice(row)) if choice_labels else []
            act = "+".join(names) if names else f"choice{k}"
            entries = [(e.column, e.value) for e in matrix.get_row(row)]
            kept, fell = _support([q for _, q in entries], threshold)  # as .POMDP rows
            nxt = [entries[i][0] for i in kept]
            fallbacks += fell
            out.append((act, nxt))
            for t in nxt:
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
        acts[s] = out
    reach = sorted(seen)
    kept = [s for s in reach if s not in deads]  # the states whose reading the robot sees
    naming = ""
    if observe == "observables":
        if model.is_partially_observable:
            shows, naming = _readings(model, vals, observables, kept)
        else:
            shows = list(state_names)  # an MDP: the robot sees its state
    elif observe == "state":
        shows = list(state_names)
    else:
        keep = [v.strip() for v in observe.split(",") if v.strip()]
        known = variables + [o for o in (observables.names if observables else [])
                             if o not in variables]  # fmt: skip
        bad = [v for v in keep if v not in known]
        if bad or not keep:
            raise InputError(
                source,
                "--observe",
                f"no variable or observable {bad[0] if bad else observe!r}; the model has "
                + ", ".join(known),
            )
        if observables is None:
            shows = [_words(vals[s], keep) for s in range(n)]
        else:
            shows = [_words(observables.values(vals[s], keep)) for s in range(n)]
    every_action = sorted({a for out in acts.values() for a, _ in out}) or ["stay"]
    edges: list[dict[str, Any]] = []
    act_vertices: list[str] = []
    for s in reach:
        if s in deads:
            continue
        v, u = state_names[s], f"{state_names[s]}/act"
        act_vertices.append(u)
        edges.append({"from": v, "to": u, "labels": [shows[s]]})
        if s in goals:
            edges.append({"from": u, "to": v, "labels": every_action})
            continue
        by_target: dict[str, list[str]] = {}
        for act, nxt in acts.get(s, []):
            for t in nxt:
                by_target.setdefault(state_names[t], []).append(act)
        edges.extend({"from": u, "to": t, "labels": ls} for t, ls in by_target.items())
    words = [
        f"Imported through Storm from {Path(source).name}, {what}: {n} states, "
        f"{model.nr_choices} choices, {len({shows[s] for s in kept})} observations ({observe}).",
        *([naming] if naming else []),
        f"A probability counts as possible when it is above {threshold:g}"
        + (
            f"; {fallbacks} choices with none above it keep their most likely successors."
            if fallbacks
            else "."
        ),  # fmt: skip
        f"Goal: the states labelled {goal_label!r} ({len(goals & seen)} reachable), absorbing.",
    ]
    if dead_label:
        words.append(f"Dead ends: the states labelled {dead_label!r} ({len(deads & seen)}).")
    if len(reach) < n:
        words.append(f"{n - len(reach)} states the robot cannot reach were left out.")
    words.append(
        "Choices: " + ", ".join(every_action[:20]) + (" ..." if len(every_action) > 20 else "")
    )
    used = sorted({shows[s] for s in kept})
    return {
        "name": name or Path(source).stem,
        "description": " ".join(words),
        "observation_vertices": [state_names[s] for s in reach],
        "action_vertices": act_vertices,
        "edges": edges,
        "initial": [state_names[s] for s in starts],
        "goal": [state_names[s] for s in reach if s in goals],
        "observations": used,
    }


def _readings(
    model: Any, vals: list[dict[str, Any]], observables: Observables | None, kept: list[int]
) -> tuple[list[str], str]:
    """Each state's reading under the model's own observation function, and the summary's
    sentence on them: one label per Storm observation id of the ``kept`` states, one to
    one (the module docstring says how they are named)."""
    ids = list(model.observations)
    storm_words: dict[int, str] = {}
    order: list[str] | None = None
    if model.has_observation_valuations():
        ov = model.observation_valuations
        for o in {ids[s] for s in kept}:
            printed = json.loads(str(ov.to_json(o)))
            storm_words[o] = _words(printed)
            order = order or list(printed)
    if observables is not None and order is not None and set(order) != set(observables.names):
        order = None  # Storm shows other names than the text declares: its order is no guide
    shows: dict[int, str] = {}
    named_by = "the values of the model's observables"
    if observables is not None:
        by_id: dict[int, set[str]] = {}
        for s in kept:
            by_id.setdefault(ids[s], set()).add(_words(observables.values(vals[s], order)))
        labels = [next(iter(w)) for w in by_id.values()]
        if all(len(w) == 1 for w in by_id.values()) and len(set(labels)) == len(labels):
            shows = {o: next(iter(w)) for o, w in by_id.items()}
    printed_alike = Counter(storm_words.values())
    alike = sum(1 for w in storm_words.values() if printed_alike[w] > 1)
    if not shows:  # Storm's own words, ids that print alike told apart by id
        named_by = "Storm's observation valuations" if storm_words else "Storm's ids"
        for s in kept:
            o = ids[s]
            w = storm_words.get(o, "")
            shows[o] = f"{w}#{o}" if w and printed_alike[w] > 1 else w or f"o{o}"
    n_ids = len({ids[s] for s in kept})
    if len({shows[ids[s]] for s in kept}) != n_ids:  # a guard: never a different problem
        raise InputError("", "observables", "readings do not match Storm's observation ids")
    unseen = model.nr_observations - n_ids
    sentence = (
        f"{n_ids} reading{'s' if n_ids != 1 else ''}, one per Storm observation id "
        f"({model.nr_observations} in the model"
        + (f"; {unseen} seen only at dead ends or unreached states" if unseen else "")
        + f"), named by {named_by}"
        + (f"; {alike} of them Storm's observation valuations print alike" if alike else "")
        + "."
    )
    out = [shows.get(ids[s], f"o{ids[s]}") for s in range(len(ids))]
    return out, sentence


def catalogue(doc: dict[str, Any], costs: Sequence[str] = ()) -> dict[str, Any]:
    """A parts catalogue with one part per observed variable: its readings are the
    variable's values (a ``field`` of the observation labels), each of cost 1 unless
    ``costs`` (``VAR=c``) says otherwise."""
    first = doc["observations"][0] if doc["observations"] else ""
    names = [w.split("=", 1)[0] for w in first.split(SEPARATOR) if "=" in w]
    from .parts import parse_costs

    price = parse_costs(costs, names, "VAR")
    return {
        "separator": SEPARATOR,
        "components": {v: {"cost": price.get(v, 1), "field": i} for i, v in enumerate(names)},
    }
