"""Worlds: validated, immutable p-graphs (SPEC section 1).

``load_world(path)`` reads JSON (or YAML), checks every rule of SPEC section 1
and returns a :class:`World`. Any violation raises :class:`~jpsd.errors.InputError`
naming the file, the field and the value.

Examples
--------
>>> w = world_from_dict({
...     "name": "tiny", "observation_vertices": ["s", "G"], "action_vertices": ["t"],
...     "edges": [{"from": "s", "to": "t", "labels": ["a"]},
...               {"from": "t", "to": "G", "labels": ["go"]}],
...     "initial": ["s"], "goal": ["G"]})
>>> w.observations
('a',)
>>> w.out_edges["t"]
((frozenset({'go'}), 'G'),)
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import InputError
from .stipulations import Formula, StipulationSyntaxError, parse


@dataclass(frozen=True)
class World:
    """A p-graph planning problem. All collections are immutable.

    ``out_edges[v]`` lists ``(labels, target)`` pairs; parallel edges between the
    same two vertices are merged into one label set.
    """

    name: str
    observation_vertices: tuple[str, ...]
    action_vertices: tuple[str, ...]
    out_edges: Mapping[str, tuple[tuple[frozenset[str], str], ...]]
    initial: frozenset[str]
    goal: frozenset[str]
    observations: tuple[str, ...]
    neighbors: frozenset[frozenset[str]] = frozenset()
    stipulations: tuple[Formula, ...] = ()
    description: str = ""
    source: str = field(default="", compare=False)

    @property
    def vertices(self) -> tuple[str, ...]:
        return self.observation_vertices + self.action_vertices

    @property
    def actions(self) -> tuple[str, ...]:
        labels = {
            lab for v in self.action_vertices for labs, _ in self.out_edges[v] for lab in labs
        }
        return tuple(sorted(labels))

    def to_dict(self) -> dict[str, Any]:
        """The world as a SPEC section 1 document (round-trips through ``world_from_dict``)."""
        d: dict[str, Any] = {
            "name": self.name,
            "observation_vertices": list(self.observation_vertices),
            "action_vertices": list(self.action_vertices),
            "edges": [
                {"from": v, "to": t, "labels": sorted(labs)}
                for v in self.vertices
                for labs, t in self.out_edges[v]
            ],
            "initial": sorted(self.initial),
            "goal": sorted(self.goal),
            "observations": list(self.observations),
        }
        if self.description:
            d["description"] = self.description
        if self.neighbors:
            d["neighbors"] = sorted(sorted(p) if len(p) == 2 else [*p, *p] for p in self.neighbors)
        if self.stipulations:
            d["stipulations"] = [str(s) for s in self.stipulations]
        return d


def _str_list(doc: Mapping[str, Any], key: str, src: str, required: bool = True) -> list[str]:
    if key not in doc:
        if required:
            raise InputError(src, key, "missing (required)")
        return []
    val = doc[key]
    if not isinstance(val, list):
        raise InputError(src, key, f"must be a list, got {val!r}")
    for i, item in enumerate(val):
        if not isinstance(item, str) or not item:
            raise InputError(src, f"{key}[{i}]", f"must be a non-empty string, got {item!r}")
    return val


def world_from_dict(doc: Any, source: str = "") -> World:
    """Validate a parsed document against SPEC section 1 and build the World."""
    src = source
    if not isinstance(doc, dict):
        raise InputError(src, "", f"the document must be an object, got {type(doc).__name__}")
    name = doc.get("name", Path(source).stem if source else "world")
    if not isinstance(name, str):
        raise InputError(src, "name", f"must be a string, got {name!r}")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise InputError(src, "description", f"must be a string, got {description!r}")

    obs_v = _str_list(doc, "observation_vertices", src)
    act_v = _str_list(doc, "action_vertices", src)
    seen: dict[str, str] = {}
    for key, names in (("observation_vertices", obs_v), ("action_vertices", act_v)):
        for i, v in enumerate(names):
            if v in seen:
                where = "twice" if seen[v] == key else f"in both {seen[v]} and {key}"
                raise InputError(src, f"{key}[{i}]", f"vertex {v!r} is listed {where}")
            seen[v] = key
    obs_set = set(obs_v)

    if "edges" not in doc:
        raise InputError(src, "edges", "missing (required)")
    edges_doc = doc["edges"]
    if not isinstance(edges_doc, list):
        raise InputError(src, "edges", f"must be a list, got {edges_doc!r}")
    merged: dict[str, dict[str, set[str]]] = {v: {} for v in [*obs_v, *act_v]}
    for i, e in enumerate(edges_doc):
        f = f"edges[{i}]"
        if not isinstance(e, dict):
            raise InputError(src, f, f"must be an object, got {e!r}")
        for end in ("from", "to"):
            if end not in e:
                raise InputError(src, f"{f}.{end}", "missing (required)")
            if e[end] not in seen:
                raise InputError(src, f"{f}.{end}", f"unknown vertex {e[end]!r}")
        u, t = e["from"], e["to"]
        if (u in obs_set) == (t in obs_set):
            kind = "observation" if u in obs_set else "action"
            raise InputError(src, f, f"edge {u!r} -> {t!r} joins two {kind} vertices")
        labels = e.get("labels")
        if not isinstance(labels, list) or not labels:
            raise InputError(src, f"{f}.labels", f"must be a non-empty list, got {labels!r}")
        for j, lab in enumerate(labels):
            if not isinstance(lab, str) or not lab:
                raise InputError(
                    src, f"{f}.labels[{j}]", f"must be a non-empty string, got {lab!r}"
                )
        merged[u].setdefault(t, set()).update(labels)

    initial = _str_list(doc, "initial", src)
    goal = _str_list(doc, "goal", src)
    for key, names in (("initial", initial), ("goal", goal)):
        for i, v in enumerate(names):
            if v not in seen:
                raise InputError(src, f"{key}[{i}]", f"unknown vertex {v!r}")
    if not initial:
        raise InputError(src, "initial", "must name at least one vertex")
    if len({v in obs_set for v in initial}) > 1:
        raise InputError(src, "initial", f"mixes observation and action vertices: {initial!r}")

    used = sorted({lab for v in obs_v for labs in merged[v].values() for lab in labs})
    if "observations" in doc:
        ys = _str_list(doc, "observations", src)
        if len(set(ys)) != len(ys):
            dup = next(y for y in ys if ys.count(y) > 1)
            raise InputError(src, "observations", f"label {dup!r} is listed twice")
        missing = [y for y in used if y not in ys]
        if missing:
            raise InputError(
                src, "observations", f"label {missing[0]!r} is used on an edge but not listed"
            )
        if not ys:
            raise InputError(src, "observations", "must not be empty")
        observations = tuple(ys)
    else:
        observations = tuple(used)
    yset = set(observations)

    neighbors: set[frozenset[str]] = set()
    nb_doc = doc.get("neighbors", [])
    if not isinstance(nb_doc, list):
        raise InputError(src, "neighbors", f"must be a list of label pairs, got {nb_doc!r}")
    for i, pair in enumerate(nb_doc):
        if not isinstance(pair, list) or len(pair) != 2:
            raise InputError(src, f"neighbors[{i}]", f"must be a pair of labels, got {pair!r}")
        for lab in pair:
            if lab not in yset:
                raise InputError(src, f"neighbors[{i}]", f"label {lab!r} is not an observation")
        neighbors.add(frozenset(pair))

    st_doc = doc.get("stipulations", [])
    if not isinstance(st_doc, list):
        raise InputError(src, "stipulations", f"must be a list of strings, got {st_doc!r}")
    stipulations = []
    for i, text in enumerate(st_doc):
        if not isinstance(text, str):
            raise InputError(src, f"stipulations[{i}]", f"must be a string, got {text!r}")
        try:
            stipulations.append(parse(text, seen))
        except StipulationSyntaxError as err:
            raise InputError(src, f"stipulations[{i}]", f"{err} in {text!r}") from None

    out_edges = {
        v: tuple((frozenset(labs), t) for t, labs in targets.items())
        for v, targets in merged.items()
    }
    return World(
        name=name,
        observation_vertices=tuple(obs_v),
        action_vertices=tuple(act_v),
        out_edges=out_edges,
        initial=frozenset(initial),
        goal=frozenset(goal),
        observations=observations,
        neighbors=frozenset(neighbors),
        stipulations=tuple(stipulations),
        description=description,
        source=source,
    )


def read_document(path: str | Path) -> Any:
    """Parse a JSON or YAML file; any failure is an InputError naming the file."""
    p = Path(path)
    src = str(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(src, "", "no such file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(src, "", f"cannot read: {err}") from None
    if p.suffix.lower() in (".yaml", ".yml"):
        import yaml

        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as err:
            msg = str(err).replace("\n", " ")
            raise InputError(src, "", f"not valid YAML: {msg}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError(src, "", f"not valid JSON: {err}") from None


def load_world(path: str | Path) -> World:
    """Load and validate a world file (JSON, or YAML by extension)."""
    return world_from_dict(read_document(path), source=str(path))
