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

from ..errors import InputError, quote
from ..runtime.resources import resolve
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
    #: the semantics the world asks for (SPEC section 11); "" is the default, strong.
    #: A command's --semantics overrides it.
    semantics: str = ""
    source: str = field(default="", compare=False)

    def __repr__(self) -> str:  # one line: the dataclass's would print every edge
        def n(k: int, one: str, many: str) -> str:
            return f"{k} {one if k == 1 else many}"

        return (
            f"World({self.name!r}: "
            f"{n(len(self.observation_vertices), 'observation vertex', 'observation vertices')}, "
            f"{n(len(self.action_vertices), 'action vertex', 'action vertices')}, "
            f"{n(len(self.observations), 'observation', 'observations')}, "
            f"{n(len(self.initial), 'start', 'starts')}, "
            f"{n(len(self.goal), 'goal vertex', 'goal vertices')})"
        )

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
        if self.semantics:
            d["semantics"] = self.semantics
        if self.neighbors:
            d["neighbors"] = sorted(sorted(p) if len(p) == 2 else [*p, *p] for p in self.neighbors)
        if self.stipulations:
            d["stipulations"] = [str(s) for s in self.stipulations]
        return d


def require_plain(world: World, what: str) -> None:
    """The one refusal of everything that needs a world without stipulations.

    With stipulations a finer sensor may reveal too much, so the monotonicity
    that the local engine (SPEC section 9), the oracle engine (section 10),
    distinctions and coarsest partitions rest on does not hold.
    """
    if world.stipulations:
        raise InputError(
            world.source,
            "stipulations",
            f"{what} needs a world without stipulations (there a finer sensor may reveal "
            "too much); jpsd enumerate runs on it",
        )


def _str_list(doc: Mapping[str, Any], key: str, src: str, required: bool = True) -> list[str]:
    if key not in doc:
        if required:
            raise InputError(src, key, "missing (required)")
        return []
    val = doc[key]
    if not isinstance(val, list):
        raise InputError(src, key, f"must be a list, got {quote(val)}")
    for i, item in enumerate(val):
        if not isinstance(item, str) or not item:
            raise InputError(src, f"{key}[{i}]", f"must be a non-empty string, got {quote(item)}")
        if len(item) > MAX_NAME:
            raise InputError(
                src, f"{key}[{i}]", f"longer than {MAX_NAME} characters: {quote(item)}"
            )
    return val


#: longest vertex name or label accepted
MAX_NAME = 200

FIELDS = (
    "name",
    "description",
    "observation_vertices",
    "action_vertices",
    "edges",
    "initial",
    "goal",
    "observations",
    "neighbors",
    "stipulations",
    "semantics",
)
#: SPEC section 4 (the worst case) and section 11 (probability one)
SEMANTICS = ("strong", "almost-sure")
EDGE_FIELDS = ("from", "to", "labels")


