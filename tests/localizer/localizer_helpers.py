"""Helpers shared by the localizer tests."""

from __future__ import annotations

import zlib
from collections.abc import Sequence

import numpy as np


class HashTextEncoder:
    """A deterministic stand-in text encoder: each word list maps to a fixed random unit vector.

    Texts listed in `alike` share most of their vector (cosine about 0.8), like MiniLM's peppers.
    """

    def __init__(self, dim: int = 16, alike: Sequence[Sequence[str]] = ()) -> None:
        self.dim = dim
        self._alike = {t: i for i, group in enumerate(alike) for t in group}

    @staticmethod
    def _vec(key: str, dim: int) -> np.ndarray:
        v = np.random.default_rng(zlib.crc32(key.encode())).standard_normal(dim)
        return v / np.linalg.norm(v)

    def encode(self, texts: Sequence[str]) -> np.ndarray:
        rows = []
        for t in texts:
            v = self._vec(t, self.dim)
            if t in self._alike:
                v = 2.0 * self._vec(f"group{self._alike[t]}", self.dim) + 1.0 * v
            rows.append(v / np.linalg.norm(v))
        return np.asarray(rows, np.float32).reshape(len(texts), self.dim)
