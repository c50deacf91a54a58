"""Mutated world files: every one ends in a verdict or one short line, never a traceback."""

import contextlib
import io
import json
import resource
import time

import pytest
import yaml
from helpers import REF
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jpsd.cli.main import main

BASES = [
    json.loads((REF / n).read_text()) for n in ("door.json", "two-routes.json", "privacy.json")
]

values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.just(10**5000),
    st.floats(allow_nan=True),
    st.text(max_size=5),
    st.just("\ud800"),
    st.just("x" * 100_000),
    st.just("not " * 500 + "known(pL)"),
    st.just("(" * 300 + "known(pL)" + ")" * 300),
    st.lists(st.text(max_size=3), max_size=3),
    st.recursive(st.just([]), lambda s: st.lists(s, max_size=2), max_leaves=60),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)


def _paths(doc, prefix=()):
    yield prefix
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _paths(v, (*prefix, i))


def _mutate(doc, path, how, value):
    if not path:
        return value if how == "replace" else doc
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    last = path[-1]
    if how == "delete":
        del parent[last]
    elif how == "rename" and isinstance(parent, dict):
        parent[str(last) + "s"] = parent.pop(last)
    else:
        parent[last] = value
    return doc


def _run(tmp_path, text, suffix, command):
    f = tmp_path / f"w{suffix}"
    f.write_text(text, encoding="utf-8", errors="surrogatepass")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        if command == "check":
            cover = tmp_path / "c.json"
            cover.write_text('[["a"], ["b"]]')
            rc = main(["check", str(f), "--cover", str(cover)])
        else:
            rc = main([command, str(f), "--time-limit", "5", "--limit", "3"])
    return rc, err.getvalue()


@settings(
    max_examples=400,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(
    st.integers(0, len(BASES) - 1),
    st.data(),
    st.sampled_from(["replace", "delete", "rename"]),
    values,
    st.sampled_from([".json", ".yaml"]),
    st.sampled_from(["enumerate", "check"]),
)
def test_mutated_worlds_give_one_line_or_a_verdict(tmp_path, base, data, how, value, suffix, cmd):
    doc = json.loads(json.dumps(BASES[base]))
    paths = list(_paths(doc))
    path = data.draw(st.sampled_from(paths))
    doc = _mutate(doc, path, how, value)
    if suffix == ".json":
        try:
            text = json.dumps(doc)
        except (ValueError, TypeError):
            return
    else:
        try:
            text = yaml.safe_dump(doc)
        except (ValueError, TypeError, yaml.YAMLError, RecursionError):
            return
    t0 = time.perf_counter()
    rc, err = _run(tmp_path, text, suffix, cmd)
    assert time.perf_counter() - t0 < 10  # bounded time (the runs carry a 5 s limit)
    assert rc in (0, 1, 2, 3), err
    assert "Traceback" not in err
    if rc == 2:
        assert err.count("\n") == 1 and len(err) < 300, err[:600]
    # bounded memory: the whole process, after every example so far
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss < 1 << 20  # KiB: 1 GiB


def test_yaml_alias_bomb_is_refused_before_expanding(tmp_path):
    levels = ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    for i in range(1, 9):
        levels.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]")
    rc, err = _run(tmp_path, "\n".join(levels) + "\n", ".yaml", "enumerate")
    assert rc == 2 and "aliases" in err and len(err) < 300


def test_unknown_field_names_the_nearest_known_one(tmp_path):
    doc = json.loads((REF / "privacy.json").read_text())
    doc["stipulation"] = doc.pop("stipulations")
    rc, err = _run(tmp_path, json.dumps(doc), ".json", "enumerate")
    assert rc == 2 and "'stipulation'" in err and "did you mean 'stipulations'" in err


def test_json_file_with_yaml_content_gets_a_hint(tmp_path):
    rc, err = _run(tmp_path, "name: door\nedges: []\n", ".json", "enumerate")
    assert rc == 2 and "looks like YAML" in err


def test_a_huge_value_is_quoted_short(tmp_path):
    doc = json.loads((REF / "door.json").read_text())
    doc["initial"] = ["p" * 10_000_000]
    rc, err = _run(tmp_path, json.dumps(doc), ".json", "enumerate")
    assert rc == 2 and len(err) < 300


@pytest.mark.parametrize("base", range(len(BASES)))
@pytest.mark.parametrize("cmd", ["enumerate", "distinctions", "optimize", "count"])
def test_a_world_with_no_edges_gets_a_verdict(tmp_path, base, cmd):
    """No edges: no observation at all (|Y| = 0), or none reaching the goal. Found by the
    fuzzer: the empty sensor's stand-in (1,) named an observation that does not exist."""
    doc = json.loads(json.dumps(BASES[base]))
    doc["edges"] = []
    f = tmp_path / "w.json"
    f.write_text(json.dumps(doc))
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main([cmd, str(f), "--time-limit", "5"])
    assert rc in (0, 1, 2, 3) and "internal error" not in err.getvalue(), err.getvalue()
