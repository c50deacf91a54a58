"""The quick answers in every front end (issue 33): from a user's commands, files out."""

import json
import math
from pathlib import Path

from helpers import REF, jpsd_cli

from jpsd.world.generators import global_localisation


def _hopeless(tmp_path):
    """12 colours, moves that may fail: no strong plan whatever the sensor."""
    p = tmp_path / "fail12.json"
    p.write_text(json.dumps(global_localisation(12, seed=0, width=5, height=5, fail=True)))
    return p


def test_render_plan_draws_the_cheapest_sensor_and_says_which(tmp_path):
    out = tmp_path / "p.dot"
    p = jpsd_cli("render", str(REF / "door.json"), "-o", str(out), "--what", "plan")
    assert p.returncode == 0, p.stderr
    assert "the cheapest sufficient sensor (2 readings): {a}  {b}" in p.stdout
    assert "plan for cover {a} {b}" in out.read_text()


def test_render_plan_where_nothing_suffices_says_so_at_once(tmp_path):
    out = tmp_path / "p.dot"
    p = jpsd_cli("render", str(_hopeless(tmp_path)), "-o", str(out), "--what", "plan", timeout=30)
    assert p.returncode == 0, p.stderr
    assert "no sensor suffices" in p.stdout and "does NOT suffice" in out.read_text()


def test_a_plan_too_large_to_read_is_written_as_dot_source(tmp_path, monkeypatch):
    from jpsd.report import render
    from jpsd.tasks.pictures import drawn
    from jpsd.world.model import load_world

    monkeypatch.setattr(render, "READABLE_NODES", 2)
    w = load_world(REF / "door.json")
    got, data, why = render.picture(
        w, "plan", "svg", cover=(1, 2), **drawn(w, "plan", cover=(1, 2))
    )
    assert got == "dot" and "past the 2 a picture shows readably" in why
    assert b"digraph" in data


def test_report_where_nothing_suffices_is_one_page_at_once(tmp_path):
    out = tmp_path / "r.html"
    p = jpsd_cli("report", str(_hopeless(tmp_path)), "-o", str(out), "--time-limit", "20")
    assert p.returncode == 0, p.stderr
    assert "no sensor suffices" in p.stdout
    assert "No sensor suffices: even the finest sensor" in out.read_text()


def test_batch_enumerate_where_nothing_suffices_answers_at_once(tmp_path):
    src = tmp_path / "w"
    src.mkdir()
    _hopeless(src)
    p = jpsd_cli("batch", str(src), "--out", str(tmp_path / "o"), "--quiet", timeout=60)
    assert p.returncode == 0, p.stderr
    (res,) = [json.loads(f.read_text()) for f in (tmp_path / "o").glob("*.json")]
    assert res["complete"] and res["count"] == 0 and res["upper_covers"] == 0
    assert res["answer"] == "no sensor suffices" and "finest sensor fails" in res["note"]
    assert "no sensor suffices" in (tmp_path / "o" / "summary.md").read_text()


def _two_rooms(tmp_path, *flags, sensor="colors:4"):
    """The newcomer's map (issue 33): two rooms and a corridor, 26 starts, 4 colours."""
    maps = Path(__file__).resolve().parents[1] / "instances" / "maps"
    out = tmp_path / "two-rooms.json"
    p = jpsd_cli("import", "grid", str(maps / "two-rooms.txt"), "--sensor", sensor,
                 *flags, "-o", str(out))  # fmt: skip
    assert p.returncode == 0, p.stderr
    return out


def test_render_plan_of_a_blind_robot_draws_the_plan_not_the_sensors_whole_graph(tmp_path):
    """A blind robot's own belief graph passes every bound (26 starts, any move sequence);
    its plan visits a few dozen beliefs: the picture is drawn from the plan's certificate."""
    out = tmp_path / "p.dot"
    p = jpsd_cli("render", str(_two_rooms(tmp_path)), "-o", str(out), "--what", "plan",
                 "--time-limit", "20", timeout=60)  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "the cheapest sufficient sensor (1 reading): {k0,k1,k2,k3}" in p.stdout
    assert "plan for cover {k0,k1,k2,k3}" in out.read_text()


def test_report_where_no_all_sensors_graph_fits_lists_the_upper_covers(tmp_path):
    out = tmp_path / "r.html"
    p = jpsd_cli("report", str(_two_rooms(tmp_path)), "-o", str(out), "--time-limit", "20",
                 timeout=60)  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "1 upper cover (oracle engine: the all-sensors belief graph is too large)" in p.stdout
    page = out.read_text()
    assert '<table id="covers">' in page and "no distinction needed" in page
    assert "The cheapest sufficient sensor" in page and "A witness plan" in page


