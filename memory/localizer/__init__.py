"""The hybrid localizer (DREAM Sec. III-B.1): retrieval on the memory → open-vocabulary detection → mLLM verification.

`HybridLocalizer(memory, text_encoder, detector, verifier, config).localize("hot dog")` gives a
`LocalizationResult` (3D position, image id, scores, the verifier's caption) or `NotFound`. The models sit behind
the protocols of `memory.localizer.interfaces`; real adapters are in `real_models` (SigLIP/CLIP, OWLv2, SAM),
`minilm` (the offline text encoder) and `verifier_client` (OpenAI-compatible endpoint); simulated ones in
`sim_models`.

Importing this package loads nothing: the names below are resolved on first access (module `__getattr__`), so
that `import memory.localizer.config`, which the configuration file reader needs, never pulls in torch, the
memory or OpenCV.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from memory.localizer.config import LocalizerConfig, LocalizerConfigError
    from memory.localizer.interfaces import (
        Detection,
        Detector,
        ImageEncoder,
        ImageView,
        Segmenter,
        TextEncoder,
        Verdict,
        Verifier,
    )
    from memory.localizer.pipeline import (
        Candidate,
        HybridLocalizer,
        ImageTrial,
        LocalizationResult,
        LocalizationTrace,
        NotFound,
        backproject_pixel,
    )

_EXPORTS: dict[str, str] = {
    "LocalizerConfig": "config",
    "LocalizerConfigError": "config",
    "Detection": "interfaces",
    "Detector": "interfaces",
    "ImageEncoder": "interfaces",
    "ImageView": "interfaces",
    "Segmenter": "interfaces",
    "TextEncoder": "interfaces",
    "Verdict": "interfaces",
    "Verifier": "interfaces",
    "Candidate": "pipeline",
    "HybridLocalizer": "pipeline",
    "ImageTrial": "pipeline",
    "LocalizationResult": "pipeline",
    "LocalizationTrace": "pipeline",
    "NotFound": "pipeline",
    "backproject_pixel": "pipeline",
}

__all__ = [
    "Candidate",
    "Detection",
    "Detector",
    "HybridLocalizer",
    "ImageEncoder",
    "ImageTrial",
    "ImageView",
    "LocalizationResult",
    "LocalizationTrace",
    "LocalizerConfig",
    "LocalizerConfigError",
    "NotFound",
    "Segmenter",
    "TextEncoder",
    "Verdict",
    "Verifier",
    "backproject_pixel",
]


def __getattr__(name: str) -> Any:
    """Import the submodule that defines `name` on first access.

    Raises:
        AttributeError: for a name this package does not export.
    """
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'memory.localizer' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"memory.localizer.{module}"), name)
    globals()[name] = value  # later accesses skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
