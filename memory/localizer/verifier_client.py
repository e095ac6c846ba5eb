"""The mLLM verifier through an OpenAI-compatible chat-completions endpoint (Qwen-VL-Max, GPT-class, local).

One request per candidate: the image with the box drawn in red (or the crop around it) as a base64 JPEG data URI,
and a question that asks for a short caption and a last line `Answer: True` or `Answer: False`. The answer is parsed
strictly (`parse_answer`): anything else is a malformed answer that counts as False.

Transport: `requests`, a timeout per request, retries with exponential backoff after timeouts, connection errors,
5xx answers and HTTP 429 (rate limited; a `Retry-After` header, in seconds or as an HTTP date, sets the wait when it
is longer than the backoff), none after another 4xx. The API key comes from the environment variable that the
configuration names; it is sent in the `Authorization` header and never printed, logged or put in an exception.
"""

from __future__ import annotations

import base64
import email.utils
import logging
import os
import re
import time
from collections.abc import Callable
from typing import Any

import cv2
import numpy as np

from memory.localizer.config import LocalizerConfig
from memory.localizer.interfaces import ImageView, Verdict, clip_box

LOG = logging.getLogger("memory.localizer.verifier")

PROMPT = (
    "You check the output of an object detector for a robot. The image shows a candidate for '{query}' "
    "{where}. In one short sentence, say what the object {pronoun} is. Then, on a last line of its own, write "
    "exactly 'Answer: True' if it is a {query}, or 'Answer: False' if it is not."
)

MAX_RETRY_AFTER_S = 60.0
"""A 429 whose Retry-After asks for a longer wait fails at once: a robot mid-task is better told than parked."""

_ANSWER = re.compile(r"^\s*answer\s*:\s*\**\s*(true|false)\s*\**\s*\.?\s*$", re.IGNORECASE)


class VerifierError(RuntimeError):
    """The verifier endpoint could not be used (unreachable, timing out, 5xx or 429 after every retry, or a 4xx)."""


class VerifierConfigError(ValueError):
    """The verifier is configured wrongly (e.g. the API key variable is not set)."""


def parse_answer(text: str) -> Verdict:
    """Parse a verifier answer: a caption, then a last non-empty line `Answer: True` or `Answer: False`.

    Exactly one line may look like an answer, and it must be the last non-empty one; case, surrounding spaces, bold
    markers and a final full stop are tolerated. Anything else is malformed: accepted False, `malformed` True.
    """
    raw = text if isinstance(text, str) else ""
    lines = [ln.strip() for ln in raw.strip().splitlines() if ln.strip()]
    answer_lines = [i for i, ln in enumerate(lines) if re.match(r"^\s*\**\s*answer\s*:", ln, re.IGNORECASE)]
    if not lines or len(answer_lines) != 1 or answer_lines[0] != len(lines) - 1:
        return Verdict(False, _caption(lines[:-1] if lines else []), raw, malformed=True)
    match = _ANSWER.match(lines[-1].replace("**", ""))
    if match is None:
        return Verdict(False, _caption(lines[:-1]), raw, malformed=True)
    return Verdict(match.group(1).lower() == "true", _caption(lines[:-1]), raw)


def _caption(lines: list[str]) -> str:
    text = " ".join(lines).strip()
    return re.sub(r"^\s*caption\s*:\s*", "", text, flags=re.IGNORECASE)


