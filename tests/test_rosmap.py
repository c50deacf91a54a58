"""jpsd import rosmap and the parts catalogue of map worlds (issue 50): a ROS map is
exactly ``import grid``'s world for its floor plan, the coarsening rule holds pixel by
pixel, bad input is one line, and ``design`` over the generated parts equals brute force
over every subset of parts under both semantics."""

import itertools
import json
from pathlib import Path

import pytest
import yaml
from helpers import jpsd_cli
from PIL import Image

from jpsd.search.design import design, product, read_catalogue
from jpsd.sensing.decide import decide
from jpsd.world.importers import grid, parts, rosmap
from jpsd.world.model import world_from_dict

ROOT = Path(__file__).resolve().parent.parent
MAPS = ROOT / "instances" / "maps"


def _write_map(tmp: Path, rows: list[str], px: int, *, unknown_margin: bool = False,
               negate: bool = False, name: str = "m") -> Path:  # fmt: skip
    """The floor plan as map_saver would write it: px x px pixels per cell, free 254,
    walls 0 (inverted with ``negate``), an unknown (205) ring around it if asked."""
    pad = 1 if unknown_margin else 0
    w, h = (len(rows[0]) + 2 * pad) * px, (len(rows) + 2 * pad) * px
    img = Image.new("L", (w, h), 205)
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            v = 254 if ch != "#" else 0
            box = ((x + pad) * px, (y + pad) * px, (x + pad + 1) * px, (y + pad + 1) * px)
            img.paste(255 - v if negate else v, box)
    img.save(tmp / f"{name}.pgm")
    meta = {"image": f"{name}.pgm", "resolution": 0.05, "origin": [-2.0, 1.0, 0.0],
            "negate": int(negate), "occupied_thresh": 0.65, "free_thresh": 0.196}  # fmt: skip
    (tmp / f"{name}.yaml").write_text(yaml.safe_dump(meta))
    return tmp / f"{name}.yaml"


def _movingai_rows(path: Path) -> list[str]:
    lines = path.read_text().splitlines()
    body = lines[lines.index("map") + 1 :]
    return ["".join("." if ch in ".GS" else "#" for ch in row) for row in body]


@pytest.mark.parametrize("harmful", [False, True])
def test_a_pgm_of_a_movingai_map_is_import_grids_world(tmp_path, harmful):
    rows = _movingai_rows(MAPS / "rooms.map")
    meta = _write_map(tmp_path, rows, 4)
    want = grid.read(MAPS / "rooms.map", goal=["11,15"], starts="all", harmful_walls=harmful)
    got = rosmap.read(meta, cell=0.2, goal=["11,15"], harmful_walls=harmful)
    for key in ("observation_vertices", "action_vertices", "edges", "initial", "goal"):
        assert got[key] == want[key], key
    # and in metres: the goal cell's centre in the map frame (origin -2.0, 1.0)
    h = len(rows) * 4
    x, y = -2.0 + (11 * 4 + 2) * 0.05, 1.0 + (h - 1 - (15 * 4 + 2)) * 0.05
    assert rosmap.read(meta, cell=0.2, goal=[f"{x:.3f},{y:.3f}"])["goal"] == want["goal"]


def test_the_coarsening_rule_pixel_by_pixel(tmp_path):
    rows = ["....", "....", "...."]
    meta = _write_map(tmp_path, rows, 4, negate=True)
    plan = rosmap.coarsen(rosmap.free_pixels(yaml.safe_load(meta.read_text()),
                                             tmp_path / "m.pgm", "m"), 4)  # fmt: skip
    assert plan == rows  # negate: 1 reads the inverted image the same
    img = Image.open(tmp_path / "m.pgm")
    img.putpixel((5, 1), 50)  # one unknown pixel (negated: p = 50/255) in cell 1,0
    img.putpixel((14, 9), 255)  # one occupied pixel in cell 3,2
    img.save(tmp_path / "m.pgm")
    doc = yaml.safe_load(meta.read_text())
    plan = rosmap.coarsen(rosmap.free_pixels(doc, tmp_path / "m.pgm", "m"), 4)
    assert plan == [".#..", "....", "...#"]
    # cells reaching past the image's edge are walls: 16 px wide in cells of 5 px
    assert rosmap.coarsen(rosmap.free_pixels(doc, tmp_path / "m.pgm", "m"), 5)[0][-1] == "#"


def _bad(tmp_path, tweak):
    meta = _write_map(tmp_path, [".....", ".#...", "....."], 4)
    doc = yaml.safe_load(meta.read_text())
    args = tweak(doc, tmp_path) or []
    meta.write_text(yaml.safe_dump(doc))
    return jpsd_cli("import", "rosmap", meta, "--cell", "0.2", *args)


@pytest.mark.parametrize(
    "tweak,words",
    [
        (lambda d, t: d.update(image="gone.pgm") or ["--goal", "0,0"], "no such image"),
        (lambda d, t: d.update(free_thresh=1.5) or ["--goal", "0,0"], "free_thresh"),
        (lambda d, t: d.update(occupied_thresh=-1) or ["--goal", "0,0"], "occupied_thresh"),
        (
            lambda d, t: (
                Image.new("RGB", (20, 12)).save(t / "m.pgm", format="PPM") or ["--goal", "0,0"]
            ),
            "not greyscale",
        ),  # fmt: skip
        (lambda d, t: ["--goal", "0,0", "--cell", "0.01"], "smaller than a pixel"),
        (lambda d, t: ["--goal", "1,1"], "in a wall"),
        (lambda d, t: ["--goal", "9,9"], "outside the map"),
        (lambda d, t: ["--goal=-5.0,0.0"], "outside the map"),
        (lambda d, t: d.update(resolution=0) or ["--goal", "0,0"], "resolution"),
        (lambda d, t: [], "--goal"),
    ],
)
def test_bad_input_is_one_line(tmp_path, tweak, words):
    r = _bad(tmp_path, tweak)
    assert r.returncode == 2 and r.stdout == "", r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and words in r.stderr, r.stderr


