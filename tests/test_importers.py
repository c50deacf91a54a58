"""The importers: every form of the .POMDP grammar, MovingAI and ASCII maps, the p-graphs
they build (checked by the solver-free checker), and one-line errors with file and line."""

from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.errors import InputError
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import check
from jpsd.world.importers import REGISTRY, grid, importer, pomdp
from jpsd.world.model import world_from_dict

TIGER = """# the tiger problem, every form
discount: 0.95
values: reward
states: tiger-left tiger-right
actions: listen open-left open-right
observations: tiger-left tiger-right
start:
0.5
0.5
T:listen
identity
T:open-left uniform
T: open-right : * uniform
O:listen
0.85 0.15
0.15 0.85
O: open-left uniform
O: open-right : tiger-left : tiger-left 0.5
O: open-right : tiger-left : tiger-right 0.5
O: open-right : tiger-right
0.5 0.5
R:listen : * : * : * -1
R:open-left : tiger-left : * : * -100
R:open-left : tiger-right : * : * 10
R:open-right : tiger-left : * : * 10
R:open-right : tiger-right : * : * -100
"""


def parse(text: str):
    return pomdp.parse(text, "t.POMDP")


def error(text: str) -> str:
    with pytest.raises(InputError) as exc:
        parse(text)
    return str(exc.value)


HEAD = "states: 3\nactions: a b\nobservations: x y\n"


def test_registry_names_a_module_per_format():
    assert set(REGISTRY) == {"pomdp", "grid", "prism", "drn", "rosmap"}
    assert importer("pomdp") is pomdp and importer("grid") is grid


def test_tiger_every_form():
    p = parse(TIGER)
    assert p.states == ["tiger-left", "tiger-right"] and p.discount == 0.95
    assert p.start == [0.5, 0.5]
    listen, left, right = range(3)
    assert p.T[listen] == [[1.0, 0.0], [0.0, 1.0]]
    assert p.T[left] == p.T[right] == [[0.5, 0.5], [0.5, 0.5]]
    assert p.O[listen] == [[0.85, 0.15], [0.15, 0.85]]
    assert p.O[right] == [[0.5, 0.5], [0.5, 0.5]]
    assert (left, 1, None, None, 10.0) in p.rewards


def test_counts_name_elements_with_a_letter_and_numbers_index_them():
    p = parse(HEAD + "T: * identity\nO: * uniform\nT: 1 : 0 : 2 1\nT: b : 0 : 0 0")
    assert p.states == ["s0", "s1", "s2"] and p.actions == ["a", "b"]
    assert p.T[1][0] == [0.0, 0.0, 1.0]
    assert p.T[0][0] == [1.0, 0.0, 0.0]


def test_later_lines_override_earlier_ones_and_wildcards_fill_every_slot():
    p = parse(HEAD + "T: * : * : * 0\nT: * : * : 0 1\nT: a : 2 uniform\nO: * : * : x 1")
    assert p.T[1][1] == [1.0, 0.0, 0.0]
    assert p.T[0][2] == pytest.approx([1 / 3] * 3)
    assert all(p.O[a][s] == [1.0, 0.0] for a in range(2) for s in range(3))


@pytest.mark.parametrize(
    "start, expect",
    [
        ("start: uniform", [1 / 3] * 3),
        ("start: s1", [0, 1, 0]),
        ("start: 2", [0, 0, 1]),
        ("start:\n0.2\n0.3 0.5", [0.2, 0.3, 0.5]),
        ("start include: s0 2", [0.5, 0, 0.5]),
        ("start exclude: s0", [0, 0.5, 0.5]),
        ("", [1 / 3] * 3),
        ("start: 0.333334 0.333334 0.333334", [0.333334] * 3),  # sums to 1.000002
    ],
)
def test_start_forms(start, expect):
    p = parse(HEAD + start + "\nT: * identity\nO: * uniform\n")
    assert p.start == pytest.approx(expect)


