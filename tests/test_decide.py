"""jpsd.decide / jpsd.check(world, ...): the Python front door, against the solver-free
checker on the sensor's whole graph (strong) and the fixpoint (probability one)."""

import pytest
from helpers import random_worlds
from hypothesis import given, settings

import jpsd
from jpsd.errors import InputError
from jpsd.sensing.almostsure import check_almost_sure
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import check
from jpsd.sensing.covers import set_partitions
from jpsd.world.examples import door


@settings(max_examples=60, deadline=None)
@given(random_worlds(labels=(2, 4)))
def test_decide_is_the_whole_graph_answer_under_both_semantics(world):
    for cover in set_partitions(len(world.observations)):
        g = BeliefGraph(world, cover=cover)
        strong = jpsd.decide(world, cover)
        assert strong.sufficient == check(g, cover).sufficient
        sure = jpsd.check(world, cover, semantics="almost-sure")
        assert sure.sufficient == check_almost_sure(g, cover).sufficient
        for d in (strong, sure):
            assert (d.plan is not None) or d.reason  # a certificate either way
            assert "\n" not in repr(d) and repr(d).startswith("Decision(")


def test_a_graph_still_goes_to_the_checker():
    w = door()
    res = jpsd.check(jpsd.BeliefGraph(w), (0b01, 0b10))
    assert type(res).__name__ == "CheckResult" and res.sufficient


@pytest.mark.parametrize(
    "sensor,words",
    [([["a"], ["zz"]], "no observation 'zz'"), ([["a"]], "do not cover observation 'b'")],
)
def test_a_bad_sensor_is_one_clear_error(sensor, words):
    with pytest.raises(InputError, match=words):
        jpsd.decide(door(), sensor)


def test_the_notebook_view_names_the_verdict():
    html = jpsd.decide(door(), "blind")._repr_html_()
    assert "does not suffice" in html and "<pre>" in html


def test_a_map_plan_reads_as_moves_and_counts():
    """Issue 51: on a map, the answer names moves and counts, not 154-cell sets, and
    cells come in natural order."""
    from jpsd.world.importers import grid

    root = __import__("pathlib").Path(__file__).resolve().parent.parent
    doc = grid.read(root / "instances/maps/rooms.map", goal=["11,15"], starts="all")
    world = jpsd.world_from_dict(doc)
    d = jpsd.decide(world, "blind")
    moves = d.plan.moves()
    assert moves.startswith("from any of 154 starts: N 4 times, then W 5 times") and "goal" in moves
    head = d.plan.lines()[0]
    assert head.startswith("{c0_0,c0_1,c0_2,c0_3,…: 154 in all}")
    import re

    sets = [m for line in d.plan.lines() for m in re.findall(r"\{([^}]*)\}", line)]
    cells = [m for m in sets if re.match(r"[ct]\d", m)]  # vertex sets, not the readings'
    assert cells and all(len(m.split(",")) <= 8 or m.endswith("in all") for m in cells)
    assert len(d.plan.to_json()["initial"].split(",")) == 154  # JSON keeps the full sets


def test_results_print_as_one_line():
    """Issue 51: print(world) and the results are one line each, not kilobytes or
    <object at 0x...>."""
    w = door()
    run = jpsd.enumerate(w)
    covers = list(run)
    for obj, start in ((w, "World('door': 4 observation vertices"),
                       (jpsd.optimize(w), "OptimizeResult(readings = 2, proved optimal"),
                       (run, "Enumeration(complete)"),
                       (covers[0], "CoverResult(must tell apart: {a,b})")):  # fmt: skip
        text = repr(obj)
        assert text.startswith(start) and "\n" not in text and "0x" not in text, text
