import re
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from helpers import reference_worlds

from jpsd.report import render
from jpsd.report.render import MODES
from jpsd.search.engine import Enumeration
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.tasks.pictures import drawn
from jpsd.world.model import load_world

REFS = [p for p, _ in reference_worlds()][::5]  # hand-made worlds and a sample of random ones
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot not installed")


def _cover(world, graph):
    found = [r.cover for r in Enumeration(world, graph=graph, limit=1)]
    return found[0] if found else tuple(1 << i for i in range(len(world.observations)))


def _svg_text(path):
    root = ET.parse(path).getroot()  # the SVG must parse
    return " ".join("".join(t.itertext()) for t in root.iter("{http://www.w3.org/2000/svg}text"))


@needs_dot
@pytest.mark.parametrize("path", REFS, ids=[f"{p.parent.name}/{p.name}" for p in REFS])
@pytest.mark.parametrize("what", MODES)
def test_every_mode_renders_valid_svg(path, what, tmp_path):
    w = load_world(path)
    g = BeliefGraph(w)
    out = tmp_path / f"{what}.svg"
    cover = _cover(w, g)
    msg = render.render_to_file(w, what, out, cover=cover, **drawn(w, what, cover=cover, graph=g))
    assert msg == f"wrote {out}"
    text = _svg_text(out)
    if what == "world":
        for v in w.vertices:
            assert v in text
    if what == "sensor":
        for y in w.observations:
            assert y in text


def test_missing_dot_falls_back_to_dot_source(tmp_path, monkeypatch):
    monkeypatch.setattr(render.shutil, "which", lambda name: None)
    w = load_world(REFS[0])
    msg = render.render_to_file(w, "world", tmp_path / "w.svg")
    assert "not found" in msg and (tmp_path / "w.dot").exists()
    assert not (tmp_path / "w.svg").exists()
    assert "digraph" in (tmp_path / "w.dot").read_text()


def test_dot_format_needs_no_graphviz(tmp_path, monkeypatch):
    monkeypatch.setattr(render.shutil, "which", lambda name: None)
    w = load_world(REFS[0])
    assert render.render_to_file(w, "beliefs", tmp_path / "b.dot").startswith("wrote")


def test_big_sensor_picture_is_a_summary_with_the_conflicts():
    from jpsd.report.render import MAX_SENSOR_ROWS, sensor_dot
    from jpsd.search.engine import Enumeration
    from jpsd.world.model import load_world

    w = load_world(Path(__file__).resolve().parent.parent / "instances/motivating/harmful.json")
    cover = next(iter(Enumeration(w))).cover
    assert len(cover) > MAX_SENSOR_ROWS
    src = sensor_dot(w, cover).source
    assert "largest 1" in src and "reading 1" not in src and "must tell" in src


def test_grid_worlds_are_drawn_as_grids():
    import json as _json

    from jpsd.report.render import grid_cells, world_dot
    from jpsd.world.generators import grid_localisation
    from jpsd.world.model import world_from_dict

    w = world_from_dict(_json.loads(_json.dumps(grid_localisation(5, seed=1))))
    pos = grid_cells(w)
    assert pos and pos["c1_0"] == (1, 0)
    g = world_dot(w)
    assert g.engine == "neato" and 'pos="' in g.source
    assert grid_cells(load_world(REF_DOOR)) is None


REF_DOOR = Path(__file__).resolve().parent / "data" / "reference" / "door.json"


def test_conflicts_picture_has_an_edge_per_conflict_and_marks_essential_ones():
    from jpsd.report.render import conflicts_dot

    w = load_world(REF_DOOR)
    g = BeliefGraph(w)
    cover = next(iter(Enumeration(w, graph=g))).cover
    src = conflicts_dot(g, cover, drawn(w, "conflicts", cover=cover, graph=g)["essential"]).source
    assert "a -- b" in src and "#b22222" in src  # {a, b} is a conflict, and essential


@pytest.mark.parametrize("what", ["world", "conflicts", "plan", "sensor", "beliefs"])
def test_pictures_do_not_depend_on_the_hash_seed(tmp_path, what):
    """The same world gives the same picture in every process (batch runs compare files)."""
    import os
    import subprocess
    import sys

    from helpers import REF

    world = REF / "random" / "rand-8-4-0.json"  # its neighbours form a ring
    extra = [] if what in ("world", "beliefs") else ["--upper", "1"]
    texts = []
    for seed in ("1", "2", "3"):
        out = tmp_path / f"{seed}.dot"
        p = subprocess.run(
            [
                sys.executable,
                "-m",
                "jpsd",
                "render",
                str(world),
                "-o",
                str(out),
                "--what",
                what,
                *extra,
            ],
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONHASHSEED": seed},
        )
        assert p.returncode == 0, p.stderr
        texts.append(out.read_text())
    assert texts[0] == texts[1] == texts[2]