def refuse_unknown(keys, known: tuple[str, ...], src: str, where: str) -> None:
    """Refuse a field the format does not have (a typo would silently drop a rule)."""
    import difflib

    for k in keys:
        if k not in known:
            near = difflib.get_close_matches(str(k), known, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else f" (known: {', '.join(known)})"
            raise InputError(src, f"{where}{str(k)[:80]}", f"unknown field{hint}")


def world_from_dict(doc: Any, source: str = "") -> World:
    """Validate a parsed document against SPEC section 1 and build the World."""
    src = source
    if not isinstance(doc, dict):
        raise InputError(src, "", f"the document must be an object, got {type(doc).__name__}")
    refuse_unknown(doc, FIELDS, src, "")
    name = doc.get("name", Path(source).stem if source else "world")
    if not isinstance(name, str):
        raise InputError(src, "name", f"must be a string, got {quote(name)}")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise InputError(src, "description", f"must be a string, got {quote(description)}")
    semantics = doc.get("semantics", "")
    if semantics not in ("", *SEMANTICS):
        raise InputError(src, "semantics", f"must be strong or almost-sure, got {quote(semantics)}")

    obs_v = _str_list(doc, "observation_vertices", src)
    act_v = _str_list(doc, "action_vertices", src)
    seen: dict[str, str] = {}
    for key, names in (("observation_vertices", obs_v), ("action_vertices", act_v)):
        for i, v in enumerate(names):
            if v in seen:
                where = "twice" if seen[v] == key else f"in both {seen[v]} and {key}"
                raise InputError(src, f"{key}[{i}]", f"vertex {quote(v)} is listed {where}")
            seen[v] = key
    obs_set = set(obs_v)

    if "edges" not in doc:
        raise InputError(src, "edges", "missing (required)")
    edges_doc = doc["edges"]
    if not isinstance(edges_doc, list):
        raise InputError(src, "edges", f"must be a list, got {quote(edges_doc)}")
    merged: dict[str, dict[str, set[str]]] = {v: {} for v in [*obs_v, *act_v]}
    for i, e in enumerate(edges_doc):
        f = f"edges[{i}]"
        if not isinstance(e, dict):
            raise InputError(src, f, f"must be an object, got {quote(e)}")
        refuse_unknown(e, EDGE_FIELDS, src, f"{f}.")
        for end in ("from", "to"):
            if end not in e:
                raise InputError(src, f"{f}.{end}", "missing (required)")
            if not isinstance(e[end], str):
                raise InputError(src, f"{f}.{end}", f"must be a vertex name, got {quote(e[end])}")
            if e[end] not in seen:
                raise InputError(src, f"{f}.{end}", f"unknown vertex {quote(e[end])}")
        u, t = e["from"], e["to"]
        if (u in obs_set) == (t in obs_set):
            kind = "observation" if u in obs_set else "action"
            raise InputError(src, f, f"edge {quote(u)} -> {quote(t)} joins two {kind} vertices")
        labels = e.get("labels")
        if not isinstance(labels, list) or not labels:
            raise InputError(src, f"{f}.labels", f"must be a non-empty list, got {quote(labels)}")
        for j, lab in enumerate(labels):
            if not isinstance(lab, str) or not lab or len(lab) > MAX_NAME:
                raise InputError(
                    src,
                    f"{f}.labels[{j}]",
                    f"must be a non-empty string of at most {MAX_NAME} characters, "
                    f"got {quote(lab)}",
                )
        merged[u].setdefault(t, set()).update(labels)

    initial = _str_list(doc, "initial", src)
    goal = _str_list(doc, "goal", src)
    for key, names in (("initial", initial), ("goal", goal)):
        for i, v in enumerate(names):
            if v not in seen:
                raise InputError(src, f"{key}[{i}]", f"unknown vertex {quote(v)}")
    if not initial:
        raise InputError(src, "initial", "must name at least one vertex")
    if len({v in obs_set for v in initial}) > 1:
        raise InputError(src, "initial", f"mixes observation and action vertices: {quote(initial)}")

    used = sorted({lab for v in obs_v for labs in merged[v].values() for lab in labs})
    if "observations" in doc:
        ys = _str_list(doc, "observations", src)
        if len(set(ys)) != len(ys):
            dup = next(y for y in ys if ys.count(y) > 1)
            raise InputError(src, "observations", f"label {quote(dup)} is listed twice")
        missing = [y for y in used if y not in ys]
        if missing:
            raise InputError(
                src, "observations", f"label {quote(missing[0])} is used on an edge but not listed"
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
        raise InputError(src, "neighbors", f"must be a list of label pairs, got {quote(nb_doc)}")
    for i, pair in enumerate(nb_doc):
        if not isinstance(pair, list) or len(pair) != 2:
            raise InputError(src, f"neighbors[{i}]", f"must be a pair of labels, got {quote(pair)}")
        for lab in pair:
            if not isinstance(lab, str) or lab not in yset:
                raise InputError(
                    src, f"neighbors[{i}]", f"label {quote(lab)} is not an observation"
                )
        neighbors.add(frozenset(pair))

    st_doc = doc.get("stipulations", [])
    if not isinstance(st_doc, list):
        raise InputError(src, "stipulations", f"must be a list of strings, got {quote(st_doc)}")
    stipulations = []
    for i, text in enumerate(st_doc):
        if not isinstance(text, str):
            raise InputError(src, f"stipulations[{i}]", f"must be a string, got {quote(text)}")
        try:
            stipulations.append(parse(text, seen))
        except StipulationSyntaxError as err:
            raise InputError(src, f"stipulations[{i}]", f"{err} in {quote(text)}") from None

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
        semantics=semantics,
        source=source,
    )


def semantics_for(world: World, given: str | None) -> str:
    """The semantics a command answers under: ``given`` (its --semantics), else the
    world's own ``semantics`` field, else strong. The one place this is chosen."""
    return given or world.semantics or "strong"


#: a world file larger than this is refused before parsing
MAX_BYTES = 64 << 20
#: deeper nesting than this is refused (the format needs four levels)
MAX_DEPTH = 32


def read_bytes(path: str | Path) -> bytes:
    """A world file's bytes, capped at :data:`MAX_BYTES`; failures name the file."""
    src = str(path)
    path = resolve(path)  # example:NAME is a packaged file
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_BYTES + 1)
    except FileNotFoundError:
        raise InputError(src, "", "no such file") from None
    except IsADirectoryError:
        raise InputError(src, "", "is a folder, not a file") from None
    except OSError as err:
        raise InputError(src, "", f"cannot read: {err.strerror or err}") from None
    if len(raw) > MAX_BYTES:
        raise InputError(src, "", f"larger than {MAX_BYTES >> 20} MiB; not a world file")
    return raw


def read_document(path: str | Path) -> Any:
    """Parse a JSON or YAML file; any failure is an InputError naming the file.

    Bounded before anything is built: the size is capped (``/dev/zero`` is
    refused, not read), YAML aliases are refused (an alias bomb expands to
    gigabytes), and so is nesting deeper than :data:`MAX_DEPTH`.
    """
    return parse_document(read_bytes(path), str(path), Path(resolve(path)).suffix)