def encode_candidate_image(image: ImageView, box: tuple[float, float, float, float], mode: str = "box") -> str:
    """A `data:image/jpeg;base64,...` URI of the image with the box drawn in red, or of the crop around it.

    Args:
        image: the image.
        box: (x0, y0, x1, y1) in pixels.
        mode: "box" (whole image, box drawn) or "crop" (the box with a 25 % margin, at least 32 px).
    """
    rgb = np.ascontiguousarray(image.rgb)
    x0, y0, x1, y1 = clip_box(box, image.shape)
    if mode == "crop":
        mx, my = max(0.25 * (x1 - x0), 16.0), max(0.25 * (y1 - y0), 16.0)
        h, w = image.shape
        c0, r0 = int(max(0, x0 - mx)), int(max(0, y0 - my))
        c1, r1 = int(min(w, np.ceil(x1 + mx))), int(min(h, np.ceil(y1 + my)))
        out = rgb[r0:r1, c0:c1].copy()
    else:
        out = rgb.copy()
        thickness = max(2, round(min(image.shape) / 160))
        cv2.rectangle(out, (round(x0), round(y0)), (round(x1) - 1, round(y1) - 1), (255, 0, 0), thickness)
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(out, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 90])
    if not ok:
        raise ValueError("the candidate image could not be JPEG-encoded; expected an (H, W, 3) uint8 RGB image")
    return "data:image/jpeg;base64," + base64.b64encode(buf.tobytes()).decode("ascii")


def retry_after_s(value: str | None, now: float | None = None) -> float | None:
    """The wait that a `Retry-After` header asks for, in seconds (None if absent or unreadable).

    Args:
        value: the header's value: delay seconds ("2", "1.5") or an HTTP date ("Wed, 21 Oct 2026 07:28:00 GMT").
        now: the current UNIX time for an HTTP date (default: `time.time()`).
    """
    if value is None or not value.strip():
        return None
    text = value.strip()
    try:
        seconds = float(text)
    except ValueError:
        try:
            when = email.utils.parsedate_to_datetime(text)
        except (TypeError, ValueError):
            return None
        if when is None:
            return None
        seconds = when.timestamp() - (time.time() if now is None else now)
    if seconds != seconds:  # NaN
        return None
    return max(0.0, seconds)


def _content_text(body: Any) -> str | None:
    """The assistant's text of a chat-completions reply, or None if the reply does not have one."""
    try:
        content = body["choices"][0]["message"]["content"]
    except (KeyError, IndexError, TypeError):
        return None
    if isinstance(content, str):
        return content
    if isinstance(content, list):  # some servers return content parts
        parts = [p.get("text", "") for p in content if isinstance(p, dict) and p.get("type") == "text"]
        return "".join(parts) if parts else None
    return None


