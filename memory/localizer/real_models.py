"""Adapters of the real models, loaded from local folders given in the configuration; nothing is downloaded.

- `VisionLanguageEncoder`: SigLIP (so400m in the paper) or CLIP through `transformers.AutoModel` /
  `AutoProcessor`: text features, and per-patch image features from overlapping crops (each crop's pooled image
  embedding is in the text space; a cell of the feature grid takes the mean of the crops covering it; OK-Robot and
  DovSG embed crops too).
- `Owlv2Detector`: OWLv2 (`Owlv2ForObjectDetection`), boxes for one text query.
- `SamSegmenter`: SAM (`SamModel`), a mask for a box prompt, for grasping.

Every loader switches the Hugging Face hub off (`HF_HUB_OFFLINE=1`, `TRANSFORMERS_OFFLINE=1`, `local_files_only`)
and raises `ModelFolderError`, naming the configuration key and the folder, when the folder is not configured, not
there, or not a model folder.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from memory.features import FeatureMap
from memory.localizer.config import LocalizerConfig
from memory.localizer.interfaces import Detection, ImageView, clip_box


class ModelFolderError(ValueError):
    """A real model's local folder is not configured, missing, or not a model folder."""


@contextlib.contextmanager
def offline_hub() -> Iterator[None]:
    """Switch the Hugging Face hub off for the duration (and leave it off: loaders never download)."""
    os.environ["HF_HUB_OFFLINE"] = "1"
    os.environ["TRANSFORMERS_OFFLINE"] = "1"
    yield


def check_model_folder(key: str, path: Path | str | None, what: str) -> Path:
    """The folder of a real model, checked.

    Args:
        key: the configuration key that names the folder (e.g. "owlv2_path").
        path: its value.
        what: the model, in words (e.g. "the OWLv2 detector").

    Raises:
        ModelFolderError: if the folder is not configured, does not exist, or has no config.json.
    """
    if path is None or str(path) == "":
        raise ModelFolderError(
            f"LocalizerConfig.{key} is not set; {what} is loaded from a local model folder (a Hugging Face "
            "snapshot with config.json and the weights), which dream-bt never downloads"
        )
    folder = Path(path).expanduser()
    if not folder.is_dir():
        raise ModelFolderError(
            f"LocalizerConfig.{key} = {folder}: the folder does not exist; expected a local model folder of {what} "
            "(nothing is downloaded at run time)"
        )
    if not (folder / "config.json").is_file():
        raise ModelFolderError(
            f"LocalizerConfig.{key} = {folder}: no config.json there; expected a Hugging Face model folder of {what}"
        )
    return folder


def _load_pretrained(cls: Any, folder: Path, key: str, what: str) -> Any:
    with offline_hub():
        try:
            return cls.from_pretrained(str(folder), local_files_only=True)
        except (OSError, ValueError) as exc:
            raise ModelFolderError(
                f"LocalizerConfig.{key} = {folder}: {what} could not be loaded ({exc}); expected a complete local "
                "model folder"
            ) from exc


def _pil(rgb: np.ndarray) -> Any:
    from PIL import Image

    return Image.fromarray(np.ascontiguousarray(rgb))


class VisionLanguageEncoder:
    """SigLIP or CLIP text and per-patch image features from a local folder.

    Image patches: the image is cut into a `grid` of cells (rows x cols); every 2 x 2 block of cells is one crop
    (so neighbouring crops overlap by half, (rows - 1) x (cols - 1) crops in all), embedded with
    `get_image_features`; each cell's feature is the normalised mean of the embeddings of the crops covering it
    (one at a corner, two along an edge, four inside).

    Args:
        config: `encoder` picks "siglip" (`siglip_path`) or "clip" (`clip_path`); `device`.
        grid: (rows, cols) of the feature grid, each at least 2.

    Raises:
        ModelFolderError: the folder is not configured, missing, or not loadable.
        ValueError: for a grid under 2 x 2.
    """

    def __init__(self, config: LocalizerConfig, grid: tuple[int, int] = (6, 8)) -> None:
        if len(grid) != 2 or min(grid) < 2:
            raise ValueError(f"VisionLanguageEncoder grid is {grid}; expected (rows, cols), each at least 2")
        import torch
        from transformers import AutoModel, AutoProcessor

        self.kind = config.encoder
        key = "siglip_path" if self.kind == "siglip" else "clip_path"
        what = "the SigLIP encoder" if self.kind == "siglip" else "the CLIP encoder"
        folder = check_model_folder(key, getattr(config, key), what)
        self._torch = torch
        self.device = config.device
        self.model = _load_pretrained(AutoModel, folder, key, what).to(self.device).eval()
        self.processor = _load_pretrained(AutoProcessor, folder, key, what)
        self.grid = grid
        cfg = self.model.config
        proj = getattr(cfg, "projection_dim", None) or getattr(getattr(cfg, "text_config", None), "hidden_size", None)
        self._dim = int(proj) if proj else int(self.encode(["a photo"]).shape[1])

    @property
    def dim(self) -> int:
        """Feature length (1152 for SigLIP so400m, 512/768 for CLIP)."""
        return self._dim

    def encode(self, texts: Sequence[str]) -> np.ndarray:
        """(N, D) unit text features."""
        torch = self._torch
        padding: Any = "max_length" if self.kind == "siglip" else True
        inputs = self.processor(text=list(texts), padding=padding, truncation=True, return_tensors="pt")
        with torch.no_grad():
            out = self.model.get_text_features(**{k: v.to(self.device) for k, v in inputs.items()})
        feats = getattr(out, "pooler_output", out)
        feats = torch.nn.functional.normalize(feats.float(), dim=-1)
        return np.asarray(feats.cpu().numpy(), dtype=np.float32)

    def _embed_images(self, crops: list[np.ndarray]) -> np.ndarray:
        torch = self._torch
        inputs = self.processor(images=[_pil(c) for c in crops], return_tensors="pt")
        with torch.no_grad():
            out = self.model.get_image_features(pixel_values=inputs["pixel_values"].to(self.device))
        feats = getattr(out, "pooler_output", out)
        return np.asarray(torch.nn.functional.normalize(feats.float(), dim=-1).cpu().numpy(), dtype=np.float32)

    def encode_patches(self, image: ImageView) -> FeatureMap:
        """A (rows, cols, D) feature grid: per cell, the mean of the overlapping crops that cover it."""
        h, w = image.shape
        gh, gw = self.grid
        crops = [image.rgb[r0:r1, c0:c1] for r0, r1, c0, c1 in crop_windows((h, w), self.grid)]
        feats = self._embed_images(crops).reshape(gh - 1, gw - 1, -1)
        total = np.zeros((gh, gw, feats.shape[-1]), np.float64)
        for di in (0, 1):  # crop (i, j) covers cells (i + di, j + dj)
            for dj in (0, 1):
                total[di : di + gh - 1, dj : dj + gw - 1] += feats
        grid = total / (np.linalg.norm(total, axis=-1, keepdims=True) + 1e-12)
        return FeatureMap(grid.astype(np.float32), (h, w))