def test_a_thousand_free_cells_import_and_every_part_reads_what_it_says(tmp_path):
    rows = ["." * 40] * 25
    rows[10] = "." * 18 + "#" * 4 + "." * 18
    meta = _write_map(tmp_path, rows, 2)
    out, cat = tmp_path / "w.json", tmp_path / "p.yaml"
    r = jpsd_cli("import", "rosmap", meta, "--cell", "0.1", "--goal", "39,24", "--range", "2",
                 "-o", out, "--catalogue-out", cat)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "996 free cells" in r.stderr and "cells of 0.1 m (2 px)" in r.stderr
    doc = json.loads((tmp_path / "w.json").read_text())
    shows = {e["from"]: e["labels"][0] for e in doc["edges"] if e["from"].startswith("c")}
    # cell 19,9 is just above the wall: bump S, range S 0; range N: 9 free cells, beyond 2
    assert shows["c19_9"].split("/")[2] == "bS=wall" and "/rS=0/" in shows["c19_9"]
    assert "/rN=beyond/" in shows["c19_9"] and "/rE=beyond/" in shows["c19_9"]
    assert shows["c0_0"].startswith("bN=wall/bE=free/bS=free/bW=wall/rN=0/rE=beyond")
    cat = yaml.safe_load((tmp_path / "p.yaml").read_text())
    assert set(cat["components"]) == {f"{k}_{s}" for k in ("bump", "range") for s in "NESW"} | {
        "lidar", "goal_beacon"}  # fmt: skip


def _brute_force(world, cat, semantics):
    """The minimal sufficient subsets of parts, by checking every subset."""
    n = len(world.observations)
    good = []
    for r in range(len(cat) + 1):
        for combo in itertools.combinations(cat, r):
            if any(set(g) <= set(p.name for p in combo) for g in good):
                continue
            if decide(world, product(list(combo), n), semantics=semantics).sufficient:
                good.append(tuple(p.name for p in combo))
    return sorted(tuple(sorted(g)) for g in good)


@pytest.mark.parametrize("semantics", ["strong", "almost-sure"])
@pytest.mark.parametrize("plan,goal,slip", [
    (["....", ".#..", "...."], ["3,2"], False),
    (["......", "..#...", "......"], ["5,0"], True),
    (["...", ".#.", "..."], ["2,2"], False),
])  # fmt: skip
def test_design_over_map_parts_is_brute_force(semantics, plan, goal, slip):
    doc = grid.parse_map("\n".join(plan), "m", goal=goal, starts="all", harmful_walls=True,
                         slip=slip, parts_range=2, sensor="colors:2")  # fmt: skip
    world = world_from_dict(doc)
    cat = read_catalogue(parts.catalogue(world.observations), world, "p")
    assert "camera" in {p.name for p in cat}
    d = design(world, cat, semantics=semantics)
    assert d.complete
    got = sorted(tuple(sorted(c.components)) for c in d.minimal)
    assert got == _brute_force(world, cat, semantics)
    if got:
        cheapest = min(sum(p.cost for p in cat if p.name in g) for g in got)
        assert d.cheapest.cost == cheapest and d.cheapest.optimal


def test_the_docs_three_commands_run(tmp_path):
    """docs/rosmap.md: from map_saver's files to the parts to buy."""
    text = (ROOT / "docs" / "rosmap.md").read_text()
    block = text.split("```sh\n", 1)[1].split("```", 1)[0]
    cmds = [c for c in block.splitlines() if c.startswith("jpsd ")]
    assert len(cmds) == 3
    for c in cmds:
        argv = c.split()[1:]
        argv = [str(ROOT / a) if a.startswith("instances/") else a for a in argv]
        argv = [str(tmp_path / a) if a.endswith((".json", ".yaml", ".svg")) and "/" not in a else a
                for a in argv]  # fmt: skip
        r = jpsd_cli(*argv)
        assert r.returncode == 0, (c, r.stderr)
    assert "Cheapest:" in r.stdout and "proved optimal" in r.stdout


def test_a_partition_on_a_map_is_drawn_on_the_map():
    from jpsd.report.render import sensor_dot

    doc = grid.parse_map("....\n.#..\n...C\n", "m", starts="all")
    world = world_from_dict(doc)
    ys = world.observations
    first = sum(1 << i for i, y in enumerate(ys) if "N" in y)
    cover = (first, ((1 << len(ys)) - 1) & ~first)
    src = sensor_dot(world, cover).source
    assert "engine" not in src or "neato" in src
    assert src.count("fillcolor") == 11 and "on the map" in src  # every free cell
    import re

    # c0_0 and c1_0 see a wall to the north, c0_1 does not: one reading, then the other
    got = dict(re.findall(r"(c\d+_\d+) \[label=(\d)", src))
    assert got["c0_0"] == got["c1_0"] != got["c0_1"]