def test_a_plan_on_a_grid_is_drawn_on_the_map():
    """Each cell filled by the reading it gives, and an arrow for each move the plan makes
    from a cell of one of its beliefs (issue 33: a readable plan picture)."""
    from jpsd.sensing.certify import certified_check
    from jpsd.world.generators import global_localisation
    from jpsd.world.model import world_from_dict

    w = world_from_dict(global_localisation(4, seed=0, width=4, height=4))
    cover = (0b0011, 0b1100)  # two readings: {k0,k1} and {k2,k3}
    res, graph, _ = certified_check(w, cover)
    assert res.sufficient
    src = render.build(w, "plan", cover=cover, **drawn(w, "plan", cover=cover, graph=graph)).source
    shows = {}  # each cell that gives an observation: the one it gives
    for v, labs in ((v, [lab for ls, _ in w.out_edges[v] for lab in ls]) for v in w.vertices):
        if v.startswith("c") and v not in w.goal and labs:
            shows[v] = labs[0]
    fills = {}
    for v in shows:
        attrs = re.search(rf'\t{v} \[label="[^"]*" ([^\]]*)\]', src).group(1)
        fills[v] = re.search(r'fillcolor="?([^" ]+)', attrs).group(1)
    low = {v for v, y in shows.items() if y in ("k0", "k1")}
    assert len({fills[v] for v in low}) == 1 and len({fills[v] for v in set(shows) - low}) == 1
    assert len(set(fills.values())) == 2  # the two readings, two fills
    arrows = [ln.split()[0] for ln in src.splitlines() if "->" in ln]
    planned = {v for b in res.plan.steps for v in graph.names(b)}
    assert arrows and [a for a in arrows if a.replace("c", "t", 1) not in planned] == []


def test_a_plan_on_a_map_numbers_its_moves_by_step():
    """Issue 51: each arrow says the step that first makes it (the start's move is 1), and
    the arrows come in step order, so a cell with several reads as the route does."""
    from jpsd.report.render import plan_steps
    from jpsd.sensing.certify import certified_check
    from jpsd.world.importers import grid
    from jpsd.world.model import world_from_dict

    w = world_from_dict(grid.parse_map("....\n.#..\n..#.\n...C\n", "g.txt", starts=["0,0"]))
    cover = ((1 << len(w.observations)) - 1,)  # blind: one route from the one start
    res, graph, _ = certified_check(w, cover)
    assert res.sufficient
    steps = plan_steps(res.plan)
    assert min(steps.values()) == 1 and len(set(steps.values())) == len(steps)  # a chain
    src = render.build(w, "plan", cover=cover, **drawn(w, "plan", cover=cover, graph=graph)).source
    numbers = [int(n) for n in re.findall(r'-> \S+ \[label="(\d+): ', src)]
    assert numbers and numbers[0] == 1 and numbers == sorted(numbers)
    assert "numbered by the step" in src


def test_no_sensor_suffices_on_a_map_marks_the_doomed_cells_and_the_walk():
    """Issue 51: with harmful sliding (a move may slide one cell further), the picture of
    a failing sensor is the map with the doomed cells marked and the worst case's walk
    from the first doomed start, its moves numbered; not boxes of cell names."""
    from jpsd.sensing.certify import certified_check
    from jpsd.sensing.dynamics import Dynamics
    from jpsd.world.importers import grid
    from jpsd.world.model import world_from_dict

    doc = grid.parse_map("......\n.#..#.\n......\n....C.\n", "g.txt", starts="all",
                         goal=["4,3"], slip=True)  # fmt: skip
    w = world_from_dict(doc)
    dyn = Dynamics(w)
    assert dyn.initial & dyn.doomed  # some start is doomed in the worst case
    finest = tuple(1 << i for i in range(len(w.observations)))
    res, graph, _ = certified_check(w, finest)
    assert not res.sufficient
    src = render.build(
        w, "plan", cover=finest, **drawn(w, "plan", cover=finest, graph=graph)
    ).source
    doomed = set(re.findall(r"\t(c\d+_\d+) \[label=\"c\d+_\d+\ndoomed", src))
    assert doomed == {v for v in dyn.names_of_mask(dyn.doomed) if v.startswith("c")}
    walk = [int(n) for n in re.findall(r'-> \S+ \[label="(\d+): ', src)]
    assert walk == list(range(1, len(walk) + 1)) and walk
    assert "starts are doomed" in src


def test_a_world_too_big_to_read_is_written_as_dot_with_a_line(tmp_path):
    """Issue 51: a 32,767 px picture of a PRISM world helps nobody: past READABLE_NODES
    vertices the DOT source is written, with a line saying why, and the exit is 0."""
    import json as _json

    from helpers import jpsd_cli

    n = 200
    doc = {"name": "line", "observation_vertices": [f"o{i}" for i in range(n)],
           "action_vertices": [f"a{i}" for i in range(n)], "initial": ["o0"],
           "goal": [f"o{n - 1}"], "edges": []}  # fmt: skip
    for i in range(n):
        doc["edges"].append({"from": f"o{i}", "to": f"a{i}", "labels": ["y"]})
        doc["edges"].append({"from": f"a{i}", "to": f"o{min(i + 1, n - 1)}", "labels": ["go"]})
    (tmp_path / "w.json").write_text(_json.dumps(doc))
    r = jpsd_cli("render", tmp_path / "w.json", "-o", tmp_path / "w.svg")
    assert r.returncode == 0, r.stderr
    assert "the world has 400 vertices" in r.stdout + r.stderr
    assert (tmp_path / "w.dot").exists() and not (tmp_path / "w.svg").exists()


def test_too_large_to_draw_is_one_line_and_exit_3(tmp_path):
    """Issue 51: render takes --max-beliefs, and a graph past it is no bad input."""
    from helpers import jpsd_cli

    world = Path(__file__).resolve().parent.parent / "instances/motivating/harmful.json"
    r = jpsd_cli("render", world, "--what", "conflicts", "-o", tmp_path / "c.svg",
                 "--max-beliefs", "5")  # fmt: skip
    assert r.returncode == 3 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "--max-beliefs N raises the bound" in r.stderr and "nothing drawn" in r.stderr