def test_the_slipping_two_rooms_say_nothing_suffices_everywhere_at_once(tmp_path):
    world = str(_two_rooms(tmp_path, "--slip"))
    for cmd in (["enumerate"], ["report", "-o", str(tmp_path / "r.html")],
                ["render", "--what", "plan", "-o", str(tmp_path / "p.dot")]):  # fmt: skip
        p = jpsd_cli(*cmd, world, "--time-limit", "20", timeout=60)
        assert p.returncode == 0, (cmd, p.stderr)
        assert "no sensor suffices" in p.stdout, cmd


def test_a_report_section_that_did_not_fit_says_so(tmp_path, monkeypatch):
    """The cheapest-sensor section is never dropped silently: past its share of the time
    the page says it was not found, and what goes on (issue 33 finding 3)."""
    from jpsd.search import optimizer
    from jpsd.tasks import page as html
    from jpsd.world.model import load_world

    def out_of_time(world, **kw):  # what optimize returns when its share ran out
        return optimizer.OptimizeResult(world=world, minimize="outputs", method="oracle",
                                        seconds=0.0, proof="stopped: time limit")  # fmt: skip

    monkeypatch.setattr(optimizer, "optimize", out_of_time)
    page, data = html.build_report(load_world(REF / "door.json"), time_limit=30)
    assert data["cheapest"]["cost"] is None
    assert 'sensor</h2><p class="note">Not found: stopped: time limit' in page


def test_a_failure_trail_shows_the_slip_and_is_printed_whole_and_folded(tmp_path):
    """Issue 33 finding 6: on the slipping two rooms the trail names the move a person
    would try and where a slip may take it (not a move into a wall), and enumerate and
    optimize print the whole trail, folded to a few lines where it is long, not its last
    step alone. (Most starts there are doomed: the trail is the worst case's walk from one,
    five steps on the two rooms, eleven on the room map.)"""
    world = str(_two_rooms(tmp_path, "--slip"))
    p = jpsd_cli("check", world, "--cover", "finest")
    assert p.returncode == 1
    acts = [ln for ln in p.stdout.splitlines() if "no action forces the goal" in ln]
    assert acts and all("the nearest to it" in ln for ln in acts)
    assert any("may end anywhere in" in ln for ln in acts)  # the slip, shown
    for cmd in ("enumerate", "optimize"):
        out = jpsd_cli(cmd, world).stdout.splitlines()
        at = next(i for i, ln in enumerate(out) if "even the finest sensor fails" in ln)
        trail = out[at + 1 :]
        assert 3 <= len(trail) <= 8 and all(ln.startswith("  ") for ln in trail), cmd
        assert [ln.strip() for ln in trail[1:]] == [ln.strip() for ln in acts] + [
            trail[-1].strip()
        ] and trail[-1].strip().endswith("never forcing the goal")
    rooms = tmp_path / "rooms.json"
    maps = Path(__file__).resolve().parents[1] / "instances" / "maps"
    p = jpsd_cli("import", "grid", maps / "rooms.map", "--goal", "11,15", "--starts", "all",
                 "--slip", "-o", rooms)  # fmt: skip
    assert p.returncode == 0, p.stderr
    for cmd in ("enumerate", "optimize"):
        out = jpsd_cli(cmd, rooms).stdout.splitlines()
        at = next(i for i, ln in enumerate(out) if "even the finest sensor fails" in ln)
        trail = out[at + 1 :]
        assert 3 <= len(trail) <= 8 and all(ln.startswith("  ") for ln in trail), cmd
        assert "more steps" in trail[2] and trail[-1].strip().endswith("never forcing the goal")


def test_batch_where_no_all_sensors_graph_fits_takes_the_oracle_engine(tmp_path):
    """As enumerate's auto: the two rooms' all-sensors graph is too large, a blind robot
    suffices; batch lists that one upper cover and counts every cover of the 4 colours
    (it recorded a time-out while building the graph)."""
    src = tmp_path / "w"
    src.mkdir()
    _two_rooms(src)
    p = jpsd_cli("batch", str(src), "--out", str(tmp_path / "o"), "--quiet", "--time-limit",
                 "20", "--render", timeout=60)  # fmt: skip
    assert p.returncode == 0, p.stderr
    (res,) = [json.loads(f.read_text()) for f in (tmp_path / "o").glob("*.json")]
    assert res["status"] == "ok" and res["complete"] and res["upper_covers"] == 1
    assert res["conflicts"] == [[]] and res["first_plan"]
    # families of non-empty subsets of 4 colours whose union is all 4 (inclusion-exclusion)
    assert res["count"] == sum((-1) ** k * math.comb(4, k) * 2 ** (2 ** (4 - k) - 1)
                               for k in range(5))  # fmt: skip
    assert "plan" in res["pictures"]


