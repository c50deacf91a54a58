"""jpsd design: minimal sufficient sets of parts against brute force over every subset, the
paper's Fig. 1 catalogue, and one-line refusals of bad catalogues."""

import json
import random
from itertools import combinations

import pytest
import yaml
from helpers import jpsd_cli, random_worlds
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.errors import InputError
from jpsd.search.design import Part, design, product, read_catalogue
from jpsd.sensing.almostsure import check_almost_sure
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import suffices
from jpsd.world.model import load_world


def _random_parts(n: int, k: int, rng: random.Random) -> list[Part]:
    """k parts, each a random cover of n observations (noisy ones included)."""
    parts = []
    for i in range(k):
        r = rng.randint(1, 3)
        sets = [0] * r
        for y in range(n):
            for j in rng.sample(range(r), rng.choice([1, 1, 1, 2]) if r > 1 else 1):
                sets[j] |= 1 << y
        parts.append(Part(f"p{i}", rng.randint(0, 9), tuple(sorted({s for s in sets if s}))))
    return parts


def _brute(world, parts, semantics="strong"):
    g = BeliefGraph(world)
    n = len(world.observations)

    def ok(cover):
        if semantics == "strong":
            return suffices(g, cover)
        return check_almost_sure(BeliefGraph(world, cover=cover), cover).sufficient

    good = [
        set(c)
        for r in range(len(parts) + 1)
        for c in combinations(range(len(parts)), r)
        if ok(product([parts[i] for i in c], n))
    ]
    minimal = [s for s in good if not any(o < s for o in good)]
    return minimal, good


@settings(max_examples=60)
@given(
    random_worlds(labels=(2, 5)),
    st.integers(1, 5),
    st.integers(0, 10_000),
    st.sampled_from(["strong", "almost-sure"]),
)
def test_design_equals_brute_force_over_every_subset(world, k, seed, semantics):
    """Under either semantics (SPEC sections 4 and 11): brute force decides every subset
    with the checker on the product's own whole graph, never with the oracle."""
    parts = _random_parts(len(world.observations), k, random.Random(seed))
    d = design(world, parts, semantics=semantics)
    minimal, good = _brute(world, parts, semantics)
    assert d.semantics == semantics
    names = [p.name for p in parts]
    assert d.complete
    if not good:
        assert d.hopeless and not d.minimal and d.cheapest is None
        return
    assert sorted(sorted(c.components) for c in d.minimal) == sorted(
        sorted(names[i] for i in s) for s in minimal
    )
    best = min(sum(parts[i].cost for i in s) for s in good)
    assert d.cheapest.cost == best and d.cheapest.optimal
    assert set(d.essential) == {names[i] for i in set.intersection(*minimal)}
    assert set(d.never_needed) == set(names) - {names[i] for s in minimal for i in s}
    # every subset, as the report draws it: brute force's verdict on each
    d = design(world, parts, semantics=semantics, lattice=5)
    want = {tuple(sorted(names[i] for i in c)) for c in map(tuple, good)}
    assert len(d.lattice) == 2 ** len(parts)
    assert {k for k, ok in d.lattice.items() if ok} == want


def test_the_papers_fig1_sentence():
    """Each of camera, distance and lidar suffices alone on the harmful world; with benign
    collisions nothing at all is needed."""
    doc = yaml.safe_load(open("instances/motivating/parts.yaml"))
    harmful = load_world("instances/motivating/harmful.json")
    d = design(harmful, read_catalogue(doc, harmful, "parts.yaml"))
    assert sorted(c.components for c in d.minimal) == [("camera",), ("distance",), ("lidar",)]
    assert d.cheapest.components == ("distance",) and d.cheapest.optimal
    benign = load_world("instances/motivating/benign.json")
    d = design(benign, read_catalogue(doc, benign, "parts.yaml"))
    assert [c.components for c in d.minimal] == [()]
    assert d.never_needed == ["camera", "distance", "lidar"]
    # the field shorthand gives the covers of the shipped sensors
    parts = {p.name: p for p in read_catalogue(doc, harmful, "parts.yaml")}
    for name in ("camera", "distance", "lidar"):
        ys = harmful.observations
        sets = json.load(open(f"instances/motivating/sensors/{name}.json"))
        masks = sorted(sum(1 << ys.index(y) for y in s) for s in sets)
        assert list(parts[name].sets) == masks, name


