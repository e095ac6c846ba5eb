"""Instructions become tasks: which task, what to pick or find, where to place it, and which tree runs it."""

from __future__ import annotations

from pathlib import Path

import pytest

from dream_bt.app.instruction import FORMS, InstructionError, parse_instruction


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
        ("move the lemon to the green bowl", "lemon", "green bowl", "in"),
        ("take the soda can to the blue bowl", "soda can", "blue bowl", "in"),
        ("pick up the apple and bring it to the bowl", "apple", "bowl", "in"),
    ],
)
def test_pick_and_place_in_the_forms_people_use(text: str, pick: str, place: str, relation: str) -> None:
    task = parse_instruction(text)
    assert task.kind == "pick_and_place"
    assert (task.pick, task.place, task.relation) == (pick, place, relation)
    assert task.blackboard() == {"pick": pick, "place": place}


@pytest.mark.parametrize(
    ("text", "kind", "thing"),
    [
        ("pick up the hot dog", "pick_up", "hot dog"),
        ("pick the green pepper up", "pick_up", "green pepper"),
        ("grab the sponge please", "pick_up", "sponge"),
        ("go to the blue mug", "go_to", "blue mug"),
        ("navigate to the white cup", "go_to", "white cup"),
        ("move to the shelf", "go_to", "shelf"),
        ("find the tennis ball", "find", "tennis ball"),
        ("look for a red apple", "find", "red apple"),
        ("Where is the toy car?", "find", "toy car"),
    ],
)
def test_the_one_object_tasks_read_the_object_as_the_query(text: str, kind: str, thing: str) -> None:
    task = parse_instruction(text)
    assert (task.kind, task.pick, task.place) == (kind, thing, "")
    assert task.blackboard() == {"object": thing}


def test_each_form_names_a_tree_in_trees_whose_main_tree_it_runs(repo_root: Path) -> None:
    for form in FORMS:
        text = (repo_root / "trees" / form.tree_file).read_text(encoding="utf-8")
        assert f'main_tree_to_execute="{form.tree_id}"' in text, form
        assert parse_instruction(form.example).kind == form.kind


@pytest.mark.parametrize(
    "text",
    ["", "dance", "put it into the bowl", "put the orange", "place into the bowl", "pick up it", "find"],
)
def test_anything_else_is_refused_with_every_form(text: str) -> None:
    with pytest.raises(InstructionError) as info:
        parse_instruction(text)
    message = str(info.value)
    for form in FORMS:
        assert form.example in message
