"""Turn what a person says into a task: "put the orange into the green bowl" -> pick "orange", place "green bowl".

The grammar is small and explicit (no language model): a verb phrase that moves an object to a container
or surface, in the forms people use for pick-and-place. Articles and politeness are dropped; colours and
other adjectives stay part of the name, because they are what tells the green bowl from the red one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass


class InstructionError(ValueError):
    """An instruction that is not a pick-and-place request (the message shows the forms understood)."""


@dataclass(frozen=True)
class Task:
    """A pick-and-place task: the object to pick and the container or surface to place it in or on."""

    pick: str
    place: str
    instruction: str = ""
    relation: str = "in"  # "in" or "on"

    def blackboard(self) -> dict[str, str]:
        """The entries the task tree reads: ``pick`` and ``place``."""
        return {"pick": self.pick, "place": self.place}


_FORMS = (
    # put / place / move / drop / throw / toss X in|into|inside|on|onto|in to Y
    r"(?:please\s+)?(?:can you\s+|could you\s+)?(?:put|place|move|drop|throw|toss|set|stick)\s+(?P<pick>.+?)"
    r"\s+(?P<rel>into|in to|inside|in|onto|on to|on top of|on)\s+(?P<place>.+)",
    # pick up X and put it in Y / pick X up and place it on Y / grab X and drop it into Y
    r"(?:please\s+)?(?:pick up|pick|grab|take|get|fetch)\s+(?P<pick>.+?)(?:\s+up)?\s+and\s+"
    r"(?:put|place|drop|move|set|leave)\s+(?:it|them)\s+(?P<rel>into|in to|inside|in|onto|on to|on top of|on)"
    r"\s+(?P<place>.+)",
    # bring / take / carry X to Y
    r"(?:please\s+)?(?:bring|take|carry|deliver)\s+(?P<pick>.+?)\s+(?P<rel>to)\s+(?P<place>.+)",
)
_ARTICLES = re.compile(r"^(?:the|a|an|some|my|that|this)\s+", re.IGNORECASE)
_TRAILING = re.compile(r"[\s.!?,;]+$|\s+(?:please|for me|thanks|thank you)$", re.IGNORECASE)

EXAMPLES = (
    "put the orange into the green bowl",
    "place the red pepper on the table",
    "pick up the hot dog and put it in the basket",
    "bring the blue mug to the counter",
)


def _clean(phrase: str) -> str:
    phrase = phrase.strip()
    previous = None
    while previous != phrase:
        previous = phrase
        phrase = _TRAILING.sub("", phrase).strip()
        phrase = _ARTICLES.sub("", phrase).strip()
    return " ".join(phrase.lower().split())


def parse_instruction(text: str) -> Task:
    """Parse a pick-and-place instruction.

    Raises:
        InstructionError: when the text is not one of the understood forms, or names no object or place.
    """
    stripped = " ".join(text.split())
    for form in _FORMS:
        match = re.fullmatch(form, _TRAILING.sub("", stripped), flags=re.IGNORECASE)
        if match:
            pick = _clean(match.group("pick"))
            place = _clean(match.group("place"))
            rel = match.group("rel").lower()
            if pick in ("it", "them", "") or not place:
                break
            relation = "on" if rel.startswith("on") else "in"
            return Task(pick=pick, place=place, instruction=stripped, relation=relation)
    examples = "; ".join(f'"{e}"' for e in EXAMPLES)
    raise InstructionError(
        f'"{text}" is not a pick-and-place instruction dream-bt understands; say what to pick and where to put '
        f"it, for example {examples}"
    )
