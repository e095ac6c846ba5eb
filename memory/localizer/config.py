"""The hybrid localizer's configuration, with the paper's defaults (DREAM Sec. III-B.1).

Retrieval takes the voxel whose feature has the highest inner product with the query's text embedding (threshold
0.05), the detector keeps boxes of confidence 0.15 or more, and the verifier answers `Answer: True/False`. The model
folders name local copies of the real models: nothing is ever downloaded.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any


class LocalizerConfigError(ValueError):
    """A localizer configuration value is out of range or of the wrong kind."""


@dataclass(frozen=True)
class LocalizerConfig:
    """Every parameter of the hybrid localizer.

    Attributes:
        retrieval_threshold: the best voxel's inner product with the query must reach this (0.05 in the paper).
        retrieval_k: how many best voxels retrieval looks at to collect candidate images.
        detector_threshold: detections below this confidence are dropped (0.15 for OWLv2 in the paper).
        max_images: how many retrieved images (best voxel's first, then the next-best voxels' distinct images)
            are tried before "not found".
        max_candidates_per_image: detections per image that go to the verifier, best score first.
        depth_window: half size in pixels of the window around a box centre whose median valid depth
            back-projects the centre.
        max_depth: depths beyond this (metres) are not used for back-projection: 6 m, the depth sensor's range,
            farther than the memory's 3 m (the paper's, for its voxels), because a target in full view across a
            room is worth driving to (the navigation benchmark at 3 m saw S1's toy car and S4's mandarin orange
            from 3.9 and 4.2 m, in full view, and searched on for 300 s; at 6 m rather than 5 m it also finds S2's
            sponge and S3's white mug, moved by the human, within the 300 s); the D435i-like depth error (1 % of
            z²: 36 cm a pixel at 6 m) is about 10 cm in the median of a 20-pixel box, and Navigate verifies the
            target again from close.
        min_depth_pixels: a box with fewer valid depths (below `max_depth`) is not localized: an object beyond the
            depth range, whose box reads only what stands in front of it.
        verify: run the mLLM verifier (False gives the "retrieval + detector" variant of Table III).
        verifier_endpoint: base URL of an OpenAI-compatible API (".../v1"); the client posts to
            `{endpoint}/chat/completions`.
        verifier_model: the model name sent in the request ("qwen-vl-max" in the paper).
        verifier_api_key_env: name of the environment variable that holds the API key (its value is never
            printed or logged); empty for a local server without authentication.
        verifier_timeout_s: per-request timeout in seconds.
        verifier_retries: retries after a timeout, a connection error, a 5xx or a 429 answer (not after another
            4xx); a 429's Retry-After header sets the wait when longer than the backoff.
        verifier_backoff_s: first retry delay; it doubles at every retry.
        verifier_image: what the verifier sees: "box" (the whole image with the box drawn) or "crop" (the box
            with a margin).
        encoder: which real vision-language encoder builds the memory: "siglip" or "clip".
        siglip_path, clip_path, owlv2_path, segmenter_path: local model folders (Hugging Face layout) of the real
            adapters; None until configured.
        device: torch device of the real models ("cpu", "cuda").
    """

    retrieval_threshold: float = 0.05
    retrieval_k: int = 200
    detector_threshold: float = 0.15
    max_images: int = 3
    max_candidates_per_image: int = 3
    depth_window: int = 3
    max_depth: float = 6.0
    min_depth_pixels: int = 8
    verify: bool = True
    verifier_endpoint: str = "https://dashscope.aliyuncs.com/compatible-mode/v1"
    verifier_model: str = "qwen-vl-max"
    verifier_api_key_env: str = "DREAM_BT_VERIFIER_API_KEY"
    verifier_timeout_s: float = 30.0
    verifier_retries: int = 3
    verifier_backoff_s: float = 1.0
    verifier_image: str = "box"
    encoder: str = "siglip"
    siglip_path: Path | None = None
    clip_path: Path | None = None
    owlv2_path: Path | None = None
    segmenter_path: Path | None = None
    device: str = "cpu"

    def __post_init__(self) -> None:
        for name in ("retrieval_k", "max_images", "max_candidates_per_image"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise LocalizerConfigError(f"LocalizerConfig.{name} is {value!r}; expected an integer of at least 1")
        for name in ("verifier_retries", "depth_window", "min_depth_pixels"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 0):
                raise LocalizerConfigError(f"LocalizerConfig.{name} is {value!r}; expected an integer of at least 0")
        if not 0.0 <= self.detector_threshold <= 1.0:
            raise LocalizerConfigError(
                f"LocalizerConfig.detector_threshold is {self.detector_threshold}; expected a confidence in [0, 1]"
            )
        for name in ("verifier_timeout_s", "max_depth"):
            if not getattr(self, name) > 0:
                raise LocalizerConfigError(
                    f"LocalizerConfig.{name} is {getattr(self, name)}; expected a positive number"
                )
        if self.verifier_backoff_s < 0:
            raise LocalizerConfigError(
                f"LocalizerConfig.verifier_backoff_s is {self.verifier_backoff_s}; expected a number of at least 0"
            )
        if self.verifier_image not in ("box", "crop"):
            raise LocalizerConfigError(
                f"LocalizerConfig.verifier_image is {self.verifier_image!r}; expected 'box' or 'crop'"
            )
        if self.encoder not in ("siglip", "clip"):
            raise LocalizerConfigError(f"LocalizerConfig.encoder is {self.encoder!r}; expected 'siglip' or 'clip'")
        for name in ("siglip_path", "clip_path", "owlv2_path", "segmenter_path"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, Path):
                object.__setattr__(self, name, Path(value))

    def replace(self, **changes: Any) -> LocalizerConfig:
        """A copy with some fields changed.

        Raises:
            LocalizerConfigError: for an unknown field or an invalid value.
        """
        try:
            return dataclasses.replace(self, **changes)
        except TypeError as exc:
            raise LocalizerConfigError(
                f"invalid LocalizerConfig change: {exc}; expected field names of LocalizerConfig"
            ) from exc

    def to_dict(self) -> dict[str, Any]:
        """The configuration as plain JSON-able values (paths as strings)."""
        data = dataclasses.asdict(self)
        for key, value in data.items():
            if isinstance(value, Path):
                data[key] = str(value)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LocalizerConfig:
        """Rebuild a configuration from `to_dict` output (unknown keys are an error)."""
        try:
            return cls(**data)
        except TypeError as exc:
            raise LocalizerConfigError(
                f"invalid LocalizerConfig data: {exc}; expected field names of LocalizerConfig"
            ) from exc
