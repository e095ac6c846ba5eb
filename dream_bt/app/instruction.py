"""Turn what a person says into a task: "put the orange into the green bowl" -> pick "orange", place "green bowl".

The grammar is small and explicit (no language model): the forms people use for the four tasks the robot
does, each of which has its tree in ``trees/``:

=================  =========================================================  =====================
task               forms                                                      tree
=================  =========================================================  =====================
pick and place     put/place/drop/set X in/into/on/onto Y; move/bring/take    pick_and_place.xml
                   /carry X to Y; pick up X and put it in Y
pick up            pick up X, pick X up, grab X, fetch X                      pick_up.xml
go to              go to X, navigate to X, drive to X, approach X             go_to.xml
find               find X, look for X, search for X, where is X               find.xml
=================  =========================================================  =====================

Articles and politeness are dropped; colours and other adjectives stay part of the name, because they are what
tells the green bowl from the red one. Other words go to a language model only when asked
(``run --parser llm``, `dream_bt.app.llm_instruction`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

TaskKind = Literal["pick_and_place", "pick_up", "go_to", "find"]


class InstructionError(ValueError):
    """An instruction that matches none of the forms (the message lists them)."""


@dataclass(frozen=True)
class TaskForm:
    """One kind of task: its tree file in ``trees/``, the tree to run, and how people say it."""

    kind: TaskKind
    tree_file: str
    tree_id: str
    example: str
    patterns: tuple[str, ...]


_REL = r"(?P<rel>into|in to|inside|in|onto|on to|on top of|on)"
_POLITE = r"(?:please\s+)?(?:(?:can|could|would) you\s+)?"

FORMS: tuple[TaskForm, ...] = (
    TaskForm(
        "pick_and_place",
        "pick_and_place.xml",
        "PickAndPlace",
        "put the orange into the green bowl",
        (
            rf"{_POLITE}(?:put|place|move|drop|throw|toss|set|stick)\s+(?P<pick>.+?)\s+{_REL}\s+(?P<place>.+)",
            rf"{_POLITE}(?:pick up|pick|grab|take|get|fetch)\s+(?P<pick>.+?)(?:\s+up)?\s+and\s+"
            rf"(?:put|place|drop|move|set|leave|bring|take)\s+(?:it|them)\s+(?:{_REL}|(?P<rel2>to))\s+(?P<place>.+)",
            rf"{_POLITE}(?:bring|take|carry|deliver|move)\s+(?P<pick>.+?)\s+(?P<rel>to)\s+(?P<place>.+)",
        ),
    ),
    TaskForm(
        "pick_up",
        "pick_up.xml",
        "PickUp",
        "pick up the hot dog",
        (rf"{_POLITE}(?:pick up|pick|grab|fetch|get)\s+(?P<pick>.+?)(?:\s+up)?",),
    ),
    TaskForm(
        "go_to",
        "go_to.xml",
        "GoTo",
        "go to the blue mug",
        (
            rf"{_POLITE}(?:go|navigate|drive|move|head)\s+(?:over\s+)?to\s+(?P<pick>.+)",
            rf"{_POLITE}approach\s+(?P<pick>.+)",
        ),
    ),
    TaskForm(
        "find",
        "find.xml",
        "Find",
        "find the tennis ball",
        (
            rf"{_POLITE}(?:find|locate|look for|search for|search)\s+(?P<pick>.+)",
            r"where(?:\s+is|'s)\s+(?P<pick>.+)",
        ),
    ),
)


@dataclass(frozen=True)
class Task:
    """What to do: the kind of task, the object, and for pick and place the container or surface.

    Attributes:
        pick: the object (to pick, to go to, to find), as the memory's query.
        place: where to place it (pick and place only; empty otherwise).
        instruction: the words as given.
        relation: "in" or "on" (how the object goes onto `place`).
        kind: which task (and so which tree).
    """

    pick: str
    place: str = ""
    instruction: str = ""
    relation: str = "in"
    kind: TaskKind = "pick_and_place"

    @property
    def form(self) -> TaskForm:
        """The task's form: its tree file and tree."""
        return next(f for f in FORMS if f.kind == self.kind)

    def blackboard(self) -> dict[str, str]:
        """The entries the task's tree reads: ``pick`` and ``place`` for pick and place, ``object`` otherwise."""
        if self.kind == "pick_and_place":
            return {"pick": self.pick, "place": self.place}
        return {"object": self.pick}

    def describe(self) -> str:
        """One line for the terminal: "pick 'orange', place it in 'green bowl'"."""
        if self.kind == "pick_and_place":
            return f"pick {self.pick!r}, place it {self.relation} {self.place!r}"
        return {"pick_up": "pick up", "go_to": "go to", "find": "find"}[self.kind] + f" {self.pick!r}"


_ARTICLES = re.compile(r"^(?:the|a|an|some|my|that|this|your)\s+", re.IGNORECASE)
_TRAILING = re.compile(r"[\s.!?,;]+$|\s+(?:please|for me|thanks|thank you|now)$", re.IGNORECASE)
_PRONOUNS = ("it", "them", "this", "that", "")


def _clean(phrase: str) -> str:
    phrase = phrase.strip()
    previous = None
    while previous != phrase:
        previous = phrase
        phrase = _TRAILING.sub("", phrase).strip()
        phrase = _ARTICLES.sub("", phrase).strip()
    return " ".join(phrase.lower().split())


def forms_help() -> str:
    """The forms understood, one example each, for error messages and ``--help``."""
    return "; ".join(f'{f.kind.replace("_", " ")}: "{f.example}"' for f in FORMS)


def parse_instruction(text: str) -> Task:
    """Parse an instruction into a task.

    The forms are tried in order (pick and place first, so that "pick up the X and put it in the Y" is not read
    as a pick-up of "X and put it in the Y").

    Args:
        text: what the person said.

    Raises:
        InstructionError: the text matches no form, or names no object (or no place).
    """
    stripped = " ".join(text.split())
    body = _TRAILING.sub("", stripped)
    for form in FORMS:
        for pattern in form.patterns:
            match = re.fullmatch(pattern, body, flags=re.IGNORECASE)
            if match is None:
                continue
            groups = match.groupdict()
            pick = _clean(groups["pick"])
            place = _clean(groups.get("place") or "")
            if pick in _PRONOUNS or (form.kind == "pick_and_place" and place in _PRONOUNS):
                continue
            if form.kind == "pick_up" and " and " in f" {pick} ":
                continue  # "pick up the X and ..." that no pick-and-place form took: not a pick-up of "X and ..."
            rel = (groups.get("rel") or groups.get("rel2") or "in").lower()
            relation = "on" if rel.startswith("on") else "in"
            return Task(pick=pick, place=place, instruction=stripped, relation=relation, kind=form.kind)
    raise InstructionError(
        f'"{text}" is not an instruction dream-bt understands. It knows these forms (with any object and place '
        f"the robot can see; colours and other words describing it stay in the name): {forms_help()}; also "
        '"move/bring/take the X to the Y", "pick up the X and put it on the Y", "look for the X", "where is the X".'
    )
