"""The hybrid localizer (DREAM Sec. III-B.1): retrieval on the memory → open-vocabulary detection → mLLM verification.

`HybridLocalizer(memory, text_encoder, detector, verifier, config).localize("hot dog")` gives a
`LocalizationResult` (3D position, image id, scores, the verifier's caption) or `NotFound`. The models sit behind
the protocols of `memory.localizer.interfaces`; real adapters are in `real_models` (SigLIP/CLIP, OWLv2, SAM),
`minilm` (the offline text encoder) and `verifier_client` (OpenAI-compatible endpoint); simulated ones in
`sim_models`. Importing this package loads no model.
"""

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