def test_comments_line_breaks_and_exponents_are_free():
    p = parse("states: 2 # two\nactions:\na\nobservations: x\nT:a:0:1 1e0 T : a : 1 : 1 "
              "10E-1\nO:a\n1\n1.\n")  # fmt: skip
    assert p.T[0] == [[0.0, 1.0], [0.0, 1.0]] and p.O[0] == [[1.0], [1.0]]


def test_a_state_without_t_rows_is_accepted():
    p = parse(HEAD + "T: a : 0 : 1 1\nT: * : 1 : 1 1\nO: * uniform\n")
    assert (1, 0) not in p.t_line and (0, 2) not in p.t_line


@pytest.mark.parametrize(
    "text, where, what",
    [
        (HEAD + "T: a : 0\n0.5 0.5\nO: * uniform", "line 4", "needs 3 numbers, not 2"),
        (HEAD + "T: a : 0\n0.5 0.5 0 0\nO: * uniform", "line 5", "needs 3 numbers, not 4"),
        (HEAD + "T: a : 0\n0.5 0.4 0\nO: * uniform", "line 4", "sums to 0.9"),
        (HEAD + "T: c : 0 : 0 1", "line 4", "unknown action, found 'c'"),
        (HEAD + "T: a : 7 : 0 1", "line 4", "state number from 0 to 2"),
        ("T: a : 0 : 0 1", "line 1", "'states:' must come before 'T:'"),
        (HEAD + "start: 0.5 0.4 0", "line 4", "start: sums to 0.9"),
        # rows that sum to 1 with numbers no probability can be (issue 33)
        (HEAD + "T: a : 0\n2.0 -1.0 0.0\nO: * uniform", "line 4", "the probability 2"),
        (HEAD + "T: * identity\nO: a : 0\n1.1 -0.1\nO: b uniform", "line 5", "probability 1.1"),
        (HEAD + "start: 1.5 -0.5 0", "line 4", "start: has the probability 1.5"),
        (HEAD + "T: a identity\nfoo", "line 5", "expected the next statement after identity"),
        (HEAD + "T: a : 0 : 0 1 $", "line 4", "unexpected character '$'"),
        ("states: a a\n", "line 1", "states named twice"),
        (HEAD + "O: a identity", "line 4", "identity needs as many columns as states"),
        ("discount 0.9", "line 1", "expected a statement"),
    ],
)
def test_errors_name_the_file_line_and_token(text, where, what):
    msg = error(text)
    assert msg.startswith(f"t.POMDP: field '{where}'"), msg
    assert what in msg, msg


# -- round trips -------------------------------------------------------------------------
@st.composite
def pomdps(draw):
    ns, na, no = draw(st.integers(1, 4)), draw(st.integers(1, 3)), draw(st.integers(1, 3))
    named = draw(st.booleans())

    def dist(n):
        w = draw(st.lists(st.integers(0, 4), min_size=n, max_size=n).filter(any))
        return [Fraction(x, sum(w)) for x in w]

    T = [[dist(ns) for _ in range(ns)] for _ in range(na)]
    O = [[dist(no) for _ in range(ns)] for _ in range(na)]  # noqa: E741
    start = dist(ns)
    forms = draw(st.lists(st.sampled_from(["entry", "row", "matrix"]), min_size=2, max_size=2))
    return ns, na, no, named, T, O, start, forms


