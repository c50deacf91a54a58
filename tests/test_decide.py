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
