"""A real forward pass of every real adapter, on tiny randomly initialised models built from transformers configs.

No weights are needed: each model is built from a config with tiny sizes, saved with `save_pretrained` to a
temporary folder with a processor (a word-level tokenizer and a small image size), and loaded back through the
adapter's own loading code (local path, hub off). The outputs mean nothing; the tensor plumbing (processor inputs,
feature extraction, post-processing, shapes, ranges) is what is checked.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from memory.localizer import ImageView, LocalizerConfig
from memory.localizer.real_models import Owlv2Detector, SamSegmenter, VisionLanguageEncoder, crop_windows

WORDS = ["[PAD]", "[UNK]", "</s>", "<s>", "a", "photo", "hot", "dog", "cup", "red", "pepper", "green", "bowl"]
TEXT = {
    "vocab_size": len(WORDS),
    "hidden_size": 32,
    "intermediate_size": 37,
    "num_hidden_layers": 1,
    "num_attention_heads": 2,
    "max_position_embeddings": 16,
    "bos_token_id": 3,
    "eos_token_id": 2,
    "pad_token_id": 0,
}
VISION = {
    "hidden_size": 32,
    "intermediate_size": 37,
    "num_hidden_layers": 1,
    "num_attention_heads": 2,
    "image_size": 32,
    "patch_size": 8,
}


def _tokenizer() -> Any:
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.WordLevel({w: i for i, w in enumerate(WORDS)}, unk_token="[UNK]"))
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    return PreTrainedTokenizerFast(
        tokenizer_object=tok,
        pad_token="[PAD]",
        unk_token="[UNK]",
        eos_token="</s>",
        bos_token="<s>",
        model_max_length=16,
    )


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Tiny SigLIP, CLIP, OWLv2 and SAM folders (Hugging Face layout)."""
    import torch
    import transformers as tf

    torch.manual_seed(0)
    root = tmp_path_factory.mktemp("tiny_models")
    out = {k: root / k for k in ("siglip", "clip", "owlv2", "sam")}
    text_siglip = {**TEXT, "projection_size": 32}
    tf.SiglipModel(tf.SiglipConfig(text_config=text_siglip, vision_config=VISION)).save_pretrained(out["siglip"])
    tf.SiglipProcessor(
        image_processor=tf.SiglipImageProcessor(size={"height": 32, "width": 32}), tokenizer=_tokenizer()
    ).save_pretrained(out["siglip"])
    tf.CLIPModel(tf.CLIPConfig(text_config=TEXT, vision_config=VISION, projection_dim=24)).save_pretrained(out["clip"])
    tf.CLIPProcessor(
        image_processor=tf.CLIPImageProcessor(size={"shortest_edge": 32}, crop_size={"height": 32, "width": 32}),
        tokenizer=_tokenizer(),
    ).save_pretrained(out["clip"])
    owl = tf.Owlv2Config(text_config=TEXT, vision_config=VISION, projection_dim=32)
    tf.Owlv2ForObjectDetection(owl).save_pretrained(out["owlv2"])
    tf.Owlv2Processor(
        image_processor=tf.Owlv2ImageProcessor(size={"height": 32, "width": 32}), tokenizer=_tokenizer()
    ).save_pretrained(out["owlv2"])
    sam = tf.SamConfig(
        vision_config={
            **{k: v for k, v in VISION.items() if k not in ("image_size", "patch_size")},
            "image_size": 64,
            "patch_size": 16,
            "output_channels": 16,
            "global_attn_indexes": [0],
            "mlp_dim": 37,
            "window_size": 2,
            "num_pos_feats": 8,
        },
        prompt_encoder_config={"hidden_size": 16, "image_size": 64, "patch_size": 16, "mask_input_channels": 4},
        mask_decoder_config={
            "hidden_size": 16,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "mlp_dim": 32,
            "iou_head_hidden_dim": 16,
        },
    )
    tf.SamModel(sam).save_pretrained(out["sam"])
    tf.SamProcessor(
        image_processor=tf.SamImageProcessor(size={"longest_edge": 64}, pad_size={"height": 64, "width": 64})
    ).save_pretrained(out["sam"])
    return out


@pytest.fixture()
def view() -> ImageView:
    rgb = np.random.default_rng(0).integers(0, 256, (48, 64, 3), dtype=np.uint8)
    return ImageView(3, rgb, None, np.eye(3), np.eye(4))


@pytest.mark.parametrize(("kind", "dim"), [("siglip", 32), ("clip", 24)])
def test_vision_language_encoder_forward(folders: dict[str, Path], view: ImageView, kind: str, dim: int) -> None:
    cfg = LocalizerConfig(encoder=kind, **{f"{kind}_path": folders[kind]})
    enc = VisionLanguageEncoder(cfg, grid=(3, 4))
    assert enc.dim == dim
    text = enc.encode(["hot dog", "a red pepper"])
    assert text.shape == (2, dim) and text.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(text, axis=1), 1.0, atol=1e-5)
    assert not np.allclose(text[0], text[1])
    fmap = enc.encode_patches(view)
    assert fmap.features.shape == (3, 4, dim)
    np.testing.assert_allclose(np.linalg.norm(fmap.features, axis=-1), 1.0, atol=1e-5)
    # "each cell takes the mean of the crops covering it": a corner cell is its one crop, an inner cell the
    # normalised mean of its four (crops of a 3 x 4 grid: 2 x 3, row by row)
    windows = crop_windows(view.shape, (3, 4))
    assert len(windows) == 6 and windows[0] == (0, 32, 0, 32) and windows[-1] == (16, 48, 32, 64)
    crops = enc._embed_images([view.rgb[r0:r1, c0:c1] for r0, r1, c0, c1 in windows])
    np.testing.assert_allclose(fmap.features[0, 0], crops[0], atol=1e-5)
    inner = crops[[0, 1, 3, 4]].sum(axis=0)
    np.testing.assert_allclose(fmap.features[1, 1], inner / np.linalg.norm(inner), atol=1e-5)
    with pytest.raises(ValueError, match="at least 2"):
        VisionLanguageEncoder(cfg, grid=(1, 4))


def test_owlv2_detector_forward(folders: dict[str, Path], view: ImageView) -> None:
    det = Owlv2Detector(LocalizerConfig(owlv2_path=folders["owlv2"]))
    dets = det.detect(view, "hot dog")
    assert dets  # random weights still give scores above 0.01 for some of the 16 boxes
    scores = [d.score for d in dets]
    assert scores == sorted(scores, reverse=True) and all(0.01 < s <= 1.0 for s in scores)
    for d in dets:
        x0, y0, x1, y1 = d.box
        assert 0 <= x0 < x1 <= 64 and 0 <= y0 < y1 <= 48 and d.label == "hot dog"


def test_sam_segmenter_forward(folders: dict[str, Path], view: ImageView) -> None:
    seg = SamSegmenter(LocalizerConfig(segmenter_path=folders["sam"]))
    mask = seg.segment(view, (10.0, 8.0, 40.0, 30.0))
    assert mask.shape == (48, 64) and mask.dtype == bool