def _write(ns, na, no, named, T, O, start, forms) -> str:  # noqa: E741
    S = [f"st{i}" for i in range(ns)] if named else [str(i) for i in range(ns)]
    A = [f"ac{i}" for i in range(na)] if named else [str(i) for i in range(na)]
    Z = [f"ob{i}" for i in range(no)] if named else [str(i) for i in range(no)]

    def num(f):
        return repr(float(f))

    out = [
        f"states: {' '.join(S) if named else ns}",
        f"actions: {' '.join(A) if named else na}",
        f"observations: {' '.join(Z) if named else no}",
        "start: " + "\n".join(num(f) for f in start),
    ]
    for key, table, cols, form in (("T", T, S, forms[0]), ("O", O, Z, forms[1])):
        for a in range(na):
            if form == "matrix":
                out.append(f"{key}: {A[a]}")
                out += [" ".join(num(f) for f in row) for row in table[a]]
                continue
            for s in range(ns):
                if form == "row":
                    out.append(f"{key}: {A[a]} : {S[s]}\n" + " ".join(num(f) for f in table[a][s]))
                else:
                    out += [f"{key} : {A[a]} : {S[s]} : {cols[c]} {num(f)}"
                            for c, f in enumerate(table[a][s])]  # fmt: skip
    return "\n".join(out) + "\n"


@settings(max_examples=60)
@given(pomdps())
def test_round_trip_write_then_read(m):
    ns, na, no, named, T, O, start, forms = m  # noqa: E741
    p = parse(_write(*m))
    assert len(p.states) == ns and len(p.actions) == na and len(p.observations) == no
    assert p.start == pytest.approx([float(f) for f in start])
    for a in range(na):
        for s in range(ns):
            assert p.T[a][s] == pytest.approx([float(f) for f in T[a][s]])
            assert p.O[a][s] == pytest.approx([float(f) for f in O[a][s]])


@settings(max_examples=40)
@given(pomdps(), st.sampled_from([0.0, 0.2, 0.5]), st.booleans())
def test_every_import_is_a_valid_world_with_the_pomdps_support(m, threshold, act_first):
    ns, na, no, named, T, O, start, forms = m  # noqa: E741
    p = parse(_write(*m))
    doc = pomdp.to_world(p, goal=[p.states[-1]], threshold=threshold, act_first=act_first)
    w = world_from_dict(doc)
    assert w.initial
    assert bool(w.goal) != ("No goal can be reached" in doc["description"])
    # each action edge out of a non-goal state is a transition above the threshold, or
    # the row's most likely one
    for e in doc["edges"]:
        src = e["from"]
        if not src.endswith("/act") or src == f"{p.states[-1]}/act":
            continue
        s = p.states.index(src[: -len("/act")])
        t = p.states.index(e["to"].split("|")[0])
        for lab in e["labels"]:
            row = T[p.actions.index(lab)][s]
            assert row[t] > threshold or row[t] == max(row)


# -- the p-graph -------------------------------------------------------------------------
def _sufficient(doc, cover) -> bool:
    w = world_from_dict(doc)
    ys = w.observations
    masks = [sum(1 << ys.index(y) for y in g) for g in cover]
    return check(BeliefGraph(w, cover=masks), masks).sufficient


def test_tiger_needs_a_listener_only_when_listening_is_reliable():
    p = parse(TIGER)
    noisy = pomdp.to_world(p, goal_reward=True, threshold=0.0)
    reliable = pomdp.to_world(p, goal_reward=True, threshold=0.2)
    both = [["tiger-left"], ["tiger-right"]]
    assert not _sufficient(noisy, both)
    assert _sufficient(reliable, both)
    assert not _sufficient(reliable, [["tiger-left", "tiger-right"]])
    assert reliable["goal"] == ["GOAL"]
    # the observation after listening differs from the one after opening: split vertices
    assert "tiger-left|after-listen" in reliable["observation_vertices"]
    assert "tiger-left|start" in reliable["initial"]


def test_goal_states_absorb_and_the_description_says_every_choice():
    text = HEAD + "start: s0\nT: * : * uniform\nO: * : * : x 0.95\nO: * : * : y 0.05\n"
    text += "R: * : * : s2 : * 5\n"
    doc = pomdp.to_world(parse(text), goal_reward=True, threshold=0.1)
    goal_edges = [e for e in doc["edges"] if e["from"] == "s2/act"]
    assert goal_edges == [{"from": "s2/act", "to": "s2", "labels": ["a", "b"]}]
    d = doc["description"]
    for words in ("above 0.1", "absorbing", "were cut", "before its first action"):
        assert words in d
    assert doc["observations"] == ["x"]  # y is never above the threshold


