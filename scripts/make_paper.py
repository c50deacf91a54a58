"""Write the paper's scenarios as world files in instances/paper/.

    python scripts/make_paper.py

The paper's figures are not in its text, so each world is reconstructed from
the prose; every assumption is written into the world's description.
"""

from __future__ import annotations

import json
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "instances" / "paper"


def office() -> dict:
    """Section 4.4: start at 1 or 2, forward one or two steps, turns at 5 and corner 6."""
    # observation vertices are poses; each emits its own observation (11 in all)
    moves = {
        "e1": {"F1": "e2", "F2": "e3"},
        "e2": {"F1": "e3", "F2": "e4"},
        "e3": {"F1": "e4", "F2": "e5"},
        "e4": {"F1": "e5"},  # two steps would hit office B's wall
        "e5": {"L": "n5"},  # forward: the stairs; right: office C's wall
        "n5": {"F1": "n7", "F2": "n6"},
        "n7": {"F1": "n6"},
        "n6": {"L": "w6"},  # corner 6: right is office D's wall
        "w6": {"F1": "w8", "F2": "C"},
        "w8": {"F1": "C"},
        "C": {"F1": "C"},  # the charging station
    }
    obs_v = list(moves)
    act_v = [f"t_{v}" for v in obs_v]
    edges = []
    for v, acts in moves.items():
        edges.append({"from": v, "to": f"t_{v}", "labels": [f"at_{v}"]})
        for a, t in acts.items():
            edges.append({"from": f"t_{v}", "to": t, "labels": [a]})
    return {
        "name": "office",
        "description": (
            "Reconstruction of the office world of Zhang & Shell Sec. 4.4 (figure not in "
            "the text). Poses: heading east at 1..5 (e1..e5), north at 5, 7 and corner 6 "
            "(n5, n7, n6), west at 6 and 8 (w6, w8), and the charger C: 11 observation "
            "vertices and 11 action vertices = 22 states, one observation per pose = 11 "
            "observations, as the text says. Actions: F1/F2 (one or two steps forward), "
            "L (turn left) only at 5 and at corner 6. A move that would bump an office "
            "wall (A-D) or reach the stairs (east of 5) is simply absent, so a plan may "
            "never risk it. Assumed, not from the text: the exact corridor shape, where "
            "the walls and stairs block, that turns are left turns."
        ),
        "observation_vertices": obs_v,
        "action_vertices": act_v,
        "edges": edges,
        "initial": ["e1", "e2"],
        "goal": ["C"],
    }


def vor_track() -> dict:
    """Section 5.2: six segments on a cycle, o shared by s5 and s6, start s1 or s3, goal s5."""
    seen = {1: ["o1"], 2: ["o2"], 3: ["o3"], 4: ["o4"], 5: ["o5", "o"], 6: ["o6", "o"]}
    obs_v = [f"s{i}" for i in range(1, 7)]
    act_v = [f"m{i}" for i in range(1, 7)]
    edges = []
    for i in range(1, 7):
        edges.append({"from": f"s{i}", "to": f"m{i}", "labels": seen[i]})
        edges.append({"from": f"m{i}", "to": f"s{i % 6 + 1}", "labels": ["forward"]})
        edges.append({"from": f"m{i}", "to": f"s{(i - 2) % 6 + 1}", "labels": ["backward"]})
    circle = ["o1", "o2", "o3", "o4", "o5", "o", "o6"]
    return {
        "name": "vor-track",
        "description": (
            "Reconstruction of the cyclic VOR track of Zhang & Shell Sec. 5.2 (figure not "
            "in the text). Segments s1..s6 on a cycle; s_i shows o_i (i<=4), s5 shows o5 or "
            "o, s6 shows o6 or o (o is the kink both share). Y = {o, o1..o6} with the "
            "circular neighbor relation of the angles o1-o2-o3-o4-o5-o-o6-o1. Start s1 or "
            "s3, goal s5. Assumed, not from the text: forward moves one segment on, "
            "backward one segment back (the text's 'different speeds' are not described)."
        ),
        "observation_vertices": obs_v,
        "action_vertices": act_v,
        "edges": edges,
        "initial": ["s1", "s3"],
        "goal": ["s5"],
        "observations": ["o", "o1", "o2", "o3", "o4", "o5", "o6"],
        "neighbors": [[circle[i], circle[(i + 1) % 7]] for i in range(7)],
    }


def privacy_hotel() -> dict:
    """Section 6: a delivery robot must never know which guest room it is in."""
    return {
        "name": "privacy-hotel",
        "description": (
            "A room-service robot is sent into guest room A or B (it cannot choose which) "
            "and must reach the service exit G, but must never know which room it is in "
            "(stipulations: not known(A), not known(B)). In A it hears 'music'; in B "
            "'music' or 'tv'. Each room has a left door to corridor x1 and a right door to "
            "corridor x2, and from either corridor 'exit' reaches G. The robot must not "
            "know which corridor it is in either (not known(x1), not known(x2)), so that "
            "its log never tells which door a guest's room has. A sensor that separates "
            "music from tv lets it know it is in B, and any single door reveals the "
            "corridor: the plan must take the action set {left, right} (either door, "
            "whichever the world picks). Invented for jpsd to exercise Section 6; not a "
            "figure from the paper."
        ),
        "observation_vertices": ["h", "A", "B", "x1", "x2", "G"],
        "action_vertices": ["th", "tA", "tB", "tx1", "tx2"],
        "edges": [
            {"from": "h", "to": "th", "labels": ["hall"]},
            {"from": "th", "to": "A", "labels": ["enter"]},
            {"from": "th", "to": "B", "labels": ["enter"]},
            {"from": "A", "to": "tA", "labels": ["music"]},
            {"from": "B", "to": "tB", "labels": ["music", "tv"]},
            {"from": "tA", "to": "x1", "labels": ["left"]},
            {"from": "tA", "to": "x2", "labels": ["right"]},
            {"from": "tB", "to": "x1", "labels": ["left"]},
            {"from": "tB", "to": "x2", "labels": ["right"]},
            {"from": "x1", "to": "tx1", "labels": ["corridor"]},
            {"from": "x2", "to": "tx2", "labels": ["corridor"]},
            {"from": "tx1", "to": "G", "labels": ["exit"]},
            {"from": "tx2", "to": "G", "labels": ["exit"]},
        ],
        "initial": ["h"],
        "goal": ["G"],
        "stipulations": [
            "not known(A, tA)",
            "not known(B, tB)",
            "not known(x1, tx1)",
            "not known(x2, tx2)",
        ],
    }


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for fn, name in (
        (office, "office"),
        (vor_track, "vor-track"),
        (privacy_hotel, "privacy-hotel"),
    ):
        (OUT / f"{name}.json").write_text(json.dumps(fn(), indent=1) + "\n")


if __name__ == "__main__":
    main()
