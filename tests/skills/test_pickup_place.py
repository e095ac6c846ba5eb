"""Pickup and Place, ticked in small trees against the simulator, from the docking points Navigate chooses.

The robot finds the object (LookAround, Localize), docks at it (Navigate), picks it into its rear basket, finds
the container, docks there and places the object into it. A careless single-stage approach knocks the object
over; a grasp that slips is seen in the gripper's width and reported, so that the tree can try again. The
assertions read the simulator's ground truth (where the object ended up); the leaves never do.
"""

from __future__ import annotations

import dataclasses

import pytest

from dream_bt.testing.leaf import tick_leaf
from dream_bt.testing.sim import sim_session
from skills.session import SimSession

pytestmark = pytest.mark.slow


def acquire(query: str, target: str) -> str:
    """Find an object: the memory, else a look around, else a few explorations."""
    q, t = "{" + query + "}", "{" + target + "}"
    return (
        f'<Fallback><Localize query="{q}" target="{t}"/>'
        f'<Sequence><LookAround query="{q}" target="{t}"/><Localize query="{q}" target="{t}"/></Sequence>'
        f'<RetryUntilSuccessful num_attempts="5"><Sequence><Explore query="{q}" target="{t}"/>'
        f'<Localize query="{q}" target="{t}"/></Sequence></RetryUntilSuccessful></Fallback>'
    )


def fetch_tree(pickup_attributes: str = "") -> str:
    return (
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
        f'{acquire("q", "t")}<Navigate query="{{q}}" target="{{t}}"/>'
        f'<Pickup query="{{q}}" target="{{t}}" error_code="{{why}}" {pickup_attributes}/>'
        "</Sequence></BehaviorTree></root>"
    )


def events(session: SimSession, kind: str, name: str) -> list[str]:
    return [e.detail for e in session.sim.events if e.kind == kind and e.detail.startswith(name)]


def test_the_orange_is_picked_into_the_basket_and_placed_into_the_red_bowl() -> None:
    session = sim_session("S1", seed=0, human="never")
    tree = (
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
        f'{acquire("q", "t")}<Navigate query="{{q}}" target="{{t}}"/><Pickup query="{{q}}" target="{{t}}"/>'
        f'{acquire("c", "ct")}<Navigate query="{{c}}" target="{{ct}}"/>'
        '<Place query="{c}" target="{ct}" object="{q}"/>'
        "</Sequence></BehaviorTree></root>"
    )
    run = tick_leaf(tree, session, inputs={"q": "orange", "c": "red bowl"}, budget_s=240)
    truth = session.sim.ground_truth
    assert run.status == "SUCCESS", run.message
    assert truth.object_support("orange") == "red bowl" and truth.held_object() is None
    # On the way it rode in the rear basket, and the gripper held it twice: from the table, from the basket.
    assert events(session, "release", "orange") == ["orange -> robot_basket", "orange -> red bowl"]
    assert len(events(session, "grasp", "orange")) == 2


def test_a_careless_single_stage_approach_knocks_the_mug_over_and_the_grasp_fails() -> None:
    session = sim_session("S1", seed=0, human="never")
    run = tick_leaf(fetch_tree('two_stage="false"'), session, inputs={"q": "white mug"}, budget_s=120)
    assert run.status == "FAILURE" and run.error_code == "grasp_failed"
    assert run.outputs["why"] == "grasp_failed"
    # Straight to the grasp configuration in joint space, a finger reached the mug before the grasp pose.
    assert events(session, "tipped", "white mug") or events(session, "pushed", "white mug")
    assert session.sim.ground_truth.object_support("white mug") != "robot_basket"


def test_the_same_mug_approached_in_two_stages_goes_into_the_basket() -> None:
    session = sim_session("S1", seed=0, human="never")
    run = tick_leaf(fetch_tree(), session, inputs={"q": "white mug"}, budget_s=120)
    assert run.status == "SUCCESS", run.message
    assert not events(session, "tipped", "white mug") and not events(session, "pushed", "white mug")
    assert session.sim.ground_truth.object_support("white mug") == "robot_basket"


def test_a_grasp_that_slips_is_seen_in_the_gripper_width_and_reported_as_dropped() -> None:
    session = sim_session("S1", seed=0, human="never")
    # Every grasp slips in this world (the simulator's slip model at its harshest): the skill must notice.
    cfg = session.sim.cfg
    session.sim.cfg = dataclasses.replace(cfg, slip=dataclasses.replace(cfg.slip, p_max=1.0, exponent=0.0))
    run = tick_leaf(fetch_tree(), session, inputs={"q": "orange"}, budget_s=120)
    assert run.status == "FAILURE" and run.error_code == "dropped", run.message
    assert "slipped out of the gripper" in run.message and "fingers closed to" in run.message
    assert events(session, "slipped", "orange")
    assert session.sim.ground_truth.held_object() is None
