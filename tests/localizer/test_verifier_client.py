"""The chat-completions verifier client against a real HTTP server on 127.0.0.1 started by the test."""

from __future__ import annotations

import base64
import json
import logging
import socket
import threading
import time
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import cv2
import numpy as np
import pytest

from memory.localizer import ImageView, LocalizerConfig
from memory.localizer.verifier_client import (
    ChatCompletionsVerifier,
    VerifierConfigError,
    VerifierError,
    encode_candidate_image,
    parse_answer,
    retry_after_s,
)

KEY = "sk-test-SECRET-0123456789"


class FakeServer:
    """An OpenAI-compatible endpoint that plays a scripted list of replies: (status, body, delay_s[, headers])."""

    def __init__(self) -> None:
        self.replies: list[tuple[Any, ...]] = []
        self.requests: list[dict[str, Any]] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", "0"))
                body = self.rfile.read(length)
                outer.requests.append({"path": self.path, "headers": dict(self.headers), "body": json.loads(body)})
                scripted = outer.replies.pop(0) if outer.replies else (500, "no reply scripted", 0.0)
                status, text, delay = scripted[:3]
                extra: dict[str, str] = scripted[3] if len(scripted) > 3 else {}
                if delay:
                    time.sleep(delay)
                data = text.encode()
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    for name, value in extra.items():
                        self.send_header(name, value)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def log_message(self, format: str, *args: Any) -> None:
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()
        self.endpoint = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def reply(text: str) -> str:
    return json.dumps({"choices": [{"message": {"role": "assistant", "content": text}}]})


@pytest.fixture()
def server() -> Iterator[FakeServer]:
    s = FakeServer()
    yield s
    s.close()


@pytest.fixture()
def image() -> ImageView:
    rgb = np.zeros((48, 64, 3), np.uint8)
    rgb[16:32, 24:40] = (200, 120, 40)
    return ImageView(7, rgb, None, np.eye(3), np.eye(4))


def make_client(
    server: FakeServer, monkeypatch: pytest.MonkeyPatch, **changes: Any
) -> tuple[ChatCompletionsVerifier, list[float]]:
    monkeypatch.setenv("TEST_VERIFIER_KEY", KEY)
    cfg = LocalizerConfig(
        verifier_endpoint=server.endpoint,
        verifier_model="qwen-vl-max",
        verifier_api_key_env="TEST_VERIFIER_KEY",
        verifier_timeout_s=2.0,
        verifier_retries=2,
        verifier_backoff_s=0.01,
    ).replace(**changes)
    sleeps: list[float] = []
    return ChatCompletionsVerifier(cfg, sleep=sleeps.append), sleeps