class ChatCompletionsVerifier:
    """The verifier over an OpenAI-compatible `/chat/completions` endpoint with image input.

    Args:
        config: endpoint, model, API key variable, timeout, retries, backoff and image mode.
        sleep: the function that waits between retries (tests pass a recorder).

    Raises:
        VerifierConfigError: if `config.verifier_api_key_env` names a variable that is not set.
    """

    def __init__(self, config: LocalizerConfig | None = None, sleep: Callable[[float], None] = time.sleep) -> None:
        import requests

        self.config = config or LocalizerConfig()
        self.endpoint = self.config.verifier_endpoint.rstrip("/")
        self.url = self.endpoint + "/chat/completions"
        self._sleep = sleep
        self._session = requests.Session()
        env = self.config.verifier_api_key_env
        self._key = ""
        if env:
            key = os.environ.get(env, "")
            if not key:
                raise VerifierConfigError(
                    f"the verifier's API key variable {env} is not set; set it to the key of {self.endpoint}, or "
                    "set LocalizerConfig.verifier_api_key_env to '' for a server without authentication"
                )
            self._key = key

    def __repr__(self) -> str:
        return f"ChatCompletionsVerifier(url={self.url!r}, model={self.config.verifier_model!r})"

    def _redact(self, text: str) -> str:
        return text.replace(self._key, "***") if self._key else text

    def request_body(self, image: ImageView, box: tuple[float, float, float, float], query: str) -> dict[str, Any]:
        """The JSON body of the request for one candidate."""
        crop = self.config.verifier_image == "crop"
        prompt = PROMPT.format(
            query=query,
            where="cropped around the detection" if crop else "inside the red box",
            pronoun="in the image" if crop else "in the red box",
        )
        return {
            "model": self.config.verifier_model,
            "messages": [
                {
                    "role": "user",
                    "content": [
                        {"type": "text", "text": prompt},
                        {
                            "type": "image_url",
                            "image_url": {"url": encode_candidate_image(image, box, self.config.verifier_image)},
                        },
                    ],
                }
            ],
            "temperature": 0.0,
            "max_tokens": 128,
        }

    def verify(self, image: ImageView, box: tuple[float, float, float, float], query: str) -> Verdict:
        """Ask the endpoint whether the box shows `query`.

        Raises:
            VerifierError: the endpoint is unreachable or times out or answers 5xx or 429 on every attempt, or
                answers another 4xx (no retry), or a 429 asks to wait more than `MAX_RETRY_AFTER_S`.
        """
        body = self.request_body(image, box, query)
        text = self.post(body)
        verdict = parse_answer(text) if text is not None else Verdict(False, "", "", malformed=True)
        return verdict

    def post(self, body: dict[str, Any]) -> str | None:
        """Post a chat-completions body; the assistant's text, or None if the reply has none (malformed).

        Raises:
            VerifierError: see `verify`.
        """
        import requests

        cfg = self.config
        headers = {"Content-Type": "application/json"}
        if self._key:
            headers["Authorization"] = f"Bearer {self._key}"
        attempts = cfg.verifier_retries + 1
        last = ""
        wait_at_least = 0.0  # a 429's Retry-After
        for attempt in range(attempts):
            if attempt:
                delay = max(cfg.verifier_backoff_s * (2 ** (attempt - 1)), wait_at_least)
                LOG.info("verifier: retry %d/%d in %.2f s after %s", attempt, cfg.verifier_retries, delay, last)
                self._sleep(delay)
            wait_at_least = 0.0
            try:
                resp = self._session.post(self.url, json=body, headers=headers, timeout=cfg.verifier_timeout_s)
            except requests.Timeout:
                last = f"no answer within {cfg.verifier_timeout_s} s"
                continue
            except requests.ConnectionError as exc:
                last = f"connection failed ({type(exc).__name__})"
                continue
            if resp.status_code == 429:
                wait_at_least = self._rate_limit_wait(resp.headers.get("Retry-After"))
                last = "HTTP 429 (rate limited)"
                continue
            if resp.status_code >= 500:
                last = f"HTTP {resp.status_code}"
                continue
            if resp.status_code >= 400:
                snippet = self._redact(resp.text[:200].strip())
                raise VerifierError(
                    f"the verifier endpoint {self.url} refused the request: HTTP {resp.status_code} ({snippet}); "
                    "check LocalizerConfig.verifier_model and the API key variable "
                    f"{cfg.verifier_api_key_env or '(none)'}"
                )
            try:
                data = resp.json()
            except ValueError:
                LOG.warning("verifier: the reply of %s is not JSON: %r", self.url, self._redact(resp.text[:200]))
                return None
            text = _content_text(data)
            if text is None:
                LOG.warning("verifier: the reply of %s has no message content: %r", self.url, str(data)[:200])
            return text
        raise VerifierError(
            f"cannot use the verifier endpoint {self.url}: {last} on all {attempts} attempt(s); check that the "
            "server runs and LocalizerConfig.verifier_endpoint points to it"
        )

    def _rate_limit_wait(self, header: str | None) -> float:
        """The wait before retrying after a 429: its Retry-After (0 when absent: the backoff applies).

        Raises:
            VerifierError: when Retry-After asks for more than `MAX_RETRY_AFTER_S`.
        """
        wait = retry_after_s(header)
        if wait is None:
            return 0.0
        if wait > MAX_RETRY_AFTER_S:
            raise VerifierError(
                f"the verifier endpoint {self.url} is rate limiting (HTTP 429) and asks to retry after {wait:.0f} s, "
                f"more than the {MAX_RETRY_AFTER_S:.0f} s a robot waits; check the plan's request quota or "
                "LocalizerConfig.verifier_endpoint"
            )
        return wait
