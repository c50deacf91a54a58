"""The finest sensor first and the one choice of engine (jpsd.search.finest)."""

import json

import pytest

from jpsd.errors import InputError
from jpsd.search.finest import choose_engine, finest_first, upper_engine
from jpsd.world.constraints import Constraints
from jpsd.world.examples import door
from jpsd.world.generators import global_localisation
from jpsd.world.model import world_from_dict


def _with_stipulation(world):
    doc = world.to_dict()
    doc["stipulations"] = [f"not known({world.vertices[0]})"]
    return world_from_dict(json.loads(json.dumps(doc)))


def test_the_finest_sensor_is_checked_first_and_says_what_the_graph_would_cost():
    f = finest_first(door())
    assert f.sufficient and f.beliefs >= 1


def test_plain_upper_covers_take_the_engine_that_fits():
    """A small world's all-sensors graph fits: the local engine. A robot that may start
    anywhere on a 32-colour map: the oracle engine (its all-sensors graph would not)."""
    assert upper_engine(door()) == "local"
    big = world_from_dict(global_localisation(32, seed=0, width=7, height=6))
    assert upper_engine(big) == "oracle" == choose_engine(big, "auto", None, task="upper")


def test_anything_but_plain_upper_covers_stays_local():
    """Constraints, custom clauses, --all and stipulations need explicit sets."""
    big = world_from_dict(global_localisation(32, seed=0, width=7, height=6))
    assert upper_engine(big, constraints=Constraints(partition=True)) == "local"
    assert upper_engine(big, custom=("a clause",)) == "local"
    assert upper_engine(big, mode="all") == "local"
    assert upper_engine(_with_stipulation(door())) == "local"
    assert upper_engine(big, engine="local") == "local"


def test_the_oracle_engine_asked_for_where_it_cannot_list_is_refused():
    assert upper_engine(door(), engine="oracle") == "oracle"
    with pytest.raises(InputError, match="plain upper covers"):
        upper_engine(door(), engine="oracle", constraints=Constraints(partition=True))
    with pytest.raises(InputError, match="plain upper covers"):
        upper_engine(_with_stipulation(door()), engine="oracle")


def test_partition_questions_take_the_oracle_engine_and_stipulations_the_local_one():
    assert choose_engine(door(), "auto", None, task="coarsest") == "oracle"
    assert choose_engine(door(), "auto", None, task="optimize") == "oracle"
    assert choose_engine(_with_stipulation(door()), "auto", None, task="optimize") == "local"
    with pytest.raises(InputError):
        choose_engine(door(), "quantum", None, task="optimize")