def test_request_format_image_and_answer(server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    server.replies.append((200, reply("A hot dog in a bun on a plate.\nAnswer: True"), 0.0))
    client, sleeps = make_client(server, monkeypatch)
    verdict = client.verify(image, (24.0, 16.0, 40.0, 32.0), "hot dog")
    assert verdict.accepted and not verdict.malformed
    assert verdict.caption == "A hot dog in a bun on a plate."
    assert sleeps == []
    (req,) = server.requests
    assert req["path"] == "/v1/chat/completions"
    assert req["headers"]["Authorization"] == f"Bearer {KEY}"
    body = req["body"]
    assert body["model"] == "qwen-vl-max"
    (msg,) = body["messages"]
    assert msg["role"] == "user"
    text_part, image_part = msg["content"]
    assert text_part["type"] == "text" and "hot dog" in text_part["text"] and "Answer: True" in text_part["text"]
    url = image_part["image_url"]["url"]
    assert image_part["type"] == "image_url" and url.startswith("data:image/jpeg;base64,")
    jpeg = base64.b64decode(url.split(",", 1)[1])
    decoded = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
    assert decoded is not None
    assert decoded.shape == (48, 64, 3)
    # the box is drawn in red (BGR: high red channel) on its edge
    assert decoded[16, 30, 2] > 150 and decoded[16, 30, 0] < 100


def test_crop_mode_sends_the_crop(image: ImageView) -> None:
    url = encode_candidate_image(image, (28.0, 20.0, 36.0, 28.0), "crop")
    decoded = cv2.imdecode(np.frombuffer(base64.b64decode(url.split(",", 1)[1]), np.uint8), cv2.IMREAD_COLOR)
    assert decoded is not None
    assert decoded.shape[0] < 48 and decoded.shape[1] < 64


def test_retry_after_500_then_success(server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    server.replies += [(500, "overloaded", 0.0), (503, "busy", 0.0), (200, reply("A mug.\nAnswer: False"), 0.0)]
    client, sleeps = make_client(server, monkeypatch)
    verdict = client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert not verdict.accepted and not verdict.malformed and verdict.caption == "A mug."
    assert len(server.requests) == 3
    assert sleeps == pytest.approx([0.01, 0.02])  # exponential backoff


def test_429_is_retried_after_the_wait_retry_after_asks(
    server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView
) -> None:
    server.replies += [
        (429, "slow down", 0.0, {"Retry-After": "3"}),
        (429, "slow down", 0.0),  # no header: the exponential backoff applies
        (200, reply("A cup.\nAnswer: True"), 0.0),
    ]
    client, sleeps = make_client(server, monkeypatch)
    assert client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup").accepted
    assert len(server.requests) == 3
    assert sleeps == pytest.approx([3.0, 0.02])  # Retry-After (longer than the 0.01 s backoff), then backoff


def test_429_on_every_attempt_raises_and_a_long_retry_after_fails_at_once(
    server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView
) -> None:
    server.replies += [(429, "quota", 0.0)] * 3
    client, sleeps = make_client(server, monkeypatch)
    with pytest.raises(VerifierError, match="HTTP 429"):
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert len(server.requests) == 3 and len(sleeps) == 2
    server.replies += [(429, "quota", 0.0, {"Retry-After": "3600"})]
    with pytest.raises(VerifierError, match="retry after 3600 s"):
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert len(server.requests) == 4 and len(sleeps) == 2  # no hour-long wait


@pytest.mark.parametrize(
    ("header", "seconds"),
    [
        ("2", 2.0),
        (" 1.5 ", 1.5),
        ("-4", 0.0),
        ("Thu, 01 Jan 1970 00:00:10 GMT", 7.0),  # an HTTP date, 7 s after `now`
        ("Thu, 01 Jan 1970 00:00:01 GMT", 0.0),  # already past
        ("soon", None),
        ("", None),
        (None, None),
    ],
)
def test_retry_after_header_values(header: str | None, seconds: float | None) -> None:
    got = retry_after_s(header, now=3.0)
    assert got == (pytest.approx(seconds) if seconds is not None else None)


def test_500_on_every_attempt_raises(server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    server.replies += [(500, "down", 0.0)] * 3
    client, _ = make_client(server, monkeypatch)
    with pytest.raises(VerifierError) as err:
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert len(server.requests) == 3
    assert server.endpoint in str(err.value) and "HTTP 500" in str(err.value)
    assert KEY not in str(err.value)


def test_4xx_is_not_retried(server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    server.replies += [(401, json.dumps({"error": f"bad key {KEY}"}), 0.0)]
    client, sleeps = make_client(server, monkeypatch)
    with pytest.raises(VerifierError) as err:
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert len(server.requests) == 1 and sleeps == []
    assert "HTTP 401" in str(err.value) and server.endpoint in str(err.value)
    assert KEY not in str(err.value)  # even when the server echoes it


def test_timeout_is_retried_then_raises(server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    server.replies += [(200, reply("late\nAnswer: True"), 1.0), (200, reply("late\nAnswer: True"), 1.0)]
    client, sleeps = make_client(server, monkeypatch, verifier_timeout_s=0.2, verifier_retries=1)
    with pytest.raises(VerifierError) as err:
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert "0.2 s" in str(err.value) and len(sleeps) == 1
    assert KEY not in str(err.value)


def test_timeout_then_success(server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    server.replies += [(200, reply("late\nAnswer: True"), 1.0), (200, reply("A cup.\nAnswer: True"), 0.0)]
    client, _ = make_client(server, monkeypatch, verifier_timeout_s=0.3, verifier_retries=1)
    assert client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup").accepted


@pytest.mark.parametrize(
    "body",
    [
        "this is not json",
        json.dumps({"choices": []}),
        reply("Looks like a cup to me."),
        reply("Answer: True\nActually no.\nAnswer: False"),
    ],
)
def test_malformed_reply_counts_false_and_is_logged(
    server: FakeServer,
    monkeypatch: pytest.MonkeyPatch,
    image: ImageView,
    caplog: pytest.LogCaptureFixture,
    body: str,
) -> None:
    server.replies.append((200, body, 0.0))
    client, _ = make_client(server, monkeypatch)
    with caplog.at_level(logging.DEBUG):
        verdict = client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert not verdict.accepted and verdict.malformed
    assert all(KEY not in r.getMessage() for r in caplog.records)


def test_key_never_in_logs_or_repr(
    server: FakeServer, monkeypatch: pytest.MonkeyPatch, image: ImageView, caplog: pytest.LogCaptureFixture
) -> None:
    server.replies += [(500, "x", 0.0), (200, reply("A cup.\nAnswer: True"), 0.0)]
    client, _ = make_client(server, monkeypatch)
    with caplog.at_level(logging.DEBUG):
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert caplog.records  # the retry was logged
    assert all(KEY not in r.getMessage() for r in caplog.records)
    assert KEY not in repr(client)


def test_unreachable_endpoint_names_it(monkeypatch: pytest.MonkeyPatch, image: ImageView) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cfg = LocalizerConfig(
        verifier_endpoint=f"http://127.0.0.1:{port}/v1",
        verifier_api_key_env="",
        verifier_retries=1,
        verifier_timeout_s=1.0,
    )
    client = ChatCompletionsVerifier(cfg, sleep=lambda s: None)
    with pytest.raises(VerifierError) as err:
        client.verify(image, (0.0, 0.0, 10.0, 10.0), "cup")
    assert f"127.0.0.1:{port}" in str(err.value) and "connection failed" in str(err.value)


def test_missing_key_variable_is_a_config_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("NO_SUCH_VERIFIER_KEY", raising=False)
    with pytest.raises(VerifierConfigError, match="NO_SUCH_VERIFIER_KEY is not set"):
        ChatCompletionsVerifier(LocalizerConfig(verifier_api_key_env="NO_SUCH_VERIFIER_KEY"))


def test_no_key_no_authorization_header(server: FakeServer, image: ImageView) -> None:
    server.replies.append((200, reply("A cup.\nAnswer: True"), 0.0))
    cfg = LocalizerConfig(verifier_endpoint=server.endpoint, verifier_api_key_env="")
    assert ChatCompletionsVerifier(cfg).verify(image, (0.0, 0.0, 10.0, 10.0), "cup").accepted
    assert "Authorization" not in server.requests[0]["headers"]


@pytest.mark.parametrize(
    ("text", "accepted", "malformed", "caption"),
    [
        ("A red pepper.\nAnswer: True", True, False, "A red pepper."),
        ("Caption: a green pepper\nAnswer: False", False, False, "a green pepper"),
        ("A cup.\n\n  answer: true.  \n", True, False, "A cup."),
        ("A cup.\n**Answer: True**", True, False, "A cup."),
        ("Answer: True", True, False, ""),
        ("A cup.\nAnswer: Maybe", False, True, "A cup."),
        ("Answer: True\nA cup.", False, True, ""),
        ("A cup. Answer: True", False, True, ""),
        ("", False, True, ""),
        ("A cup.\nAnswer: Yes", False, True, "A cup."),
    ],
)
def test_parse_answer_is_strict(text: str, accepted: bool, malformed: bool, caption: str) -> None:
    v = parse_answer(text)
    assert (v.accepted, v.malformed) == (accepted, malformed)
    if caption:
        assert v.caption == caption
    assert v.raw == text