def test_cli_json_and_plans(tmp_path):
    p = jpsd_cli(
        "design",
        "instances/motivating/harmful.json",
        "--catalogue",
        "instances/motivating/parts.yaml",
        "--format",
        "json",
        "--plans",
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["cheapest"] == {"components": ["distance"], "cost": 10, "optimal": True}
    assert out["essential"] == [] and out["never_needed"] == [] and out["complete"]
    assert all("plan" in m for m in out["minimal"])


@pytest.mark.parametrize(
    "component, field",
    [
        ({"cost": -1, "field": 0}, "components.eye.cost"),
        ({"cost": 1, "readings": {"r": ["no-such"]}}, "components.eye.readings.r"),
        ({"cost": 1, "readings": {"r": ["white/far/----"]}}, "components.eye.readings"),
        ({"cost": 1, "field": 7}, "components.eye.field"),
        ("camera", "components.eye"),
        # a typo would make the part free (issue 33): refused, with the field it meant
        ({"cots": 5, "field": 0}, "components.eye.cots"),
    ],
)
def test_bad_catalogues_are_one_line(tmp_path, component, field):
    world = load_world("instances/motivating/harmful.json")
    with pytest.raises(InputError) as err:
        read_catalogue({"components": {"eye": component}}, world, "bad.yaml")
    assert err.value.field == field
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"components": {"eye": component}}))
    p = jpsd_cli("design", "instances/motivating/harmful.json", "--catalogue", str(path))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert field in p.stderr


def test_no_combination_suffices_says_why(tmp_path):
    path = tmp_path / "blind.json"
    path.write_text(
        json.dumps(
            {
                "components": {
                    "blind": {
                        "cost": 1,
                        "readings": {
                            "x": list(load_world("instances/motivating/harmful.json").observations)
                        },
                    }
                }
            }
        )
    )
    p = jpsd_cli("design", "instances/motivating/harmful.json", "--catalogue", str(path))
    assert p.returncode == 0 and "No combination suffices" in p.stdout
    assert "losing" in p.stdout


def test_the_catalogue_schema_holds_the_shipped_catalogue():
    import jsonschema

    schema = json.load(open("docs/catalogue.schema.json"))
    jsonschema.validate(yaml.safe_load(open("instances/motivating/parts.yaml")), schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"components": {"eye": {"cost": -1, "field": 0}}}, schema)


def test_the_report_gains_a_which_parts_section():
    from jpsd.tasks.page import build_report

    world = load_world("instances/motivating/harmful.json")
    doc = yaml.safe_load(open("instances/motivating/parts.yaml"))
    page, data = build_report(world, catalogue=read_catalogue(doc, world, "parts.yaml"))
    assert "Which parts to buy" in page and "class=best" in page
    assert data["design"]["cheapest"]["components"] == ["distance"]
    from jpsd.report.render import dot_available

    if dot_available():  # the lattice of all 8 subsets, as a picture
        section = page.split("Which parts to buy", 1)[1]
        assert section.count('<g id="node') == 8


def test_a_catalogue_typo_says_what_was_meant():
    world = load_world("instances/motivating/harmful.json")
    with pytest.raises(InputError, match="did you mean 'cost'"):
        read_catalogue({"components": {"eye": {"cots": 5, "field": 0}}}, world, "bad.yaml")
    with pytest.raises(InputError, match="did you mean 'components'"):
        read_catalogue({"components": {}, "componets": {}}, world, "bad.yaml")