def test_an_open_list_on_the_oracle_engine_names_what_answers(tmp_path):
    """Stopped by its limit, the oracle engine's upper covers say which commands answer at
    this size (issue 33: one line that names what would answer)."""
    world = str(_two_rooms(tmp_path, "--harmful-walls", sensor="walls"))
    p = jpsd_cli("enumerate", world, "--engine", "oracle", "--time-limit", "1", timeout=60)
    assert p.returncode == 3
    assert "the list is not complete: jpsd optimize" in p.stdout.splitlines()[-1]


#: a sensor of 330 readings (36 conflicts, each the colour numbers it holds) that the
#: adversary's search proves sufficient only after 113 000 beliefs (seconds)
NOISY32 = [
    "5 6 13 14",
    "6 8 13 14",
    "0 1 5 13 14 20",
    "1 4 5 13 14 20",
    "0 1 5 13 14 21",
    "1 4 5 13 14 21",
    "1 5 6 14 17 21",
    "5 6 14 23",
    "6 8 14 23",
    "0 1 6 14 19 20 23",
    "0 1 3 5 13 14 25",
    "0 6 14 19 23 25",
    "6 8 13 17 25 27",
    "1 5 6 17 21 25 27",
    "5 6 17 23 25 27",
    "6 8 17 23 25 27",
    "0 1 5 6 8 9 11 13 15 17 19 20 21 23 27 28 30",
    "0 5 6 9 11 13 17 21 25 27 28 30",
    "0 1 6 9 11 13 15 17 19 20 21 23 25 27 28 30",
    "0 2 3 5 7 9 10 12 13 14 16 17 18 21 22 24 25 27 28 29 31",
    "0 1 3 4 13 14 15 16 17 19 20 21 22 25 28 30 31",
    "0 1 3 6 7 9 11 13 14 16 17 18 19 20 21 22 24 27 28 30 31",
    "0 1 3 6 9 11 13 14 16 17 19 21 22 25 27 28 30 31",
    "0 1 3 6 11 13 17 19 20 21 22 23 25 27 28 30 31",
    "0 3 5 7 9 13 14 16 17 18 21 22 24 25 27 28 30 31",
    "1 3 5 7 9 13 14 16 17 18 21 22 24 25 27 28 30 31",
    "0 1 3 6 7 11 13 17 19 21 22 24 25 27 28 30 31",
    "0 1 3 5 7 11 13 17 19 20 21 22 24 25 27 28 30 31",
    "1 3 5 7 13 14 17 19 20 21 22 24 25 27 28 30 31",
    "0 1 2 3 4 6 7 8 9 11 14 15 16 17 18 19 20 21 22 24 25 27 28 30 31",
    "0 1 2 3 4 6 7 9 10 11 12 13 14 15 16 17 18 20 21 22 23 24 25 26 27 29 30 31",
    "1 2 3 4 6 7 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 29 30 31",
    "1 2 3 5 7 10 12 13 14 17 21 22 24 27 28 29 30 31",
    "0 2 3 5 7 10 12 13 14 17 19 21 22 24 27 28 29 30 31",
    "1 2 3 7 9 10 12 13 14 16 17 18 19 21 22 24 25 27 28 29 30 31",
    "1 2 3 4 5 7 9 10 12 13 14 15 16 17 18 19 22 24 25 26 27 28 29 30 31",
]


def test_check_holds_its_time_limit(tmp_path):
    """Issue 33 finding 4: check takes --time-limit, and past it stops cleanly (exit 3,
    the JSON marked undecided) instead of running on."""
    from jpsd.sensing.families import maximal_sets
    from jpsd.world.model import world_from_dict

    doc = global_localisation(32, seed=0, width=7, height=6)
    ys = list(world_from_dict(doc).observations)
    conflicts = [sum(1 << int(i) for i in k.split()) for k in NOISY32]
    cover = [[ys[i] for i in range(32) if m >> i & 1] for m in maximal_sets(conflicts, 2**32 - 1)]
    (tmp_path / "w.json").write_text(json.dumps(doc))
    (tmp_path / "c.json").write_text(json.dumps(cover))
    p = jpsd_cli("check", str(tmp_path / "w.json"), "--cover", str(tmp_path / "c.json"),
                 "--time-limit", "0.3", "--format", "json", timeout=60)  # fmt: skip
    assert p.returncode == 3, p.stderr
    out = json.loads(p.stdout)
    assert out["sufficient"] is None and out["stopped_by"] == "time limit"


def test_a_report_with_no_upper_cover_yet_says_what_answers(tmp_path):
    """The oracle page's covers table is never a bare header: with the list still open it
    says so and names what answers at that size."""
    from jpsd.tasks import page as html
    from jpsd.world.model import world_from_dict

    world = world_from_dict(global_localisation(32, seed=0, width=7, height=6))
    page, data = html.build_report(world, time_limit=1)  # 32 colours: the first takes 2 s
    assert data["all_sensors"] and not data["complete"] and data["covers"] == []
    assert "None yet: the list was still open" in page and "--partition" in page
