import json
import subprocess
import sys
from pathlib import Path

import pytest

from jpsd.errors import InputError
from jpsd.world.model import load_world, world_from_dict

BAD = Path(__file__).parent / "bad_worlds"
MANIFEST = json.loads((BAD / "MANIFEST.json").read_text())
COVER = Path(__file__).parent / "data" / "cover-x.json"


@pytest.mark.parametrize("name", sorted(MANIFEST))
def test_bad_world_is_rejected_naming_file_and_field(name):
    path = BAD / name
    with pytest.raises(InputError) as err:
        load_world(path)
    assert err.value.source == str(path)
    assert err.value.field == MANIFEST[name]


@pytest.mark.parametrize("name", sorted(MANIFEST))
def test_cli_bad_world_one_line_exit_2(name):
    p = subprocess.run(
        [sys.executable, "-m", "jpsd", "check", str(BAD / name), "--cover", str(COVER)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2
    assert p.stdout == ""
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert name in lines[0] and "Traceback" not in p.stderr


def test_observation_order_follows_list_else_sorted():
    doc = {
        "observation_vertices": ["p", "G"],
        "action_vertices": ["a"],
        "edges": [
            {"from": "p", "to": "a", "labels": ["z", "b"]},
            {"from": "a", "to": "G", "labels": ["go"]},
        ],
        "initial": ["p"],
        "goal": ["G"],
    }
    assert world_from_dict(doc).observations == ("b", "z")
    doc["observations"] = ["z", "b", "unused"]
    assert world_from_dict(doc).observations == ("z", "b", "unused")


def test_world_is_immutable_and_round_trips(tmp_path):
    w = load_world(Path(__file__).parent.parent / "instances" / "motivating" / "harmful.json")
    with pytest.raises(AttributeError):
        w.name = "x"
    again = world_from_dict(json.loads(json.dumps(w.to_dict())))
    assert again == w


def test_yaml_world(tmp_path):
    p = tmp_path / "w.yaml"
    p.write_text(
        "observation_vertices: [p, G]\naction_vertices: [a]\n"
        "edges:\n - {from: p, to: a, labels: [x]}\n - {from: a, to: G, labels: [go]}\n"
        "initial: [p]\ngoal: [G]\n"
    )
    assert load_world(p).observations == ("x",)


def test_seeded_grid_worlds_always_have_a_start_and_are_valid():
    """A small map whose random walls leave only the charger free is drawn again, so the
    generator's every world validates (4x2, seed 1990 came out '####' / '###C', with no
    start, before); a draw that was already valid comes out as before."""
    from jpsd.world.generators import grid_localisation

    doc = grid_localisation(3, seed=1990, width=4, height=2, n_starts=3)
    assert doc["initial"] and world_from_dict(doc).initial
    for seed in range(300):
        assert world_from_dict(grid_localisation(3, seed=seed, width=4, height=2)).initial
    with pytest.raises(ValueError, match="free cells"):
        grid_localisation(3, seed=0, width=2, height=1, n_stairs=2)
