"""jpsd report: one self-contained page whose tables match the data behind them."""

from html.parser import HTMLParser
from pathlib import Path

import pytest
from helpers import REF, jpsd_cli

from jpsd.report.reporters import conflict_words
from jpsd.tasks.page import build_report
from jpsd.world.model import load_world

ROOT = Path(__file__).resolve().parent.parent


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.stack, self.rows, self.cells, self.external, self.svgs = [], [], None, [], 0
        self.in_covers = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag not in ("meta", "br", "img", "path", "polygon", "ellipse", "polyline", "text"):
            self.stack.append(tag)
        if tag == "svg":
            self.svgs += 1
        for key in ("src", "href"):
            v = a.get(key) or a.get(f"xlink:{key}")
            if v and not v.startswith("#"):
                self.external.append(v)
        if tag == "table" and a.get("id") == "covers":
            self.in_covers = True
        if self.in_covers and tag == "tr":
            self.cells = []
        if self.in_covers and tag == "td":
            self.cells.append("")

    def handle_endtag(self, tag):
        if tag in ("meta", "br", "img", "path", "polygon", "ellipse", "polyline", "text"):
            return
        assert self.stack and self.stack[-1] == tag, (tag, self.stack[-5:])
        self.stack.pop()
        if self.in_covers and tag == "tr" and self.cells:
            self.rows.append(self.cells)
        if tag == "table":
            self.in_covers = False

    def handle_data(self, data):
        if self.in_covers and self.cells is not None and self.cells:
            self.cells[-1] += data


@pytest.mark.parametrize(
    "path",
    [ROOT / "instances" / "motivating" / "harmful.json", REF / "door.json", REF / "privacy.json"],
    ids=lambda p: p.name,
)
def test_page_parses_is_self_contained_and_matches_its_data(path):
    w = load_world(path)
    page, data = build_report(w, limit=10)
    p = _Page()
    p.feed(page)
    p.close()
    assert p.stack == []  # every element closed
    assert p.external == []  # no image, style or script from elsewhere
    assert len(p.rows) == len(data["covers"])
    for row, cover in zip(p.rows, data["covers"], strict=True):
        ys = w.observations
        ks = [sum(1 << ys.index(y) for y in k) for k in cover["conflicts"]]
        words = conflict_words(ks, ys) if ks else "no distinction needed"
        assert row[1] == words
    from jpsd.report.render import dot_available

    if dot_available():
        assert p.svgs >= 1
    if not w.stipulations:
        assert "cheapest" in data and "Essential distinctions" in page


