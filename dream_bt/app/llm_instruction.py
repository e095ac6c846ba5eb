"""A free-form instruction parser through the verifier's OpenAI-compatible chat endpoint (``run --parser llm``).

The rule-based parser (`dream_bt.app.instruction`) is the default. For what it does not understand ("could you
tidy the orange away into the green bowl?"), a language model at the endpoint the configuration names for the
verifier (`LocalizerConfig.verifier_endpoint`, `verifier_model`, the API key from `verifier_api_key_env`) is
asked to restate the request as three strict lines::

    task: pick_and_place | pick_up | go_to | find | none
    object: <the object, with its colour and other words>
    place: <the container or surface, or none>

Anything else is refused with the model's words in the message (never guessed at), as is "task: none". The
transport, retries and key handling are the verifier client's (`memory.localizer.verifier_client`).
"""

from __future__ import annotations

import re
from typing import Any, cast

from dream_bt.app.instruction import FORMS, InstructionError, Task, TaskKind, parse_instruction
from memory.localizer.config import LocalizerConfig

PROMPT = (
    "You turn a person's request to a home robot into a task. The robot can: pick_and_place (pick an object and "
    "put it into or onto a container or surface), pick_up (pick an object up), go_to (drive to an object), find "
    "(find where an object is). Keep colours and other words that describe an object. Answer with exactly three "
    "lines and nothing else:\ntask: <pick_and_place, pick_up, go_to, find, or none if the request is none of "
    "these>\nobject: <the object>\nplace: <the container or surface, or none>\nRequest: {text}"
)

_LINE = re.compile(r"^\s*(task|object|place)\s*:\s*(.*?)\s*$", re.IGNORECASE)
_KINDS = {f.kind for f in FORMS}


def parse_reply(text: str, instruction: str) -> Task:
    """The task in a model's three-line reply.

    Raises:
        InstructionError: the reply is not three such lines, names no task the robot does, or lacks the object
            (or, for pick and place, the place).
    """
    fields: dict[str, str] = {}
    for line in (ln for ln in text.strip().splitlines() if ln.strip()):
        match = _LINE.match(line)
        if match is None or match.group(1).lower() in fields:
            raise InstructionError(_refusal(instruction, f"its answer is not three 'key: value' lines: {text!r}"))
        fields[match.group(1).lower()] = match.group(2).strip().strip("'\".").lower()
    kind = fields.get("task", "")
    if kind == "none":
        raise InstructionError(_refusal(instruction, "it says the request is none of the robot's tasks"))
    if kind not in _KINDS or not fields.get("object") or fields["object"] == "none":
        raise InstructionError(_refusal(instruction, f"its answer names no task and object: {text!r}"))
    place = fields.get("place", "none")
    place = "" if place == "none" else place
    if kind == "pick_and_place" and not place:
        raise InstructionError(_refusal(instruction, f"its answer names no place to put the object: {text!r}"))
    task_kind = cast(TaskKind, kind)  # checked against the forms' kinds above
    return Task(fields["object"], place if kind == "pick_and_place" else "", instruction, kind=task_kind)


def _refusal(instruction: str, why: str) -> str:
    return f'"{instruction}" could not be turned into a task by the language model: {why}'


def parse_with_llm(text: str, config: LocalizerConfig, client: Any = None) -> Task:
    """The rule-based parse when it understands the words, else the model's.

    Args:
        text: what the person said.
        config: the endpoint, model and key variable (the verifier's).
        client: the chat client (default: `ChatCompletionsVerifier(config)`; tests pass another).

    Raises:
        InstructionError: the model's answer is not a task (the message quotes it).
        VerifierError: the endpoint cannot be used (unreachable, refusing, timing out on every retry).
        VerifierConfigError: the API key variable the configuration names is not set.
    """
    try:
        return parse_instruction(text)
    except InstructionError:
        pass
    if client is None:
        from memory.localizer.verifier_client import ChatCompletionsVerifier

        client = ChatCompletionsVerifier(config)
    body = {
        "model": config.verifier_model,
        "messages": [{"role": "user", "content": PROMPT.format(text=" ".join(text.split()))}],
        "temperature": 0.0,
        "max_tokens": 64,
    }
    reply = client.post(body)
    if reply is None:
        raise InstructionError(_refusal(text, "its reply had no text"))
    return parse_reply(reply, " ".join(text.split()))


__all__ = ["parse_reply", "parse_with_llm"]