#: what to run on a file that is another format than a world file (sniffed by its start)
_IMPORTS = (
    ("type octile", "a MovingAI map: jpsd import grid FILE --goal X,Y -o WORLD.json"),
    ("pomdp", "a PRISM program: jpsd import prism FILE --goal-label L -o WORLD.json"),
    ("mdp", "a PRISM program: jpsd import prism FILE --goal-label L -o WORLD.json"),
    ("dtmc", "a PRISM program: jpsd import prism FILE --goal-label L -o WORLD.json"),
    ("@type:", "a Storm DRN file: jpsd import drn FILE --goal-label L -o WORLD.json"),
    ("discount:", "a .POMDP file: jpsd import pomdp FILE --goal-reward -o WORLD.json"),
)


def _other_format(text: str, src: str) -> str:
    """'; this is ...: jpsd import ...' for a file of another format, else ''."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    lines = [ln for ln in lines if not ln.startswith("//")]  # PRISM comments
    first = lines[0].lower() if lines else ""
    for start, what in _IMPORTS:
        if first.startswith(start):
            return f"; this is {what.replace('FILE', src)}"
    if lines and all(set(ln) <= set(".#SC0123456789@OTWG") for ln in lines):
        return f"; this is a floor plan: jpsd import grid {src} --goal X,Y -o WORLD.json"
    return ""


def parse_document(raw: bytes, src: str, suffix: str | None = None) -> Any:
    """Parse the bytes of a file named ``src`` (YAML when it, or ``suffix``, is
    .yaml/.yml). A file of a format jpsd imports says which import to run."""
    if len(raw) > MAX_BYTES:
        raise InputError(src, "", f"larger than {MAX_BYTES >> 20} MiB; not a world file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(src, "", f"not UTF-8 text (byte {err.start})") from None
    if not text.strip():
        raise InputError(src, "", "the file is empty; a world file is a JSON object (SPEC 1)")
    yaml_name = (suffix or Path(src).suffix).lower() in (".yaml", ".yml")
    if yaml_name:
        doc = _yaml(text, src)
    else:
        try:
            doc = json.loads(text)
        except RecursionError:
            raise InputError(src, "", f"nested more than {MAX_DEPTH} levels deep") from None
        except ValueError as err:  # JSONDecodeError, and ints past Python's digit limit
            hint = _other_format(text, src)
            if not hint and isinstance(err, json.JSONDecodeError) and _looks_like_yaml(text):
                hint = "; it looks like YAML: name the file .yaml"
            msg = str(err).splitlines()[0][:160]
            if hint:
                raise InputError(src, "", f"not a world file{hint}") from None
            raise InputError(src, "", f"not valid JSON: {msg}{hint}") from None
    if isinstance(doc, dict) and "image" in doc and "resolution" in doc and "edges" not in doc:
        raise InputError(
            src,
            "",
            f"not a world file; this is a ROS map: jpsd import rosmap {src} --goal X,Y "
            "-o WORLD.json",
        )
    _check_depth(doc, src)
    return doc


def _yaml(text: str, src: str) -> Any:
    import yaml

    class _NoAliases(yaml.SafeLoader):
        def compose_node(self, parent, index):  # type: ignore[override]
            if self.check_event(yaml.AliasEvent):
                ev = self.peek_event()
                raise InputError(
                    src,
                    "",
                    f"YAML aliases are not accepted (alias at line {ev.start_mark.line + 1})",
                )
            return super().compose_node(parent, index)

    try:
        return yaml.load(text, Loader=_NoAliases)  # noqa: S506 - a SafeLoader subclass
    except RecursionError:
        raise InputError(src, "", f"nested more than {MAX_DEPTH} levels deep") from None
    except yaml.YAMLError as err:
        msg = str(err).replace("\n", " ")[:200]
        raise InputError(src, "", f"not valid YAML: {msg}") from None
    except ValueError as err:
        raise InputError(src, "", f"not valid YAML: {str(err)[:160]}") from None


def _looks_like_yaml(text: str) -> bool:
    head = text.lstrip()[:2000]
    return bool(head) and head[0] not in "{[" and ":" in head.splitlines()[0]


def _check_depth(doc: Any, src: str) -> None:
    stack = [(doc, 1)]
    while stack:
        node, d = stack.pop()
        if d > MAX_DEPTH:
            raise InputError(src, "", f"nested more than {MAX_DEPTH} levels deep")
        if isinstance(node, dict):
            stack.extend((v, d + 1) for v in node.values())
        elif isinstance(node, list):
            stack.extend((v, d + 1) for v in node)


def load_world(path: str | Path) -> World:
    """Load and validate a world file (JSON, or YAML by extension)."""
    return world_from_dict(read_document(path), source=str(path))


def world_from_bytes(raw: bytes, source: str) -> World:
    """The world in a file's bytes, read elsewhere (a batch task carries them).

    Messages name ``source`` exactly as :func:`load_world` on that path would.
    """
    return world_from_dict(parse_document(raw, source), source=source)
