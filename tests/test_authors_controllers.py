"""tools/authors_controllers.py: the authors' controller text parsed as JBotEvolver reads it, and written into a
scratch Fig. 4 tree that hevo then runs.  The text here has the authors' shape with made-up weights."""

from __future__ import annotations

import json

import numpy as np

from hevo.pipeline import Resolver, read_result
from hevo.tree import load_tree
from tools.authors_controllers import parse_arguments, scratch_tree, solve_rates, stacks

RNG = np.random.default_rng(3)


def _w(n: int) -> str:
    return ",".join(repr(float(v)) for v in RNG.normal(0.0, 2.0, n))


def _prims(left: str, right: str, corridor: str) -> str:
    net = "name=CTRNNMultilayer, hiddennodes=3, inputs=(epuckir=(id=1)), outputs=(twowheeloutput=(id=1,maxspeed=0.1))"
    return (f"subcontrollers=(\tcorridor=({net}, weights=({corridor})),leftturn=({net},\tweights=({left})),"
            f"rightturn=({net}, weights=({right})))")  # fmt: skip


def _controller(goback_prims: str, maze_prims: str) -> str:
    return (f"name=Behavior, type=CTRNNMultilayer, hiddennodes=10, inputs=(epuckir=(id=1),nearrobot=(id=3)), "
            f"subcontrollers=(goback=(name=Behavior, hiddennodes=10, weights=({_w(193)}), {goback_prims}), "
            f"mazesolver=(name=Behavior, weights=({_w(213)}), {maze_prims}), "
            f"roomsolver=(name=CTRNNMultilayer, hiddennodes=10, weights=({_w(182)})))")  # fmt: skip


def test_the_argument_text_parses_into_nested_blocks_with_weights_as_lists():
    args = parse_arguments(_controller(_prims(_w(35), _w(35), _w(35)), _prims(_w(35), _w(35), _w(35))))
    subs = args["subcontrollers"]
    assert args["name"] == "Behavior" and args["inputs"] == {"epuckir": {"id": "1"}, "nearrobot": {"id": "3"}}
    assert set(subs) == {"goback", "mazesolver", "roomsolver"}
    assert len(subs["roomsolver"]["weights"].split(",")) == 182
    assert subs["goback"]["subcontrollers"]["leftturn"]["outputs"]["twowheeloutput"]["maxspeed"] == "0.1"


def test_arbitrators_sharing_their_primitives_share_one_tree_and_others_get_their_own():
    shared = _prims(_w(35), _w(35), _w(35))
    one = parse_arguments(_controller(shared, shared))
    other = parse_arguments(_controller(_prims(_w(35), _w(35), _w(35)), shared))
    other["subcontrollers"]["mazesolver"] = one["subcontrollers"]["mazesolver"]
    other["subcontrollers"]["roomsolver"] = one["subcontrollers"]["roomsolver"]
    groups = stacks({73: one, 71: other})
    assert [label for label, _ in groups] == ["line 73's mazesolver, line 73's goback, line 71's mazesolver",
                                              "line 71's goback"]  # fmt: skip
    assert set(groups[0][1]) == {"solve-maze", "return-to-room", "exit-room", "follow-wall", "turn-left",
                                 "turn-right"}  # fmt: skip
    assert set(groups[1][1]) == {"return-to-room", "follow-wall", "turn-left", "turn-right"}


def test_the_scratch_tree_runs_the_given_genomes(tmp_path):
    ctrl = parse_arguments(_controller(_prims(_w(35), _w(35), _w(35)), _prims(_w(35), _w(35), _w(35))))
    _, nodes = stacks({1: ctrl})[0]
    tree_path = scratch_tree(tmp_path, nodes)
    tree = load_tree(tree_path)
    res = Resolver(tree)
    for name, g in nodes.items():
        assert read_result(tree, name)["genome"] == g  # its hash renewed
    assert json.loads((tmp_path / "trained" / "solve-maze.json").read_text())["key"] == res.key("solve-maze")
    prog = res.program("solve-maze")  # current under its new children, which it holds
    assert np.isin(np.asarray(nodes["turn-left"]), prog.params).all()
    rates = solve_rates(tree_path, "turn-left", True) + solve_rates(tree_path, "turn-left", False)
    assert all(0.0 <= r <= 1.0 for r in rates)
    assert rates[2] >= rates[0]  # with collisions going on, no sample solved before is lost
