"""A RealSense D435i-like depth error model applied to a noiseless ray-cast depth image."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class DepthNoiseConfig:
    """Parameters of the depth model (the D435i's datasheet and common measurements).

    Attributes:
        sigma_coeff: standard deviation of the depth error is ``sigma_coeff * z**2`` (m): 0.01 gives 2 % at 2 m.
        min_range_m, max_range_m: no return nearer or farther (the D435i's min-Z at 640x480 is about 0.28 m).
        dropout_prob: probability that any pixel is missing at random.
        edge_dropout_prob: probability that a pixel on a depth or instance edge is missing.
        edge_rel_jump: a neighbour differing by more than this fraction of the depth makes an edge.
        grazing_cos: surfaces seen at an angle whose cosine is below this give no return with probability
            `grazing_dropout_prob`.
        specular_cos: on a specular object, pixels facing the camera more directly than this (cosine) are holes;
            the rest are missing with probability `specular_dropout_prob` and noisier by `specular_sigma_gain`.
        quantum_m: depth resolution (the 16-bit depth stream in millimetres).
    """

    sigma_coeff: float = 0.01
    min_range_m: float = 0.28
    max_range_m: float = 6.0
    dropout_prob: float = 0.01
    edge_dropout_prob: float = 0.6
    edge_rel_jump: float = 0.04
    grazing_cos: float = 0.12
    grazing_dropout_prob: float = 0.7
    specular_cos: float = 0.5
    specular_dropout_prob: float = 0.5
    specular_sigma_gain: float = 3.0
    quantum_m: float = 0.001


def apply_depth_noise(
    depth: NDArray[np.float32],
    instance: NDArray[np.int32],
    cos_view: NDArray[np.float32],
    specular_ids: NDArray[np.int32],
    rng: np.random.Generator,
    cfg: DepthNoiseConfig,
) -> NDArray[np.float32]:
    """The measured depth: true z-depth plus noise, 0.0 where no return.

    Args:
        depth: noiseless z-depth (inf where nothing was hit).
        instance: instance id per pixel.
        cos_view: |cos| of the angle between the ray and the surface normal per pixel.
        specular_ids: instance ids of objects flagged specular.
        rng: the frame's generator (seeded per frame, so that the noise does not depend on render order).
        cfg: the model's parameters.
    """
    z = depth.astype(np.float32, copy=True)
    valid = np.isfinite(z) & (z >= cfg.min_range_m) & (z <= cfg.max_range_m)
    zf = np.where(valid, z, 0.0).astype(np.float32)
    h, w = z.shape
    u = rng.random((h, w), dtype=np.float32)
    noise = rng.standard_normal((h, w), dtype=np.float32)
    sigma = np.float32(cfg.sigma_coeff) * zf * zf
    # Edges: a depth jump or an instance change to a neighbour (4-neighbourhood).
    edge = np.zeros((h, w), dtype=bool)
    zi = np.where(np.isfinite(z), z, 1e3).astype(np.float32)
    dz_x = np.abs(zi[:, 1:] - zi[:, :-1]) > cfg.edge_rel_jump * np.minimum(zi[:, 1:], zi[:, :-1])
    dz_y = np.abs(zi[1:, :] - zi[:-1, :]) > cfg.edge_rel_jump * np.minimum(zi[1:, :], zi[:-1, :])
    di_x = instance[:, 1:] != instance[:, :-1]
    di_y = instance[1:, :] != instance[:-1, :]
    ex = dz_x | di_x
    ey = dz_y | di_y
    edge[:, 1:] |= ex
    edge[:, :-1] |= ex
    edge[1:, :] |= ey
    edge[:-1, :] |= ey
    drop = u < cfg.dropout_prob
    drop |= edge & (u < cfg.edge_dropout_prob)
    drop |= (cos_view < cfg.grazing_cos) & (u < cfg.grazing_dropout_prob)
    if specular_ids.size:
        spec = np.isin(instance, specular_ids)
        if spec.any():
            drop |= spec & (cos_view > cfg.specular_cos)
            drop |= spec & (u < cfg.specular_dropout_prob)
            sigma = np.where(spec, sigma * np.float32(cfg.specular_sigma_gain), sigma)
    out = zf + sigma * noise
    if cfg.quantum_m > 0:
        out = np.round(out / cfg.quantum_m) * np.float32(cfg.quantum_m)
    out[~valid | drop | (out <= 0)] = 0.0
    return out.astype(np.float32)