def test_report_cli_writes_the_page(tmp_path):
    out = tmp_path / "r.html"
    p = jpsd_cli("report", str(REF / "door.json"), "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert out.read_text().startswith("<!DOCTYPE html>")


def test_batch_report_writes_a_page_per_world_and_an_index(tmp_path):
    out = tmp_path / "o"
    p = jpsd_cli(
        "batch",
        str(REF / "door.json"),
        str(REF / "waiting.json"),
        "--out",
        str(out),
        "--report",
        "--quiet",
    )
    assert p.returncode == 0, p.stderr
    pages = sorted(f.name for f in out.glob("*.html") if f.name != "index.html")
    index = (out / "index.html").read_text()
    assert len(pages) == 2 and all(f'href="{name}"' in index for name in pages)


def test_report_takes_constraint_flags(tmp_path):
    out = tmp_path / "r.html"
    p = jpsd_cli("report", str(REF / "door.json"), "--partition", "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert "Under partition" in out.read_text()


def test_the_report_splits_its_time_limit_between_its_phases():
    """Issue 21: the same --time-limit went to each phase in turn (three times the limit)."""
    import time

    from jpsd.tasks.page import build_report
    from jpsd.world.examples import door

    t = time.monotonic()
    page, data = build_report(door(), time_limit=4)
    assert time.monotonic() - t < 4 + 2
    given = data["budget"]
    assert set(given) == {"covers", "distinctions", "cheapest"}
    assert sum(v["used"] for v in given.values()) <= 4 + 0.05
    assert all(v["used"] <= v["allowed"] + 0.5 for v in given.values())
    assert given["covers"]["allowed"] == pytest.approx(4 * 5 / 9, abs=0.1)
    assert "The time limit is shared by the phases: covers 5/9" in page
    _, data = build_report(door())
    assert data["budget"] == {}


def test_the_answer_comes_first_and_the_sensor_on_the_map():
    """Issue 51: the page opens with the cheapest sensor in one sentence, and on a map
    world the map coloured by it, before the world, the covers and the plan."""
    import re

    root = Path(__file__).resolve().parent.parent
    world = load_world(root / "instances" / "motivating" / "harmful.json")
    page, data = build_report(world)
    text = re.sub(r"<[^>]+>", " ", page.split("<body>", 1)[1])
    first = text.split("which sensors suffice", 1)[1].strip()
    k = data["cheapest"]["cost"]
    assert first.startswith(f"{k} readings suffice (proved optimal)")
    assert page.index('class="headline"') < page.index("<h2>The world</h2>")
    if "<svg" in page:  # Graphviz installed: the map coloured by the cheapest sensor
        assert page.index("That sensor on the map") < page.index("<h2>The world</h2>")


def test_the_large_world_page_reads_answer_plan_distinctions_then_folded_covers(monkeypatch):
    """Issue 51, the page past the all-sensors graph: the headline, the cheapest sensor's
    plan on the map, the distinctions over partitions, then the upper covers with all but
    the first few folded under a line that counts them, and why the list stopped."""
    import re

    from jpsd.report import sections
    from jpsd.runtime.run import Budget
    from jpsd.search.distinguish import partition_distinctions
    from jpsd.sensing.words import labels
    from jpsd.tasks import page as report_page

    monkeypatch.setattr(sections, "FOLD_COVERS", 2)
    root = Path(__file__).resolve().parent.parent
    world = load_world(root / "instances" / "motivating" / "harmful.json")
    page, data = report_page._oracle_page(world, "(a test)", Budget(None, False), 4)
    d = partition_distinctions(world, why_limit=0)
    assert data["essential"] == [labels(k, world.observations) for k in d.essential]
    order = ['class="headline"', "The cheapest sufficient sensor",
             "Distinctions over every sufficient partition", 'id="covers"']  # fmt: skip
    if "<svg" in page:
        order.insert(2, "Its plan on the map")
        order.append("<h2>The world</h2>")
    at = [page.index(k) for k in order]
    assert at == sorted(at), order
    n = len(data["covers"])
    assert n == 4 and not data["complete"] and data["stopped"] == "limit"
    assert "the first 4 shown (--limit); more may exist" in page
    shown = re.findall(r"<tr><td>(\d+)</td>", page.split('id="covers-more"')[0])
    assert shown == ["1", "2"]
    assert "<summary>2 more upper covers</summary>" in page


def test_no_sensor_suffices_on_a_map_shows_where_the_robot_is_doomed(tmp_path):
    """Issue 51: the one-sentence page of a map where a start is doomed opens with the
    sentence, then the map with the doomed cells marked; the CLI says why it exits 3
    when the list stops at --limit, not that time ran out."""
    from jpsd.world.importers import grid
    from jpsd.world.model import world_from_dict

    doc = grid.parse_map("......\n.#..#.\n......\n....C.\n", "g.txt", starts="all",
                         goal=["4,3"], slip=True)  # fmt: skip
    page, data = build_report(world_from_dict(doc))
    assert data["hopeless"] and page.index('class="headline"') < page.index("<pre>")
    if "<svg" in page:
        assert page.index("Where the robot is doomed") < page.index("<pre>")
        assert "starts are doomed" in page
    root = Path(__file__).resolve().parent.parent
    w = root / "instances" / "motivating" / "harmful.json"
    p = jpsd_cli("report", w, "-o", tmp_path / "r.html", "--limit", "2")
    assert p.returncode == 3
    assert "INCOMPLETE: the list of upper covers: the first 2 shown (--limit)" in p.stdout


def test_a_world_too_wide_to_draw_is_a_table_of_its_states_by_observation():
    """Issue 51: a world that is not a map and would draw as a hairline (a PRISM model's
    chain of states) is summarised: its states counted by what the robot observes."""
    from jpsd.report.sections import WORLD_PICTURE_VERTICES, _world_section
    from jpsd.world.model import world_from_dict

    n = WORLD_PICTURE_VERTICES  # a corridor: 2n vertices, past the bound
    obs = [f"s{i}" for i in range(n)]
    acts = [f"a{i}" for i in range(n)]
    edges = [{"from": f"s{i}", "to": f"a{i}", "labels": ["even" if i % 2 == 0 else "odd"]}
             for i in range(n)]  # fmt: skip
    edges += [{"from": f"a{i}", "to": f"s{min(i + 1, n - 1)}", "labels": ["go"]} for i in range(n)]
    world = world_from_dict({"name": "corridor", "observation_vertices": obs,
                             "action_vertices": acts, "edges": edges,
                             "initial": ["s0"], "goal": [f"s{n - 1}"]})  # fmt: skip
    section = _world_section(world)
    assert "<svg" not in section and 'id="states"' in section
    assert f"<td>even</td><td>{(n + 1) // 2}</td>" in section
    assert f"<td>odd</td><td>{n // 2}</td>" in section