def test_dead_states_rows_below_the_threshold_and_act_first():
    text = HEAD + "T: * : * : s1 0.5\nT: * : * : s2 0.5\nO: * uniform\n"
    text += "start: s0\n"
    doc = pomdp.to_world(parse(text), goal=["s2"], dead=["s1"], threshold=0.6, act_first=True)
    assert doc["initial"] == ["s0/act"]
    assert not [e for e in doc["edges"] if e["from"] == "s1"]  # a dead end
    assert "rows with no entry above it keep their most likely entries" in doc["description"]
    assert "acts first" in doc["description"]


@pytest.mark.parametrize(
    "opts, what",
    [
        ({}, "name a goal"),
        ({"goal": ["nowhere"]}, "unknown state 'nowhere'"),
        ({"goal_action": ["listen"]}, "expected ACTION:STATE"),
        ({"goal_action": ["jump:tiger-left"]}, "unknown action 'jump'"),
        ({"goal": ["tiger-left"], "threshold": 1.5}, "must be in [0, 1)"),
    ],
)
def test_goal_options_are_checked(opts, what):
    with pytest.raises(InputError, match=None) as exc:
        pomdp.to_world(parse(TIGER), **opts)
    assert what in str(exc.value)


# -- grid maps ---------------------------------------------------------------------------
MOVINGAI = "type octile\nheight 3\nwidth 4\nmap\n.G..\n.@T.\n....\n"


def test_movingai_map_walls_sensor():
    doc = grid.parse_map(MOVINGAI, "m.map", goal=["3,0"], sensor="walls")
    w = world_from_dict(doc)
    cells = {v for v in doc["observation_vertices"]}
    assert "c1_1" not in cells and "c2_1" not in cells and len(cells) == 10
    label = {e["from"]: e["labels"][0] for e in doc["edges"] if e["from"] in cells}
    assert label["c0_0"] == "NW" and label["c1_0"] == "NS" and label["c0_1"] == "EW"
    assert label["c1_2"] == "NS" and label["c3_1"] == "EW"
    assert set(w.initial) == cells - {"c3_0"} and list(w.goal) == ["c3_0"]


def test_walls_move_bumps_and_slip_slides():
    doc = grid.parse_map("....", "a.txt", goal=["3,0"], starts=["0,0"], slip=True)
    out = {(e["to"], e["labels"][0]) for e in doc["edges"] if e["from"] == "t0_0"}
    assert out == {("c1_0", "E"), ("c2_0", "E"), ("c0_0", "W"), ("c0_0", "N"), ("c0_0", "S")}
    assert "slide" in doc["description"] and "stays put" in doc["description"]


def test_ascii_map_marks_starts_goal_and_stairs():
    doc = grid.parse_map("1.C\n.S.", "a.txt", harmful_walls=True)
    assert doc["initial"] == ["c0_0"] and doc["goal"] == ["c2_0"]
    assert "crash" in doc["observation_vertices"]


def test_colours_are_seeded_and_label_files_are_read(tmp_path):
    a = grid.parse_map("...\n...", "a.txt", goal=["0,0"], sensor="colors:3", seed=4)
    b = grid.parse_map("...\n...", "a.txt", goal=["0,0"], sensor="colors:3", seed=4)
    assert a == b and set(world_from_dict(a).observations) <= {"k0", "k1", "k2"}
    f = tmp_path / "labels.json"
    f.write_text(json.dumps([["red", "red", "blue"], ["red", "blue", "blue"]]))
    doc = grid.parse_map("...\n...", "a.txt", goal=["0,0"], sensor=str(f))
    assert world_from_dict(doc).observations == ("blue", "red")
    f.write_text(json.dumps({"0,0": "red"}))
    with pytest.raises(InputError, match="no label for this free cell"):
        grid.parse_map("...\n...", "a.txt", goal=["0,0"], sensor=str(f))


