"""Fixtures of the localizer tests: the hub stays off, one MiniLM per session, a tiny synthetic memory."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
os.environ["HF_HUB_OFFLINE"] = "1"
os.environ["TRANSFORMERS_OFFLINE"] = "1"

from localizer_helpers import HashTextEncoder

from memory.localizer.minilm import MiniLMTextEncoder


@pytest.fixture(scope="session")
def minilm() -> MiniLMTextEncoder:
    """The real MiniLM text encoder (loaded once)."""
    return MiniLMTextEncoder()


@pytest.fixture()
def hash_encoder() -> HashTextEncoder:
    """A fast deterministic text encoder."""
    return HashTextEncoder(16, alike=[("red pepper", "green pepper")])