def crop_windows(shape: tuple[int, int], grid: tuple[int, int]) -> list[tuple[int, int, int, int]]:
    """The pixel windows (r0, r1, c0, c1) of the encoder's crops, row by row: crop (i, j) spans cells i, i + 1 and
    j, j + 1 of a `grid` (rows, cols) of equal cells over an image of `shape` (H, W)."""
    h, w = shape
    gh, gw = grid
    rows = [round(k * h / gh) for k in range(gh + 1)]
    cols = [round(k * w / gw) for k in range(gw + 1)]
    return [(rows[i], rows[i + 2], cols[j], cols[j + 2]) for i in range(gh - 1) for j in range(gw - 1)]


class Owlv2Detector:
    """OWLv2 open-vocabulary detection from a local folder (`owlv2_path`).

    Raises:
        ModelFolderError: the folder is not configured, missing, or not loadable.
    """

    def __init__(self, config: LocalizerConfig) -> None:
        import torch
        from transformers import Owlv2ForObjectDetection, Owlv2Processor

        folder = check_model_folder("owlv2_path", config.owlv2_path, "the OWLv2 detector")
        self._torch = torch
        self.device = config.device
        self.model = _load_pretrained(Owlv2ForObjectDetection, folder, "owlv2_path", "the OWLv2 detector")
        self.model = self.model.to(self.device).eval()
        self.processor = _load_pretrained(Owlv2Processor, folder, "owlv2_path", "the OWLv2 detector")

    def detect(self, image: ImageView, query: str) -> list[Detection]:
        """Boxes for `query` (every score above 0.01; the localizer applies its threshold), best first."""
        torch = self._torch
        h, w = image.shape
        inputs = self.processor(text=[[query]], images=_pil(image.rgb), return_tensors="pt")
        with torch.no_grad():
            outputs = self.model(**{k: v.to(self.device) for k, v in inputs.items()})
        side = max(h, w)  # OWLv2 pads the image to a square at the bottom and right
        res = self.processor.post_process_grounded_object_detection(
            outputs, threshold=0.01, target_sizes=[(side, side)]
        )[0]
        dets = [
            Detection(clip_box(box.tolist(), (h, w)), float(score), query)
            for box, score in zip(res["boxes"], res["scores"], strict=True)
        ]
        return sorted(dets, key=lambda d: -d.score)


class SamSegmenter:
    """SAM from a local folder (`segmenter_path`): a mask for a box prompt (for grasping).

    Raises:
        ModelFolderError: the folder is not configured, missing, or not loadable.
    """

    def __init__(self, config: LocalizerConfig) -> None:
        import torch
        from transformers import SamModel, SamProcessor

        folder = check_model_folder("segmenter_path", config.segmenter_path, "the SAM segmenter")
        self._torch = torch
        self.device = config.device
        self.model = _load_pretrained(SamModel, folder, "segmenter_path", "the SAM segmenter").to(self.device).eval()
        self.processor = _load_pretrained(SamProcessor, folder, "segmenter_path", "the SAM segmenter")

    def segment(self, image: ImageView, box: tuple[float, float, float, float]) -> np.ndarray:
        """(H, W) bool mask of the best of SAM's three masks for the box."""
        torch = self._torch
        inputs = self.processor(_pil(image.rgb), input_boxes=[[list(box)]], return_tensors="pt")
        with torch.no_grad():
            out = self.model(**{k: v.to(self.device) for k, v in inputs.items()}, multimask_output=True)
        masks = self.processor.image_processor.post_process_masks(
            out.pred_masks.cpu(), inputs["original_sizes"].cpu(), inputs["reshaped_input_sizes"].cpu()
        )[0][0]
        best = int(torch.argmax(out.iou_scores[0, 0]).item())
        return np.asarray(masks[best].numpy(), dtype=bool)
