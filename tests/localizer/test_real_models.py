"""Real adapters: a missing or wrong model folder is a clear one-paragraph error and nothing is downloaded."""

from __future__ import annotations

import os
import socket
from pathlib import Path
from typing import Any

import pytest

from memory.localizer import LocalizerConfig
from memory.localizer.real_models import (
    ModelFolderError,
    Owlv2Detector,
    SamSegmenter,
    VisionLanguageEncoder,
    check_model_folder,
)


@pytest.fixture(autouse=True)
def no_network(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any attempt to open a socket to a non-local address fails the test."""
    real = socket.socket.connect

    def guarded(self: socket.socket, address: Any) -> Any:
        host = address[0] if isinstance(address, tuple) else str(address)
        if host not in ("127.0.0.1", "::1", "localhost"):
            raise AssertionError(f"a model loader tried to reach {address}")
        return real(self, address)

    monkeypatch.setattr(socket.socket, "connect", guarded)


@pytest.mark.parametrize(
    ("factory", "key", "config"),
    [
        (VisionLanguageEncoder, "siglip_path", LocalizerConfig(encoder="siglip")),
        (VisionLanguageEncoder, "clip_path", LocalizerConfig(encoder="clip")),
        (Owlv2Detector, "owlv2_path", LocalizerConfig()),
        (SamSegmenter, "segmenter_path", LocalizerConfig()),
    ],
)
def test_unset_missing_and_empty_folders(factory: Any, key: str, config: LocalizerConfig, tmp_path: Path) -> None:
    with pytest.raises(ModelFolderError) as err:
        factory(config)
    msg = str(err.value)
    assert f"LocalizerConfig.{key} is not set" in msg and "never downloads" in msg and "\n" not in msg
    missing = tmp_path / "nowhere"
    with pytest.raises(ModelFolderError) as err:
        factory(config.replace(**{key: missing}))
    assert str(missing) in str(err.value) and "does not exist" in str(err.value)
    with pytest.raises(ModelFolderError, match=r"no config\.json"):
        factory(config.replace(**{key: tmp_path}))


def test_broken_folder_fails_offline(tmp_path: Path) -> None:
    (tmp_path / "config.json").write_text('{"model_type": "owlv2"}')
    with pytest.raises(ModelFolderError) as err:
        Owlv2Detector(LocalizerConfig(owlv2_path=tmp_path))
    assert "owlv2_path" in str(err.value) and str(tmp_path) in str(err.value)
    assert os.environ["HF_HUB_OFFLINE"] == "1" and os.environ["TRANSFORMERS_OFFLINE"] == "1"


def test_check_model_folder_accepts_a_folder(tmp_path: Path) -> None:
    (tmp_path / "config.json").write_text("{}")
    assert check_model_folder("clip_path", str(tmp_path), "CLIP") == tmp_path
    assert isinstance(ModelFolderError("x"), ValueError)