@pytest.mark.parametrize(
    "text, opts, what",
    [
        ("type octile\nheight 2\nwidth 2\nmap\n..\n.", {"goal": ["0,0"]}, "row has 1 cells"),
        ("type octile\nheight 3\nwidth 1\nmap\n.\n.", {"goal": ["0,0"]}, "expected 3 rows"),
        ("type octile\nheight 1\nwidth 1\nmap\nx", {"goal": ["0,0"]}, "unknown map cell 'x'"),
        ("...", {}, "name the goal cells"),
        ("..#", {"goal": ["2,0"]}, "not a free cell"),
        ("...", {"goal": ["1"]}, "expected cells as x,y"),
        ("...", {"goal": ["0,0"], "sensor": "sonar"}, "expected one of walls"),
        ("...", {"goal": ["0,0"], "sensor": "colors:0"}, "colors:K needs"),
        ("..", {"goal": ["0,0"], "starts": ["0,0"]}, "every start cell is a goal"),
    ],
)
def test_map_errors_are_one_line(text, opts, what):
    with pytest.raises(InputError) as exc:
        grid.parse_map(text, "m.map", **opts)
    assert what in str(exc.value)


def test_cli_import_writes_a_world_and_refuses_bad_input_in_one_line(tmp_path):
    src = tmp_path / "tiger.POMDP"
    src.write_text(TIGER)
    out = tmp_path / "tiger.json"
    run = [sys.executable, "-m", "jpsd", "import", "pomdp", str(src), "--goal-reward"]
    r = subprocess.run([*run, "--threshold", "0.2", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "|Y| = 2" in r.stderr
    r = subprocess.run([sys.executable, "-m", "jpsd", "enumerate", str(out)], capture_output=True,
                       text=True)  # fmt: skip
    assert "must tell tiger-left from tiger-right" in r.stdout
    src.write_text(TIGER.replace("0.15 0.85", "0.15 0.8"))
    r = subprocess.run(run, capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "line 14" in r.stderr and "sums to 0.95" in r.stderr and "Traceback" not in r.stderr


def test_reward_rows_and_matrices_and_every_goal_rule():
    text = HEAD + "T: * identity\nO: * uniform\n"
    text += "R: a : s0 : s1\n1 2\n"  # a row over the observations
    text += "R: b : s1\n0 0\n0 0\n0 7\n"  # a matrix: end state x observation
    text += "R: * : s2 : * : * 3\n"
    p = parse(text)
    assert (0, 0, 1, 1, 2.0) in p.rewards and (1, 1, 2, 1, 7.0) in p.rewards
    assert pomdp.goals_by_reward(p) == ([2], [])  # 7 is paid on entering s2
    p = parse(HEAD + "T: * identity\nO: * uniform\nR: * : s1 : * : * 4\nR: b : s2 : * : * 4\n")
    assert pomdp.goals_by_reward(p) == ([1], [(1, 2)])  # a state, and an action in a state
    with pytest.raises(InputError, match="no reward in the file is positive"):
        pomdp.goals_by_reward(parse(HEAD + "T: * identity\nO: * uniform\nR: * : * : * : * -1"))
    with pytest.raises(InputError, match="costs"):
        pomdp.goals_by_reward(parse("values: cost\n" + HEAD + "T: * identity\nO: * uniform"))


def test_identity_observations_and_identity_rows():
    text = "states: 2\nactions: a\nobservations: 2\nT: a : 1 identity\nT: a : 0 : 1 1\n"
    text += "O: a identity\n"
    p = parse(text)
    assert p.T[0] == [[0.0, 1.0], [0.0, 1.0]] and p.O[0] == [[1.0, 0.0], [0.0, 1.0]]
