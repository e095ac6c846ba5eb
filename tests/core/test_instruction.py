"""Instructions become tasks: what to pick, where to place it."""

from __future__ import annotations

import pytest

from dream_bt.app.instruction import InstructionError, parse_instruction


@pytest.mark.parametrize(
    ("text", "pick", "place", "relation"),
    [
        ("put the orange into the green bowl", "orange", "green bowl", "in"),
        ("Put the Orange into the Green Bowl.", "orange", "green bowl", "in"),
        ("please place the red pepper on the table", "red pepper", "table", "on"),
        ("move a banana onto the shelf", "banana", "shelf", "on"),
        ("pick up the hot dog and put it in the basket", "hot dog", "basket", "in"),
        ("grab the white mug and place it on top of the counter", "white mug", "counter", "on"),
        ("bring the blue mug to the kitchen counter", "blue mug", "kitchen counter", "in"),
        ("could you drop the tangerine in the red bowl please", "tangerine", "red bowl", "in"),
    ],
)
def test_forms_people_use(text: str, pick: str, place: str, relation: str) -> None:
    task = parse_instruction(text)
    assert (task.pick, task.place, task.relation) == (pick, place, relation)
    assert task.blackboard() == {"pick": pick, "place": place}


@pytest.mark.parametrize("text", ["", "dance", "put it into the bowl", "put the orange", "place into the bowl"])
def test_anything_else_is_refused_with_examples(text: str) -> None:
    with pytest.raises(InstructionError) as info:
        parse_instruction(text)
    assert "put the orange into the green bowl" in str(info.value)
