"""Free-form instructions through a language model (``run --parser llm``): the rules first, then the model's
three strict lines, and a clear refusal for anything else. The endpoint here is a local stand-in server."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

from dream_bt.app.instruction import InstructionError
from dream_bt.app.llm_instruction import parse_reply, parse_with_llm
from memory.localizer.config import LocalizerConfig


class _Model(BaseHTTPRequestHandler):
    reply = ""
    asked: list[dict[str, Any]] = []

    def do_POST(self) -> None:
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        _Model.asked.append(body)
        answer = json.dumps({"choices": [{"message": {"role": "assistant", "content": _Model.reply}}]}).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(answer)))
        self.end_headers()
        self.wfile.write(answer)

    def log_message(self, *args: Any) -> None:
        pass


@pytest.fixture
def endpoint() -> Iterator[LocalizerConfig]:
    server = ThreadingHTTPServer(("127.0.0.1", 0), _Model)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    _Model.asked = []
    try:
        host, port = server.server_address[:2]
        yield LocalizerConfig(verifier_endpoint=f"http://{host}:{port}/v1", verifier_api_key_env="")
    finally:
        server.shutdown()


def test_words_the_rules_understand_never_reach_the_model(endpoint: LocalizerConfig) -> None:
    task = parse_with_llm("put the orange into the green bowl", endpoint)
    assert (task.kind, task.pick, task.place) == ("pick_and_place", "orange", "green bowl")
    assert _Model.asked == []


def test_free_words_become_the_task_the_model_restates(endpoint: LocalizerConfig) -> None:
    _Model.reply = "task: pick_and_place\nobject: orange\nplace: green bowl\n"
    task = parse_with_llm("could you tidy the orange away into the green bowl, cheers", endpoint)
    assert (task.kind, task.pick, task.place) == ("pick_and_place", "orange", "green bowl")
    assert "tidy the orange away" in _Model.asked[0]["messages"][0]["content"]
    _Model.reply = "task: find\nobject: Red Apple\nplace: none"
    task = parse_with_llm("I lost my red apple somewhere", endpoint)
    assert (task.kind, task.pick, task.place) == ("find", "red apple", "")


@pytest.mark.parametrize(
    ("reply", "why"),
    [
        ("task: none\nobject: none\nplace: none", "none of the robot's tasks"),
        ("Sure! I'll put the orange in the bowl.", "not three 'key: value' lines"),
        ("task: dance\nobject: orange\nplace: none", "names no task and object"),
        ("task: pick_and_place\nobject: orange\nplace: none", "names no place"),
    ],
)
def test_an_answer_that_is_not_a_task_is_refused_with_the_models_words(reply: str, why: str) -> None:
    with pytest.raises(InstructionError) as info:
        parse_reply(reply, "do the thing")
    assert '"do the thing" could not be turned into a task' in str(info.value) and why in str(info.value)
