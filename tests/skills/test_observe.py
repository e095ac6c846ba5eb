"""Verification as a vote: one frame's verification may take a look-alike for the target, so the leaves decide
on several frames (`SightingVote`), and project the cached target into a frame to know whether it should show."""

from __future__ import annotations

import numpy as np

from skills.observe import SightingVote, box_fully_visible, project
from skills.target import Target

MUG = Target("blue mug", (1.0, 2.0, 0.8))


def at(x: float, y: float) -> Target:
    return MUG.moved_to((x, y, 0.8))


def test_a_target_is_confirmed_by_most_recent_frames_at_one_place() -> None:
    vote = SightingVote()
    for found in (at(1.0, 2.0), None, at(1.02, 2.01), at(0.99, 1.98)):
        vote.add(found, expected=True)
        assert vote.confirmed() is None  # three of four: not yet
    vote.add(at(1.01, 2.0), expected=True)
    confirmed = vote.confirmed()
    assert confirmed is not None and abs(confirmed.position[0] - 1.005) < 0.01
    assert not vote.is_gone()


def test_scattered_accepts_of_look_alikes_confirm_nothing() -> None:
    vote = SightingVote()
    for found in (at(1.0, 2.0), at(1.4, 2.0), at(1.0, 2.5), at(1.4, 2.5), at(1.0, 2.0)):
        vote.add(found, expected=True)
    assert vote.confirmed() is None


def test_accepts_that_alternate_between_two_look_alikes_side_by_side_confirm_neither() -> None:
    # The green pepper 0.15 m from the yellow one, each taken for the red pepper now and then: the median of such
    # sightings lies between the two, close to both, but no 4 of them lie at one pepper
    vote = SightingVote()
    for found in (at(3.65, 0.48), at(3.80, 0.48), at(3.65, 0.49), at(3.81, 0.48), at(3.66, 0.48)):
        vote.add(found, expected=True)
    assert vote.confirmed() is None
    # while four sightings at the same pepper among the last five confirm that one (at their mean)
    for found in (at(3.80, 0.48), at(3.80, 0.47), at(3.79, 0.48)):
        vote.add(found, expected=True)
    confirmed = vote.confirmed()
    assert confirmed is not None and abs(confirmed.position[0] - 3.80) < 0.01


def test_a_target_is_gone_when_frames_that_should_show_it_do_not() -> None:
    vote = SightingVote()
    vote.add(None, expected=False)  # out of view: says nothing
    vote.add(None, expected=True)
    vote.add(at(1.0, 2.0), expected=True)  # one accept (perhaps a look-alike) does not keep it alive
    assert not vote.is_gone()
    vote.add(None, expected=True)
    vote.add(None, expected=True)
    assert vote.is_gone()
    vote.reset()
    assert not vote.is_gone() and vote.entries == []


def test_projection_and_the_image_border() -> None:
    k = np.array([[100.0, 0.0, 80.0], [0.0, 100.0, 60.0], [0.0, 0.0, 1.0]])
    pose = np.eye(4)  # the camera at the origin looking along +z
    u, v, z = project(np.array([0.0, 0.0, 2.0]), pose, k) or (0.0, 0.0, 0.0)
    assert (u, v, z) == (80.5, 60.5, 2.0)
    assert project(np.array([0.0, 0.0, -1.0]), pose, k) is None  # behind the camera
    assert box_fully_visible((10, 10, 50, 50), 160, 120) and not box_fully_visible((0, 10, 50, 50), 160, 120)
    # S3 #2's bottle: its box (jittered, as a detector's is) ends 3 pixels above the lower edge, the bottle on it.
    bottle = (205.9, 109.3, 248.4, 237.1)
    assert not box_fully_visible(bottle, 320, 240) and box_fully_visible(bottle, 320, 240, slack=0.0)
    assert box_fully_visible((205.9, 90.0, 248.4, 210.0), 320, 240)  # 12 % of its height above the edge


def test_a_cache_that_was_off_moves_to_where_the_frames_before_agreed_the_object_stands() -> None:
    # S1's orange, localized from afar 0.44 m off: driving up, three frames verify it at its true place; then the
    # camera turns to the cached place, which is empty. The vote says gone; the sightings say where it is.
    vote = SightingVote()
    for found in (at(5.08, 0.46), at(5.09, 0.43), at(5.09, 0.44), None, None, None, None):
        vote.add(found, expected=True)
    assert vote.is_gone()
    seen = vote.seen_elsewhere()
    assert seen is not None and abs(seen.position[0] - 5.087) < 0.01 and abs(seen.position[1] - 0.443) < 0.01


def test_accepts_split_between_look_alikes_are_no_place_to_move_the_target_to() -> None:
    vote = SightingVote()
    for found in (
        at(3.65, 0.48),
        at(3.80, 0.48),
        at(3.65, 0.49),
        at(3.81, 0.48),
        at(3.66, 0.48),
        None,
        None,
        None,
        None,
    ):
        vote.add(found, expected=True)
    assert vote.is_gone()
    assert vote.seen_elsewhere() is None  # three at one pepper, two at the other: no majority
    vote.reset()
    assert vote.seen_elsewhere() is None and vote.history == []
